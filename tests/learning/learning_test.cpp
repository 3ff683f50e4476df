// Tests of the structural SVM: the dual QP meets KKT, the loss-augmented score is score + loss,
// the cutting-plane bound is monotone, and small separable problems reach zero training loss
// (node-only with the per-node oracle, and with edges using the brute-force oracle).
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "scenelab/core/error.hpp"
#include "scenelab/inference/brute_force.hpp"
#include "scenelab/learning/bcfw.hpp"
#include "scenelab/learning/dual_qp.hpp"
#include "scenelab/learning/ssvm.hpp"
#include "support/synthetic_scenes.hpp"

namespace scenelab {
namespace {

TEST(DualQp, SatisfiesKktOnRandomProblems) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 20; ++trial) {
    const int m = 1 + trial % 12, d = 6;
    Eigen::MatrixXd a(d, m);
    for (int r = 0; r < d; ++r)
      for (int c = 0; c < m; ++c) a(r, c) = g(rng);
    const Eigen::MatrixXd G = a.transpose() * a;
    Eigen::VectorXd b(m);
    for (int c = 0; c < m; ++c) b[c] = g(rng) + 0.5;
    DualQpParams p;
    p.C = 0.1 + trial * 0.5;
    const DualQpResult r = solve_dual_qp(G, b, p);
    EXPECT_LE(dual_qp_kkt_violation(G, b, p.C, r.alpha), 1e-7) << "trial " << trial;
    EXPECT_GE(r.alpha.minCoeff(), 0.0);
    EXPECT_LE(r.alpha.sum(), p.C + 1e-9);
    // Strong duality with the primal over the same constraints.
    const Eigen::VectorXd w = a * r.alpha;
    double xi = 0.0;
    for (int c = 0; c < m; ++c) xi = std::max(xi, b[c] - w.dot(a.col(c)));
    EXPECT_NEAR(0.5 * w.squaredNorm() + p.C * xi, r.objective, 1e-6 * (1 + std::abs(r.objective)));
  }
}

TEST(DualQp, KktCheckDetectsANonOptimalPoint) {
  Eigen::MatrixXd G(2, 2);
  G << 1, 0, 0, 1;
  Eigen::VectorXd b(2);
  b << 1, 1;
  Eigen::VectorXd alpha(2);
  alpha << 0.0, 0.0;
  EXPECT_GT(dual_qp_kkt_violation(G, b, 10.0, alpha), 0.5);
  EXPECT_THROW(solve_dual_qp(G, b, {0.0}), InvalidArgument);
}

Model model_for(const SegmentDataset& ds, Variant v) {
  FeatureSpec fs;
  fs.num_raw_node_features = 4;
  fs.bins_per_feature = ds.bins_per_feature;
  fs.num_edge_columns = static_cast<int>(ds.scenes[0].edge_features.cols());
  fs.num_assoc_edge_columns = 4;
  return make_model(v, LabelSpace::classes, ds.label_set, fs, true, 0.5);
}

std::vector<const SegmentScene*> pointers(const SegmentDataset& ds) {
  std::vector<const SegmentScene*> out;
  for (const auto& s : ds.scenes) out.push_back(&s);
  return out;
}

// Four tiny scenes of three nodes with little noise: separable, small enough for brute force.
SegmentDataset tiny_separable_dataset() {
  testing::SyntheticParams sp;
  sp.nodes = 3;
  sp.scenes = 4;
  sp.noise = 0.05;
  return testing::synthetic_dataset(sp);
}

// The exact one-label MAP of every training scene is its ground truth (zero training error).
void expect_fits_training(const Model& m, const std::vector<TrainingExample>& examples,
                          const std::string& what) {
  for (const auto& ex : examples) {
    const Labeling lab = solve_brute_force(build_energy(m, ex.scene), LabelConstraint::exactly_one);
    for (int i = 0; i < ex.y.rows(); ++i) EXPECT_EQ(ex.y(i, lab.label[i]), 1.0) << what;
  }
}

