// Tests of the gradient-boosted trees: a nonlinear (XOR) pattern fitted to zero training error,
// probabilities that sum to 1, determinism for a seed, staged predictions, and typed errors
// for bad parameters and inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "scenelab/core/error.hpp"
#include "scenelab/learning/boosted_trees.hpp"

namespace scenelab {
namespace {

// n points uniform in [-1, 1]^2 plus `extra` noise columns; label: XOR of the two signs,
// optionally with a third class for points near the origin.
void xor_problem(int n, int extra, bool three_classes, std::uint64_t seed, Eigen::MatrixXd* x,
                 std::vector<int>* y) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  x->resize(n, 2 + extra);
  y->assign(static_cast<std::size_t>(n), 0);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < 2 + extra; ++c) (*x)(r, c) = u(rng);
    int label = ((*x)(r, 0) > 0) != ((*x)(r, 1) > 0) ? 1 : 0;
    if (three_classes && std::abs((*x)(r, 0)) < 0.3 && std::abs((*x)(r, 1)) < 0.3) label = 2;
    (*y)[static_cast<std::size_t>(r)] = label;
  }
}

double error_rate(const std::vector<int>& a, const std::vector<int>& b) {
  int wrong = 0;
  for (std::size_t i = 0; i < a.size(); ++i) wrong += a[i] != b[i];
  return static_cast<double>(wrong) / static_cast<double>(a.size());
}

TEST(BoostedTrees, FitsXorToZeroTrainingError) {
  Eigen::MatrixXd x;
  std::vector<int> y;
  xor_problem(200, 0, false, 3, &x, &y);
  BoostedTreesParams p;
  p.rounds = 300;
  p.max_depth = 2;
  p.learning_rate = 0.3;
  p.row_subsample = 1.0;
  p.column_subsample = 1.0;
  p.min_samples_leaf = 1;
  p.l2 = 0.0;
  const BoostedTrees model = fit_boosted_trees(x, y, 2, p);
  EXPECT_EQ(error_rate(model.predict(x), y), 0.0);
  // A single depth-2 round cannot represent it that well: boosting does the work.
  EXPECT_GT(error_rate(model.predict(x, 1), y), 0.0);
  // It generalises to fresh points of the same pattern.
  Eigen::MatrixXd xt;
  std::vector<int> yt;
  xor_problem(400, 0, false, 4, &xt, &yt);
  EXPECT_LT(error_rate(model.predict(xt), yt), 0.08);
}

TEST(BoostedTrees, ThreeClassesWithNoiseFeaturesAndSubsampling) {
  Eigen::MatrixXd x;
  std::vector<int> y;
  xor_problem(300, 3, true, 5, &x, &y);
  BoostedTreesParams p;
  p.rounds = 200;
  p.max_depth = 3;
  p.learning_rate = 0.2;
  p.min_samples_leaf = 1;
  p.l2 = 0.1;
  const BoostedTrees model = fit_boosted_trees(x, y, 3, p);
  EXPECT_EQ(model.num_classes(), 3);
  EXPECT_EQ(model.num_features(), 5);
  EXPECT_EQ(model.num_rounds(), 200);
  EXPECT_EQ(error_rate(model.predict(x), y), 0.0);
  const Eigen::MatrixXd prob = model.predict_proba(x);
  const Eigen::MatrixXd logp = model.predict_log_proba(x);
  ASSERT_EQ(prob.rows(), 300);
  ASSERT_EQ(prob.cols(), 3);
  for (Eigen::Index r = 0; r < prob.rows(); ++r) {
    EXPECT_NEAR(prob.row(r).sum(), 1.0, 1e-12);
    EXPECT_GE(prob.row(r).minCoeff(), 0.0);
    for (Eigen::Index k = 0; k < 3; ++k) EXPECT_NEAR(std::exp(logp(r, k)), prob(r, k), 1e-12);
  }
  // Training log loss falls with the rounds.
  auto log_loss = [&](int rounds) {
    const Eigen::MatrixXd lp = model.predict_log_proba(x, rounds);
    double s = 0.0;
    for (Eigen::Index r = 0; r < lp.rows(); ++r) s -= lp(r, y[static_cast<std::size_t>(r)]);
    return s / static_cast<double>(lp.rows());
  };
  EXPECT_LT(log_loss(50), log_loss(10));
  EXPECT_LT(log_loss(200), log_loss(50));
  // Zero rounds give the smoothed class priors on every row.
  const Eigen::MatrixXd prior = model.predict_proba(x, 0);
  EXPECT_NEAR(prior(0, 0), prior(299, 0), 1e-15);
}

