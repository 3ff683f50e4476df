// Tests of cumulative percentile binning: thresholds at the percentiles, ties kept on one side,
// indicators cumulative, errors on bad input.
#include <gtest/gtest.h>

#include <algorithm>

#include "scenelab/binning/binning.hpp"
#include "scenelab/core/error.hpp"

namespace scenelab {
namespace {

TEST(Binning, ThresholdsArePercentiles) {
  Eigen::MatrixXd raw(10, 1);
  for (int r = 0; r < 10; ++r) raw(r, 0) = 10 - r;  // 10..1, unsorted order
  const Binning b = fit_binning(raw, 5);
  ASSERT_EQ(b.num_raw_features(), 1);
  const std::vector<double> want = {2, 4, 6, 8, 10};
  EXPECT_EQ(b.thresholds[0], want);
  const Eigen::MatrixXd x = apply_binning(b, raw);
  ASSERT_EQ(x.cols(), 5);
  // Value 3: above thresholds 2, below 4.. -> indicators 0 1 1 1 1; every bin holds 2 values.
  for (int r = 0; r < 10; ++r)
    for (int k = 0; k + 1 < 5; ++k) EXPECT_LE(x(r, k), x(r, k + 1));
  Eigen::VectorXd per_bin = x.colwise().sum();
  for (int k = 0; k < 5; ++k) EXPECT_DOUBLE_EQ(per_bin[k], 2.0 * (k + 1));
}

TEST(Binning, TiesStayOnOneSide) {
  Eigen::MatrixXd raw(8, 1);
  raw << 0, 0, 0, 0, 0, 0, 1, 2;
  const Binning b = fit_binning(raw, 4);
  const Eigen::MatrixXd x = apply_binning(b, raw);
  // All zeros get the same indicators.
  for (int r = 1; r < 6; ++r) EXPECT_EQ(x.row(r), x.row(0));
  // The largest value is in the last bin only; a value above the training max in none.
  EXPECT_DOUBLE_EQ(x(7, 3), 1.0);
  EXPECT_DOUBLE_EQ(x(7, 2), 0.0);
  Eigen::MatrixXd above(1, 1);
  above << 5.0;
  EXPECT_DOUBLE_EQ(apply_binning(b, above).sum(), 0.0);
}

TEST(Binning, FitOnSeveralMatricesEqualsConcatenation) {
  Eigen::MatrixXd a(3, 2), c(2, 2), all(5, 2);
  a << 1, 5, 2, 4, 3, 3;
  c << 4, 2, 5, 1;
  all << a, c;
  const Binning b1 = fit_binning(std::vector<const Eigen::MatrixXd*>{&a, &c}, 3),
                b2 = fit_binning(all, 3);
  EXPECT_EQ(b1.thresholds, b2.thresholds);
}

TEST(Binning, MultiResolutionMergesTheScales) {
  Eigen::MatrixXd raw(40, 2);
  for (int r = 0; r < 40; ++r) {
    raw(r, 0) = (r * 7) % 40;  // 0..39, shuffled
    raw(r, 1) = r % 3;         // heavy ties
  }
  const std::vector<const Eigen::MatrixXd*> ptrs{&raw};
  const Binning merged = fit_binning(ptrs, std::vector<int>{2, 4, 8});
  EXPECT_EQ(merged.bins_per_feature, 14);
  for (int f = 0; f < 2; ++f) {
    std::vector<double> want;
    for (int bins : {2, 4, 8}) {
      const std::vector<double> th = fit_binning(raw, bins).thresholds[static_cast<std::size_t>(f)];
      want.insert(want.end(), th.begin(), th.end());
    }
    std::sort(want.begin(), want.end());
    EXPECT_EQ(merged.thresholds[static_cast<std::size_t>(f)], want);
  }
  // Cumulative and nondecreasing across the merged thresholds; a shared threshold (the median
  // of feature 0 is a threshold of every scale) gives identical columns.
  const Eigen::MatrixXd x = apply_binning(merged, raw);
  ASSERT_EQ(x.cols(), 28);
  for (int r = 0; r < 40; ++r)
    for (int k = 0; k + 1 < 14; ++k) EXPECT_LE(x(r, k), x(r, k + 1));
  int median_columns = 0;
  for (double t : merged.thresholds[0]) median_columns += t == fit_binning(raw, 2).thresholds[0][0];
  EXPECT_EQ(median_columns, 3);
  EXPECT_THROW(fit_binning(ptrs, std::vector<int>{}), InvalidArgument);
  EXPECT_THROW(fit_binning(ptrs, std::vector<int>{4, 0}), InvalidArgument);
}

TEST(Binning, RejectsBadInput) {
  Eigen::MatrixXd empty(0, 3), nan(1, 1);
  nan << std::nan("");
  EXPECT_THROW(fit_binning(empty), InvalidArgument);
  EXPECT_THROW(fit_binning(nan), InvalidArgument);
  Eigen::MatrixXd ok = Eigen::MatrixXd::Random(4, 2);
  EXPECT_THROW(fit_binning(ok, 0), InvalidArgument);
  const Binning b = fit_binning(ok, 2);
  EXPECT_THROW(apply_binning(b, Eigen::MatrixXd::Zero(2, 3)), InvalidArgument);
}

}  // namespace
}  // namespace scenelab