TEST(Loss, AugmentedScoreIsScorePlusLoss) {
  const auto ds = testing::synthetic_dataset({});
  for (LossKind loss : {LossKind::micro, LossKind::macro}) {
    Model m = model_for(ds, Variant::parsimon);
    std::mt19937 rng(2);
    std::uniform_real_distribution<double> u(-1, 1);
    for (Eigen::Index t = 0; t < m.w.size(); ++t) m.w[t] = u(rng);
    const auto examples = make_examples(m, pointers(ds), loss);
    const TrainingExample& ex = examples[0];
    double constant = 0.0;
    const Energy aug = loss_augmented_energy(m, ex, &constant);
    const Energy plain = build_energy(m, ex.scene);
    for (int trial = 0; trial < 6; ++trial) {
      Eigen::MatrixXd y(ex.y.rows(), ex.y.cols());
      for (Eigen::Index t = 0; t < y.size(); ++t) y.data()[t] = 0.5 * (rng() % 3);
      if (trial % 2 == 0) y = (y.array() >= 0.5).cast<double>();
      const double lhs = relaxed_value(aug, y) + constant;
      const double rhs = relaxed_value(plain, y) + hamming_loss(ex.y, y, ex.node_weight);
      EXPECT_NEAR(lhs, rhs, 1e-10);
    }
    EXPECT_NEAR(hamming_loss(ex.y, ex.y, ex.node_weight), 0.0, 0.0);
  }
}

