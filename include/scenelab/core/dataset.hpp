// Segment-level data: one scene as a graph of segments with feature matrices and labels, and a
// dataset of such scenes with its folds. The Cornell files (io/cornell.hpp) and our own
// pipeline (features/) both produce these types, so learning and evaluation run on either.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "scenelab/core/energy.hpp"
#include "scenelab/core/label_set.hpp"

namespace scenelab {

/// One scene's segments and directed segment edges.
struct SegmentScene {
  std::string name;              ///< e.g. "datas_1" or "scene 3"
  std::vector<int> segment_ids;  ///< id of node n (as in the source data)
  std::vector<int> labels;  ///< class of node n (0-based), kNone-like -1 when outside the classes
  Eigen::MatrixXd node_features;      ///< N x F_node (raw, or binned 0/1 indicators)
  std::vector<Edge> edges;            ///< directed, node indices (not segment ids)
  Eigen::MatrixXd edge_features;      ///< E x F_edge (raw or binned); 0 columns when absent
  Eigen::MatrixXd raw_node_features;  ///< N x 52 raw Cornell features when node_features are
                                      ///< binned and the raw values are known; else 0 columns

  int num_nodes() const { return static_cast<int>(segment_ids.size()); }
  int num_edges() const { return static_cast<int>(edges.size()); }
};

/// A train/test split by scene index.
struct Fold {
  std::vector<int> train;
  std::vector<int> test;
};

/// Scenes of one kind with what their columns mean.
struct SegmentDataset {
  std::string source;  ///< where it was read from
  LabelSet label_set;
  std::vector<SegmentScene> scenes;
  std::vector<Fold> folds;  ///< published folds, may be empty
  std::vector<std::string> node_feature_names;
  std::vector<std::string> edge_feature_names;
  bool node_binned = false;  ///< node features are already binned indicators
  bool edge_binned = false;
  int bins_per_feature = 10;        ///< when binned: indicators per raw feature
  int num_assoc_edge_features = 0;  ///< leading raw edge features that are (object-)associative

  int num_nodes() const;
  int num_edges() const;
  /// Nodes whose label is one of the classes.
  int num_labelled_nodes() const;
};

inline int SegmentDataset::num_nodes() const {
  int n = 0;
  for (const auto& s : scenes) n += s.num_nodes();
  return n;
}
inline int SegmentDataset::num_edges() const {
  int n = 0;
  for (const auto& s : scenes) n += s.num_edges();
  return n;
}
inline int SegmentDataset::num_labelled_nodes() const {
  int n = 0;
  for (const auto& s : scenes)
    for (int l : s.labels) n += l >= 0 ? 1 : 0;
  return n;
}

}  // namespace scenelab
