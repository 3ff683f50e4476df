// What the node and edge boosted trees of the experiment code share (private to src/eval): the
// matrix of a scene's raw node values, and tree parameters of a given shape.
#pragma once

#include <string>

#include "scenelab/core/dataset.hpp"
#include "scenelab/core/error.hpp"
#include "scenelab/learning/boosted_trees.hpp"

namespace scenelab::detail {

// The matrix holding a scene's raw node values (see make_fold_model); `who` names the trees in
// the error when the scenes hold binned node features only.
inline const Eigen::MatrixXd& raw_node_values(const SegmentDataset& dataset,
                                              const SegmentScene& scene, const std::string& who) {
  if (scene.raw_node_features.cols() > 0) return scene.raw_node_features;
  if (dataset.node_binned)
    throw InvalidArgument(who + " need raw node features; the scenes hold binned ones only",
                          scene.name);
  return scene.node_features;
}

// `base` with the given depth and number of rounds.
inline BoostedTreesParams shaped(BoostedTreesParams base, int max_depth, int rounds) {
  base.max_depth = max_depth;
  base.rounds = rounds;
  return base;
}

}  // namespace scenelab::detail
