// The small synthetic problem the stacking tests share: 8 scenes of 7 nodes, and experiment
// parameters that stack boosted-tree scores with tiny grids, so that nested inner splits,
// boosted selection and C selection all run in well under a second.
#pragma once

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

}  // namespace scenelab::testing
