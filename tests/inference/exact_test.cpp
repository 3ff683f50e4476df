// The exact one-label solver against the brute-force oracle (exactly_one and at_most_one) on
// small random energies, its proof (bound equals value), the time limit and degenerate input.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "random_energy.hpp"
#include "scenelab/core/error.hpp"
#include "scenelab/inference/brute_force.hpp"
#include "scenelab/inference/exact.hpp"

namespace scenelab {
namespace {

using testing::random_energy;
using testing::RandomEnergyParams;

TEST(Exact, EqualsBruteForceWithProof) {
  int branched = 0;
  for (std::uint64_t seed = 0; seed < 300; ++seed) {
    RandomEnergyParams p;
    p.nodes = 1 + static_cast<int>(seed % 8);
    p.labels = 1 + static_cast<int>((seed / 8) % 4);
    p.pairwise_scale = seed % 3 == 0 ? 4.0 : 1.0;  // strong pairwise: non-tight LPs, branching
    p.edge_probability = seed % 2 ? 0.6 : 0.3;
    const Energy e = random_energy(seed, p);
    for (LabelConstraint mode : {LabelConstraint::exactly_one, LabelConstraint::at_most_one}) {
      SCOPED_TRACE("seed " + std::to_string(seed) + " " + to_string(mode));
      const Labeling truth = solve_brute_force(e, mode);
      ExactParams params;
      params.constraint = mode;
      const Labeling r = solve_exact(e, params);
      ASSERT_EQ(r.stats.status, SolveStatus::optimal);
      EXPECT_NEAR(r.stats.objective, truth.stats.objective,
                  1e-9 * (1 + std::abs(truth.stats.objective)));
      EXPECT_NEAR(e.evaluate(r.label), r.stats.objective, 1e-12);
      EXPECT_GE(r.stats.bound, r.stats.objective);
      EXPECT_LE(r.stats.bound - r.stats.objective, 1e-9 * (1 + std::abs(r.stats.objective)));
      for (int l : r.label) {
        EXPECT_GE(l, mode == LabelConstraint::exactly_one ? 0 : -1);
        EXPECT_LT(l, e.num_labels);
      }
      EXPECT_NEAR(e.evaluate(r.y), r.stats.objective, 1e-12);
      branched += r.stats.iterations > 1;
    }
  }
  EXPECT_GT(branched, 10);  // the sample must exercise branching, not only tight roots
}

TEST(Exact, TimeLimitOnAHardProblem) {
  RandomEnergyParams p;
  p.nodes = 60;
  p.labels = 17;
  p.edge_probability = 0.3;
  p.zero_fraction = 0.0;
  p.pairwise_scale = 3.0;
  const Energy e = random_energy(3, p);
  ExactParams params;
  params.time_limit_seconds = 0.3;
  const Labeling r = solve_exact(e, params);
  EXPECT_EQ(r.stats.status, SolveStatus::time_limit);
  EXPECT_GT(r.stats.bound, r.stats.objective);
  EXPECT_NEAR(e.evaluate(r.label), r.stats.objective, 1e-9);
  // The limit is honoured (generous bound: CI machines are shared, the sanitizer build is slow).
  EXPECT_LT(r.stats.seconds, 30.0);
}

TEST(Exact, NodeLimitIsDeterministicAndKeepsAValidBound) {
  RandomEnergyParams p;
  p.nodes = 40;
  p.labels = 17;
  p.edge_probability = 0.3;
  p.zero_fraction = 0.0;
  p.pairwise_scale = 3.0;
  const Energy e = random_energy(5, p);
  ExactParams params;
  params.max_nodes = 5;
  const Labeling a = solve_exact(e, params), b = solve_exact(e, params);
  EXPECT_EQ(a.stats.status, SolveStatus::feasible);
  EXPECT_LE(a.stats.iterations, 5);
  EXPECT_EQ(a.label, b.label);
  EXPECT_EQ(a.stats.objective, b.stats.objective);
  EXPECT_GE(a.stats.bound, a.stats.objective);
  EXPECT_NEAR(e.evaluate(a.label), a.stats.objective, 1e-9);
  // A larger budget never does worse: depth-first search keeps improving its incumbent.
  params.max_nodes = 50;
  EXPECT_GE(solve_exact(e, params).stats.objective, a.stats.objective - 1e-12);
}

TEST(Exact, DegenerateInput) {
  const Labeling empty = solve_exact(Energy(0, 4, {}));
  EXPECT_EQ(empty.stats.status, SolveStatus::optimal);
  EXPECT_TRUE(empty.label.empty());
  Energy one(1, 1, {});
  one.unary(0, 0) = -2.0;
  EXPECT_EQ(solve_exact(one).label, std::vector<int>{0});
  ExactParams detect;
  detect.constraint = LabelConstraint::at_most_one;
  EXPECT_EQ(solve_exact(one, detect).label, std::vector<int>{-1});
  Energy bad(2, 2, {{0, 1}});
  bad.unary(0, 1) = -std::numeric_limits<double>::infinity();
  EXPECT_THROW(solve_exact(bad), InvalidArgument);
  ExactParams any;
  any.constraint = LabelConstraint::any;
  EXPECT_THROW(solve_exact(Energy(2, 2, {}), any), InvalidArgument);
}

}  // namespace
}  // namespace scenelab
