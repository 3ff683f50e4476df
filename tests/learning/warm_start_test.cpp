// Tests of BCFW warm starts along a C path: the exported dual point is the run's last iterate,
// a warm start at the same C continues from its dual value, a warm start at another C begins at
// the rescaled (feasible) dual point, and a state from other examples is rejected.
#include <gtest/gtest.h>

#include "scenelab/core/error.hpp"
#include "scenelab/learning/bcfw.hpp"
#include "support/synthetic_scenes.hpp"

namespace scenelab {
namespace {

struct Problem {
  SegmentDataset ds;
  Model model;
  std::vector<TrainingExample> examples;
};

Problem noisy_parsimon(int scenes) {
  testing::SyntheticParams sp;
  sp.nodes = 4;
  sp.scenes = scenes;
  sp.noise = 0.5;
  Problem p;
  p.ds = testing::synthetic_dataset(sp);
  FeatureSpec fs;
  fs.num_raw_node_features = 4;
  fs.bins_per_feature = p.ds.bins_per_feature;
  fs.num_edge_columns = static_cast<int>(p.ds.scenes[0].edge_features.cols());
  fs.num_assoc_edge_columns = 4;
  p.model = make_model(Variant::parsimon, LabelSpace::classes, p.ds.label_set, fs, true, 1.0);
  std::vector<const SegmentScene*> ptrs;
  for (const auto& s : p.ds.scenes) ptrs.push_back(&s);
  p.examples = make_examples(p.model, ptrs, LossKind::micro);
  return p;
}

// The dual objective -lambda/2 |sum v_i|^2 + sum l_i of a state, rescaled to C.
double dual_at(const BcfwState& s, double C) {
  Eigen::VectorXd v = Eigen::VectorXd::Zero(s.v_block[0].size());
  double l = 0.0;
  for (std::size_t i = 0; i < s.v_block.size(); ++i) {
    v += (C / s.C) * s.v_block[i];
    l += s.l_block[i];
  }
  return -0.5 / C * v.squaredNorm() + l;
}

TEST(BcfwWarmStart, ExportsTheLastIterateAndContinuesFromIt) {
  Problem p = noisy_parsimon(5);
  BcfwParams bp;
  bp.C = 3.0;
  bp.passes = 8;
  bp.gap_tolerance = 0.0;
  bp.average = false;
  BcfwState state;
  bp.final_state = &state;
  Model m = p.model;
  const TrainResult cold = train_bcfw(m, p.examples, bp);
  ASSERT_EQ(state.v_block.size(), p.examples.size());
  ASSERT_EQ(state.corners.size(), p.examples.size());
  EXPECT_EQ(state.C, 3.0);
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(m.num_weights());
  for (std::size_t i = 0; i < state.v_block.size(); ++i) {
    sum += state.v_block[i];
    EXPECT_GE(state.corners[i].size(), 1u);
    EXPECT_LE(static_cast<int>(state.corners[i].size()), bp.cache_size);
  }
  // Without averaging the weights are the last iterate, the sum of the blocks.
  EXPECT_LE((sum - cold.w).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_NEAR(dual_at(state, 3.0), cold.history.back().dual_objective, 1e-9);
  // Same C: the warm run's dual never drops below the cold run's final dual.
  BcfwParams warm = bp;
  warm.final_state = nullptr;
  warm.warm_start = &state;
  warm.passes = 3;
  Model m2 = p.model;
  const TrainResult cont = train_bcfw(m2, p.examples, warm);
  for (const auto& rec : cont.history)
    EXPECT_GE(rec.dual_objective, cold.history.back().dual_objective - 1e-12);
  // Another C: the start is the rescaled dual point, and every step raises the dual from it.
  warm.C = 10.0;
  Model m3 = p.model;
  const TrainResult path = train_bcfw(m3, p.examples, warm);
  EXPECT_GE(path.history.front().dual_objective, dual_at(state, 10.0) - 1e-12);
  for (std::size_t t = 1; t < path.history.size(); ++t)
    EXPECT_GE(path.history[t].dual_objective, path.history[t - 1].dual_objective - 1e-12);
  for (const auto& rec : path.history) EXPECT_GE(rec.primal_objective, rec.dual_objective - 1e-9);
}

TEST(BcfwWarmStart, WarmStartReachesAtLeastTheColdDualInTheSamePasses) {
  // Warm-starting C = 10 from a C = 3 run: after the same number of passes at C = 10 its dual is
  // at least the cold run's minus a small slack (both are lower bounds of the same optimum).
  Problem p = noisy_parsimon(6);
  BcfwParams bp;
  bp.C = 3.0;
  bp.passes = 20;
  bp.gap_tolerance = 0.0;
  BcfwState state;
  bp.final_state = &state;
  Model m = p.model;
  (void)train_bcfw(m, p.examples, bp);
  BcfwParams at10 = bp;
  at10.C = 10.0;
  at10.final_state = nullptr;
  at10.passes = 5;
  Model cold_m = p.model, warm_m = p.model;
  const TrainResult cold = train_bcfw(cold_m, p.examples, at10);
  at10.warm_start = &state;
  const TrainResult warm = train_bcfw(warm_m, p.examples, at10);
  EXPECT_GE(warm.history.back().dual_objective, cold.history.back().dual_objective - 1e-3);
  EXPECT_LE(warm.history.back().violation, cold.history.front().violation);
}

TEST(BcfwWarmStart, RejectsAStateFromOtherExamples) {
  Problem p = noisy_parsimon(5), q = noisy_parsimon(4);
  BcfwParams bp;
  bp.C = 1.0;
  bp.passes = 2;
  BcfwState state;
  bp.final_state = &state;
  Model m = q.model;
  (void)train_bcfw(m, q.examples, bp);
  bp.final_state = nullptr;
  bp.warm_start = &state;
  Model m2 = p.model;
  EXPECT_THROW(train_bcfw(m2, p.examples, bp), InvalidArgument);
  BcfwState bad = state;
  bad.C = 0.0;
  bp.warm_start = &bad;
  Model m3 = q.model;
  EXPECT_THROW(train_bcfw(m3, q.examples, bp), InvalidArgument);
  bad = state;
  bad.v_block[0].resize(3);
  bp.warm_start = &bad;
  EXPECT_THROW(train_bcfw(m3, q.examples, bp), InvalidArgument);
}

}  // namespace
}  // namespace scenelab