TEST(BoostedTrees, SameSeedSameModelOtherSeedOtherModel) {
  Eigen::MatrixXd x;
  std::vector<int> y;
  xor_problem(150, 2, true, 8, &x, &y);
  BoostedTreesParams p;
  p.rounds = 30;
  p.row_subsample = 0.7;
  p.column_subsample = 0.5;
  const Eigen::MatrixXd a = fit_boosted_trees(x, y, 3, p).decision_function(x);
  const Eigen::MatrixXd b = fit_boosted_trees(x, y, 3, p).decision_function(x);
  EXPECT_EQ((a - b).cwiseAbs().maxCoeff(), 0.0);
  p.seed = 2;
  const Eigen::MatrixXd c = fit_boosted_trees(x, y, 3, p).decision_function(x);
  EXPECT_GT((a - c).cwiseAbs().maxCoeff(), 0.0);
}

TEST(BoostedTrees, RowWeightsShiftThePrediction) {
  // Identical inputs, two classes: the weighted majority wins.
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(10, 1);
  std::vector<int> y = {0, 0, 0, 0, 0, 0, 1, 1, 1, 1};
  BoostedTreesParams p;
  p.rounds = 20;
  p.row_subsample = 1.0;
  p.column_subsample = 1.0;
  EXPECT_EQ(fit_boosted_trees(x, y, 2, p).predict(x)[0], 0);
  std::vector<double> w = {1, 1, 1, 1, 1, 1, 3, 3, 3, 3};
  EXPECT_EQ(fit_boosted_trees(x, y, 2, p, &w).predict(x)[0], 1);
}

TEST(BoostedTrees, BadParametersAndInputsAreTypedErrors) {
  Eigen::MatrixXd x;
  std::vector<int> y;
  xor_problem(20, 0, false, 1, &x, &y);
  auto with = [&](auto change) {
    BoostedTreesParams p;
    p.rounds = 2;
    change(p);
    return p;
  };
  EXPECT_THROW(fit_boosted_trees(x, y, 2, with([](auto& p) { p.rounds = 0; })), InvalidArgument);
  EXPECT_THROW(fit_boosted_trees(x, y, 2, with([](auto& p) { p.max_depth = 0; })), InvalidArgument);
  EXPECT_THROW(fit_boosted_trees(x, y, 2, with([](auto& p) { p.learning_rate = 0.0; })),
               InvalidArgument);
  EXPECT_THROW(fit_boosted_trees(x, y, 2, with([](auto& p) { p.learning_rate = NAN; })),
               InvalidArgument);
  EXPECT_THROW(fit_boosted_trees(x, y, 2, with([](auto& p) { p.row_subsample = 1.5; })),
               InvalidArgument);
  EXPECT_THROW(fit_boosted_trees(x, y, 2, with([](auto& p) { p.column_subsample = 0.0; })),
               InvalidArgument);
  EXPECT_THROW(fit_boosted_trees(x, y, 2, with([](auto& p) { p.min_samples_leaf = 0; })),
               InvalidArgument);
  EXPECT_THROW(fit_boosted_trees(x, y, 2, with([](auto& p) { p.l2 = -1.0; })), InvalidArgument);
  EXPECT_THROW(fit_boosted_trees(x, y, 2, with([](auto& p) { p.max_bins = 1; })), InvalidArgument);
  const BoostedTreesParams ok = with([](auto&) {});
  EXPECT_THROW(fit_boosted_trees(x, y, 1, ok), InvalidArgument);
  std::vector<int> bad = y;
  bad[3] = 2;
  EXPECT_THROW(fit_boosted_trees(x, bad, 2, ok), InvalidArgument);
  EXPECT_THROW(fit_boosted_trees(x, std::vector<int>(5, 0), 2, ok), InvalidArgument);
  Eigen::MatrixXd nan = x;
  nan(4, 1) = NAN;
  try {
    fit_boosted_trees(nan, y, 2, ok);
    ADD_FAILURE() << "no error for a NaN feature";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("row 4"), std::string::npos) << e.what();
  }
  std::vector<double> w(20, 1.0);
  w[0] = 0.0;
  EXPECT_THROW(fit_boosted_trees(x, y, 2, ok, &w), InvalidArgument);
  const BoostedTrees model = fit_boosted_trees(x, y, 2, ok);
  EXPECT_THROW(model.predict_proba(Eigen::MatrixXd::Zero(3, 5)), InvalidArgument);
  EXPECT_THROW(model.predict(x, 3), InvalidArgument);
}

}  // namespace
}  // namespace scenelab
