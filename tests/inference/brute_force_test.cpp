// The brute-force oracle itself, on problems whose optimum is known by hand.
#include <gtest/gtest.h>

#include "scenelab/core/error.hpp"
#include "scenelab/inference/brute_force.hpp"

namespace scenelab {
namespace {

TEST(BruteForce, PairwiseTermOverridesUnary) {
  Energy e(2, 2, {{0, 1}});
  e.unary << 1.0, 0.0, 1.0, 0.0;  // both prefer label 0 ...
  e.pair(0, 1, 1) = 5.0;          // ... but together they prefer (1,1)
  auto one = solve_brute_force(e, LabelConstraint::exactly_one);
  EXPECT_EQ(one.label, (std::vector<int>{1, 1}));
  EXPECT_DOUBLE_EQ(one.stats.objective, 5.0);
  auto any = solve_brute_force(e, LabelConstraint::any);
  EXPECT_DOUBLE_EQ(any.stats.objective, 1.0 + 1.0 + 5.0);  // all four indicators on
}

TEST(BruteForce, AtMostOneLeavesNegativeNodesUnlabelled) {
  Energy e(2, 2, {});
  e.unary << -1.0, -2.0, 0.5, -1.0;
  auto det = solve_brute_force(e, LabelConstraint::at_most_one);
  EXPECT_EQ(det.label, (std::vector<int>{-1, 0}));
  EXPECT_DOUBLE_EQ(det.stats.objective, 0.5);
  auto lab = solve_brute_force(e, LabelConstraint::exactly_one);
  EXPECT_EQ(lab.label, (std::vector<int>{0, 0}));
  EXPECT_DOUBLE_EQ(lab.stats.objective, -0.5);
}

TEST(BruteForce, RejectsInvalidAndHugeProblems) {
  Energy bad(1, 1, {});
  bad.unary(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(solve_brute_force(bad, LabelConstraint::any), InvalidArgument);
  Energy huge(40, 4, {});
  EXPECT_THROW(solve_brute_force(huge, LabelConstraint::exactly_one), InvalidArgument);
  Energy empty(0, 3, {});
  EXPECT_DOUBLE_EQ(solve_brute_force(empty, LabelConstraint::exactly_one).stats.objective, 0.0);
}

}  // namespace
}  // namespace scenelab
