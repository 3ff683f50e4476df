// The small synthetic problem the stacking tests share: 8 scenes of 7 nodes, and experiment
// parameters that stack boosted-tree scores with tiny grids, so that nested inner splits,
// boosted selection and C selection all run in well under a second.
#pragma once

#include <algorithm>
#include <vector>

#include "scenelab/eval/experiment.hpp"
#include "support/synthetic_scenes.hpp"

namespace scenelab::testing {

inline SegmentDataset stacking_dataset() {
  SyntheticParams sp;
  sp.scenes = 8;
  sp.nodes = 7;
  sp.noise = 0.5;
  return synthetic_dataset(sp);
}

inline ExperimentParams stacking_params() {
  ExperimentParams p;
  p.variant = "node_only";
  p.C_grid = {0.1, 10.0};
  p.inner_folds = 2;
  p.stack_boosted = true;
  p.boosted.depth_grid = {1, 2};
  p.boosted.rounds_grid = {5, 20};
  p.boosted.inner_folds = 3;
  return p;
}

/// `base` turned into a small parsimon experiment on the fixture: bcfw with few passes, exact
/// test inference, the warm C path with pooled selection, the first fold only, one thread.
inline ExperimentParams small_parsimon(ExperimentParams base) {
  base.variant = "parsimon";
  base.trainer = "bcfw";
  base.passes = 5;
  base.inference = "exact";
  base.warm_path = true;
  base.path_passes = 3;
  base.selection_score = "pooled";
  base.max_folds = 1;
  base.fold_threads = 1;
  return base;
}

/// Changes the scenes `scenes` of `ds`: their labels always (each class to the next of 3), and
/// with `features` their node and edge features too (the edge list stays). For the leakage
/// tests: what these scenes may not touch must come out unchanged.
inline void perturb_scenes(SegmentDataset& ds, const std::vector<int>& scenes,
                           bool features = true) {
  for (int s : scenes) {
    auto& sc = ds.scenes[static_cast<std::size_t>(s)];
    if (features) {
      sc.raw_node_features.array() += 100.0;
      sc.node_features.setOnes();
      sc.edge_features.setZero();
    }
    for (int& l : sc.labels) l = (l + 1) % 3;
  }
}

/// The contiguous inner groups of `train` that the boosted trees' inner cross-validation uses
/// (BoostedNodeParams::inner_folds = `folds`): per group its training scenes (returned) and its
/// held-out scenes (`held`), as scene indices. Written here independently of the library.
inline std::vector<std::vector<int>> inner_training_sets(const std::vector<int>& train, int folds,
                                                         std::vector<std::vector<int>>* held) {
  const int n = static_cast<int>(train.size()), k = std::min(folds, n);
  std::vector<std::vector<int>> out(static_cast<std::size_t>(k));
  held->assign(static_cast<std::size_t>(k), {});
  for (int f = 0; f < k; ++f)
    for (int s = 0; s < n; ++s)
      (s >= f * n / k && s < (f + 1) * n / k ? (*held)[static_cast<std::size_t>(f)]
                                             : out[static_cast<std::size_t>(f)])
          .push_back(train[static_cast<std::size_t>(s)]);
  return out;
}

}  // namespace scenelab::testing