TEST(Loss, SparsePsiDifferenceEqualsDense) {
  const auto ds = testing::synthetic_dataset({});
  Model m = model_for(ds, Variant::nonassoc);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (Eigen::Index t = 0; t < m.w.size(); ++t) m.w[t] = u(rng);
  const auto examples = make_examples(m, pointers(ds), LossKind::micro);
  const TrainingExample& ex = examples[1];
  const Energy energy = build_energy(m, ex.scene);
  Eigen::MatrixXd ybar(ex.y.rows(), ex.y.cols());
  for (Eigen::Index t = 0; t < ybar.size(); ++t) ybar.data()[t] = 0.5 * (rng() % 3);
  Eigen::VectorXd sparse = Eigen::VectorXd::Zero(m.num_weights());
  add_psi_difference(m, ex.scene, ex.y, ybar, energy, 0.5, sparse);
  const Eigen::VectorXd dense =
      0.5 * (joint_feature(m, ex.scene, ex.y) - joint_feature(m, ex.scene, ybar, &energy));
  EXPECT_LE((sparse - dense).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Loss, MacroWeightsHaveMeanOne) {
  const auto ds = testing::synthetic_dataset({});
  const auto w = class_loss_weights(pointers(ds), 3, LossKind::macro);
  double mean = 0.0;
  int n = 0;
  for (const auto& s : ds.scenes)
    for (int l : s.labels) {
      mean += w[l];
      ++n;
    }
  EXPECT_NEAR(mean / n, 1.0, 1e-12);
}

TEST(Ssvm, SeparableNodeOnlyReachesZeroTrainingLoss) {
  testing::SyntheticParams sp;
  sp.noise = 0.05;
  sp.scenes = 8;
  const auto ds = testing::synthetic_dataset(sp);
  Model m = model_for(ds, Variant::node_only);
  const auto examples = make_examples(m, pointers(ds), LossKind::micro);
  TrainParams tp;
  tp.C = 1000.0;
  tp.epsilon = 1e-4;
  const TrainResult r = train_ssvm(m, examples, tp);
  EXPECT_TRUE(r.converged);
  for (const auto& ex : examples) {
    const Labeling lab = solve_without_edges(build_energy(m, ex.scene), LabelConstraint::any);
    EXPECT_EQ(hamming_loss(ex.y, lab.y, ex.node_weight), 0.0);
  }
}

TEST(Ssvm, BoundIsMonotoneAndEdgesTrainWithBruteForceOracle) {
  const auto ds = tiny_separable_dataset();
  Model m = model_for(ds, Variant::parsimon);
  const auto examples = make_examples(m, pointers(ds), LossKind::micro);
  TrainParams tp;
  tp.C = 100.0;
  tp.epsilon = 1e-4;
  tp.drop_inactive_after = 1000;
  tp.oracle = [](const Energy& e) { return solve_brute_force(e, LabelConstraint::any); };
  const TrainResult r = train_ssvm(m, examples, tp);
  ASSERT_GE(r.history.size(), 2u);
  for (std::size_t t = 1; t < r.history.size(); ++t) {
    EXPECT_GE(r.history[t].dual_objective, r.history[t - 1].dual_objective - 1e-9);
    // The dual never exceeds the primal value at any iterate.
    EXPECT_LE(r.history[t].dual_objective, r.history[t].primal_objective + 1e-6);
  }
  EXPECT_TRUE(r.converged);
  expect_fits_training(m, examples, "cutting plane");
}

TEST(Ssvm, PriorIsTheStartAndTheCentreOfTheRegulariser) {
  const auto ds = testing::synthetic_dataset({});
  Model m = model_for(ds, Variant::node_only);
  const auto examples = make_examples(m, pointers(ds), LossKind::micro);
  TrainParams tp;
  tp.C = 1e-6;  // so small that w cannot move far from the prior
  tp.prior = Eigen::VectorXd::Constant(m.num_weights(), 0.25);
  const TrainResult r = train_ssvm(m, examples, tp);
  EXPECT_LE((r.w - tp.prior).cwiseAbs().maxCoeff(), 1e-3);
  tp.prior = Eigen::VectorXd::Zero(3);
  EXPECT_THROW(train_ssvm(m, examples, tp), InvalidArgument);
}

TEST(Ssvm, RejectsBadParameters) {
  const auto ds = testing::synthetic_dataset({});
  Model m = model_for(ds, Variant::node_only);
  const auto examples = make_examples(m, pointers(ds), LossKind::micro);
  TrainParams tp;
  tp.C = 0.0;
  EXPECT_THROW(train_ssvm(m, examples, tp), InvalidArgument);
  EXPECT_THROW(train_ssvm(m, {}, TrainParams{}), InvalidArgument);
}

TEST(Bcfw, SeparableProblemsReachZeroTrainingLossWithShrinkingGap) {
  const auto ds = tiny_separable_dataset();
  for (Variant v : {Variant::node_only, Variant::parsimon}) {
    Model m = model_for(ds, v);
    const auto examples = make_examples(m, pointers(ds), LossKind::micro);
    BcfwParams bp;
    bp.C = 100.0;
    bp.passes = 400;
    bp.gap_tolerance = 1e-4;
    const TrainResult r = train_bcfw(m, examples, bp);
    ASSERT_FALSE(r.history.empty());
    for (const auto& rec : r.history) EXPECT_GE(rec.violation, -1e-9);  // a duality gap
    EXPECT_LT(r.history.back().violation, r.history.front().violation);
    expect_fits_training(m, examples, to_string(v));
  }
}

TEST(Bcfw, RejectsBadParametersAndKeepsThePriorAtTinyC) {
  const auto ds = testing::synthetic_dataset({});
  Model m = model_for(ds, Variant::node_only);
  const auto examples = make_examples(m, pointers(ds), LossKind::micro);
  BcfwParams bp;
  bp.C = 0.0;
  EXPECT_THROW(train_bcfw(m, examples, bp), InvalidArgument);
  bp.C = 1e-6;
  bp.passes = 5;
  bp.prior = Eigen::VectorXd::Constant(m.num_weights(), 0.25);
  const TrainResult r = train_bcfw(m, examples, bp);
  EXPECT_LE((r.w - bp.prior).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(Bcfw, CachedCornersNeverLowerTheDualAndReachAtLeastThePlainDual) {
  testing::SyntheticParams sp;
  sp.nodes = 4;
  sp.scenes = 5;
  sp.noise = 0.3;
  const auto ds = testing::synthetic_dataset(sp);
  Model plain = model_for(ds, Variant::parsimon);
  Model cached = plain;
  const auto examples = make_examples(plain, pointers(ds), LossKind::micro);
  BcfwParams bp;
  bp.C = 10.0;
  bp.passes = 15;
  bp.gap_tolerance = 0.0;
  bp.cache_size = 0;
  const TrainResult a = train_bcfw(plain, examples, bp);
  bp.cache_size = 6;
  bp.cache_passes = 4;
  const TrainResult b = train_bcfw(cached, examples, bp);
  // Every step (oracle or cached corner) is an exact line search on the same dual.
  for (std::size_t t = 1; t < b.history.size(); ++t)
    EXPECT_GE(b.history[t].dual_objective, b.history[t - 1].dual_objective - 1e-12);
  EXPECT_GE(b.history.back().dual_objective, a.history.back().dual_objective - 1e-9);
  // The dual is a lower bound of the primal at every pass.
  for (const auto& rec : b.history) EXPECT_GE(rec.primal_objective, rec.dual_objective - 1e-9);
}

TEST(Bcfw, ExactAndRoundedOraclesFitSeparableProblems) {
  const auto ds = tiny_separable_dataset();
  for (int oracle = 0; oracle < 2; ++oracle) {
    Model m = model_for(ds, Variant::parsimon);
    const auto examples = make_examples(m, pointers(ds), LossKind::micro);
    BcfwParams bp;
    bp.C = 100.0;
    bp.passes = 300;
    bp.gap_tolerance = 1e-4;
    bp.exact_oracle = oracle == 0;
    bp.round_oracle = oracle == 1;
    const TrainResult r = train_bcfw(m, examples, bp);
    expect_fits_training(m, examples, oracle == 0 ? "exact oracle" : "rounded oracle");
    EXPECT_LT(r.history.back().violation, r.history.front().violation);
  }
}

}  // namespace
}  // namespace scenelab
