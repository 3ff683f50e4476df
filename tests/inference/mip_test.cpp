// The GLPK MIP in its three label modes and two formulations against the brute-force oracle on
// small random energies, plus warm starts, the time limit and degenerate input.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "random_energy.hpp"
#include "scenelab/core/error.hpp"
#include "scenelab/inference/brute_force.hpp"
#include "scenelab/inference/mip.hpp"
#include "scenelab/inference/qpbo.hpp"

namespace scenelab {
namespace {

using testing::random_energy;
using testing::RandomEnergyParams;

constexpr LabelConstraint kModes[] = {LabelConstraint::exactly_one, LabelConstraint::at_most_one,
                                      LabelConstraint::any};

void expect_feasible(const Labeling& r, const Energy& e, LabelConstraint mode) {
  ASSERT_EQ(r.y.rows(), e.num_nodes);
  for (int i = 0; i < e.num_nodes; ++i) {
    double sum = 0;
    for (int k = 0; k < e.num_labels; ++k) {
      ASSERT_TRUE(r.y(i, k) == 0.0 || r.y(i, k) == 1.0);
      sum += r.y(i, k);
    }
    if (mode == LabelConstraint::exactly_one) {
      EXPECT_EQ(sum, 1.0);
    } else if (mode == LabelConstraint::at_most_one) {
      EXPECT_LE(sum, 1.0);
    }
  }
  EXPECT_NEAR(r.stats.objective, e.evaluate(r.y), 1e-9);
  EXPECT_GE(r.stats.bound, r.stats.objective - 1e-9);
}

TEST(Mip, EqualsBruteForceInEveryModeAndFormulation) {
  for (std::uint64_t seed = 0; seed < 150; ++seed) {
    RandomEnergyParams p;
    p.nodes = 1 + static_cast<int>(seed % 5);
    p.labels = 1 + static_cast<int>((seed / 5) % 4);
    if (p.nodes * p.labels > 14) p.nodes = 14 / p.labels;
    p.pairwise_scale = seed % 2 ? 2.5 : 1.0;
    const Energy e = random_energy(seed, p);
    for (LabelConstraint mode : kModes) {
      const double optimum = solve_brute_force(e, mode).stats.objective;
      for (MipFormulation f : {MipFormulation::paper, MipFormulation::tight}) {
        SCOPED_TRACE("seed " + std::to_string(seed) + " " + to_string(mode) + " " + to_string(f));
        MipParams params;
        params.constraint = mode;
        params.formulation = f;
        const Labeling r = solve_mip(e, params);
        EXPECT_EQ(r.stats.status, SolveStatus::optimal);
        expect_feasible(r, e, mode);
        EXPECT_NEAR(r.stats.objective, optimum, 1e-7);
        EXPECT_NEAR(r.stats.bound, optimum, 1e-7);
        if (mode != LabelConstraint::any) {
          EXPECT_NEAR(e.evaluate(r.label), optimum, 1e-7);
        }
      }
    }
  }
}

TEST(Mip, EightNodesFourLabels) {
  for (std::uint64_t seed = 100; seed < 106; ++seed) {
    RandomEnergyParams p;
    p.nodes = 8;
    p.labels = 4;
    p.pairwise_scale = 2.0;
    const Energy e = random_energy(seed, p);
    for (LabelConstraint mode : {LabelConstraint::exactly_one, LabelConstraint::at_most_one}) {
      const double optimum = solve_brute_force(e, mode).stats.objective;
      MipParams params;
      params.constraint = mode;
      const Labeling r = solve_mip(e, params);
      EXPECT_EQ(r.stats.status, SolveStatus::optimal);
      EXPECT_NEAR(r.stats.objective, optimum, 1e-7) << seed << to_string(mode);
    }
  }
}

TEST(Mip, WarmStartFromQpboKeepsTheOptimum) {
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    RandomEnergyParams p;
    p.nodes = 6;
    p.labels = 3;
    p.pairwise_scale = 2.0;
    const Energy e = random_energy(seed, p);
    const Labeling start = solve_qpbo(e);
    for (LabelConstraint mode : kModes) {
      const double optimum = mode == LabelConstraint::any
                                 ? testing::max_any(e)
                                 : solve_brute_force(e, mode).stats.objective;
      for (MipFormulation f : {MipFormulation::paper, MipFormulation::tight}) {
        MipParams params;
        params.constraint = mode;
        params.formulation = f;
        params.warm_start = &start;
        const Labeling r = solve_mip(e, params);
        EXPECT_EQ(r.stats.status, SolveStatus::optimal);
        EXPECT_NEAR(r.stats.objective, optimum, 1e-7) << seed;
      }
    }
  }
}

TEST(Mip, TimeLimitReportsIncumbentAndBound) {
  const Energy e = testing::hard_energy(7, 40, 0.2, 1.0);
  const Labeling start = solve_qpbo(e);
  MipParams params;
  params.formulation = MipFormulation::paper;
  params.time_limit_seconds = 0.2;
  params.warm_start = &start;
  const Labeling r = solve_mip(e, params);
  EXPECT_EQ(r.stats.status, SolveStatus::time_limit);
  expect_feasible(r, e, LabelConstraint::exactly_one);
  EXPECT_GE(r.stats.objective, start.stats.objective - 1e-9);  // never worse than the start
  EXPECT_GT(r.stats.bound, r.stats.objective);                 // a gap remains
  // The limit is honoured: far below the minutes this problem needs to be solved to optimality
  // (generous, since CI machines are shared and the sanitizer build is slow).
  EXPECT_LT(r.stats.seconds, 60.0);
}

TEST(Mip, DegenerateInput) {
  const Labeling empty = solve_mip(Energy(0, 2, {}));
  EXPECT_EQ(empty.stats.status, SolveStatus::optimal);
  EXPECT_DOUBLE_EQ(empty.stats.objective, 0.0);
  Energy one(1, 1, {});
  one.unary(0, 0) = -3.0;
  MipParams detect;
  detect.constraint = LabelConstraint::at_most_one;
  EXPECT_EQ(solve_mip(one, detect).label, std::vector<int>{-1});
  EXPECT_EQ(solve_mip(one).label, std::vector<int>{0});
  Energy bad(2, 2, {{0, 1}});
  bad.pair(0, 0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(solve_mip(bad), InvalidArgument);
  Labeling wrong;
  wrong.y = Eigen::MatrixXd::Zero(3, 3);
  MipParams params;
  params.warm_start = &wrong;
  EXPECT_THROW(solve_mip(Energy(2, 2, {{0, 1}}), params), InvalidArgument);
}

}  // namespace
}  // namespace scenelab
