// The exact one-label solver against the brute-force oracle (exactly_one and at_most_one) on
// small random energies with every reduction on and off, its proof (bound equals value), the
// dead-end elimination and component split against enumeration, the triplet tightening, the
// time and node limits and degenerate input.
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
      // Every reduction on (the default), then each one off in turn, then all off.
      const int variant = static_cast<int>(seed % 5);
      params.eliminate_dead_ends = variant != 1 && variant != 4;
      params.split_components = variant != 2 && variant != 4;
      params.max_triplets = variant == 3 || variant == 4 ? 0 : 300;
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
      // Persistencies: all 1 with a proof.
      for (auto flag : r.persistent) EXPECT_EQ(flag, 1);
    }
  }
  EXPECT_GT(branched, 10);  // the sample must exercise branching, not only tight roots
}

TEST(Exact, TimeLimitOnAHardProblem) {
  const Energy e = testing::hard_energy(3, 60, 0.3, 3.0);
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
  const Energy e = testing::hard_energy(5, 40, 0.3, 3.0);
  ExactParams params;
  params.max_triplets = 20;  // a few clusters: each sweep of this dense K = 17 graph stays cheap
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

TEST(ExactReduction, DeadEndEliminationKeepsEveryOptimum) {
  int removed = 0, fixed = 0;
  for (std::uint64_t seed = 0; seed < 400; ++seed) {
    RandomEnergyParams p;
    p.nodes = 1 + static_cast<int>(seed % 6);
    p.labels = 2 + static_cast<int>((seed / 6) % 3);
    p.pairwise_scale = seed % 4 == 0 ? 2.0 : 0.4;  // weak pairwise: much to eliminate
    p.edge_probability = seed % 2 ? 0.6 : 0.3;
    const Energy e = random_energy(seed + 9000, p);
    for (LabelConstraint mode : {LabelConstraint::exactly_one, LabelConstraint::at_most_one}) {
      SCOPED_TRACE("seed " + std::to_string(seed) + " " + to_string(mode));
      ExactParams params;
      params.constraint = mode;
      const ExactReduction red = reduce_for_exact(e, params);
      const bool with_none = mode == LabelConstraint::at_most_one;
      const int S = e.num_labels + (with_none ? 1 : 0);
      ASSERT_EQ(red.num_states, S);
      ASSERT_EQ(red.allowed.size(), static_cast<std::size_t>(e.num_nodes) * S);
      for (const auto& y : testing::optimal_labelings(e, with_none, 1e-9))
        for (int i = 0; i < e.num_nodes; ++i) {
          const int s = y[i] < 0 ? e.num_labels : y[i];
          EXPECT_EQ(red.allowed[i * S + s], 1) << "node " << i << " state " << s;
        }
      int left = 0;
      for (auto a : red.allowed) left += a;
      EXPECT_EQ(left + red.removed, e.num_nodes * S);
      removed += red.removed;
      for (int i = 0; i < e.num_nodes; ++i) {
        int count = 0;
        for (int s = 0; s < S; ++s) count += red.allowed[i * S + s];
        EXPECT_GE(count, 1);
        EXPECT_EQ(red.component[i] < 0, count == 1);  // decided nodes are in no component
        fixed += count == 1;
      }
      // Off: nothing removed.
      params.eliminate_dead_ends = false;
      EXPECT_EQ(reduce_for_exact(e, params).removed, 0);
    }
  }
  EXPECT_GT(removed, 500);  // the sample exercises the elimination ...
  EXPECT_GT(fixed, 200);    // ... down to single states
}

// Pairs of nodes in different components share no nonzero pairwise term.
void expect_components_separate(const Energy& e, const ExactReduction& red) {
  const int K = e.num_labels;
  for (int d = 0; d < e.num_edges(); ++d) {
    const int a = red.component[e.edges[d].i], b = red.component[e.edges[d].j];
    if (a < 0 || b < 0 || a == b) continue;
    for (int x = 0; x < K * K; ++x) EXPECT_EQ(e.pairwise[d * K * K + x], 0.0) << "edge " << d;
  }
}

TEST(ExactReduction, ComponentsGiveTheSameOptimum) {
  int split = 0;
  for (std::uint64_t seed = 0; seed < 120; ++seed) {
    // Two or three random blocks, chained by one edge whose table is zero except for one entry
    // on some seeds (then the blocks join).
    RandomEnergyParams p;
    p.nodes = 3;
    p.labels = 3;
    p.pairwise_scale = 2.0;
    const int blocks = 2 + static_cast<int>(seed % 2);
    std::vector<Edge> edges;
    std::vector<Energy> parts;
    for (int b = 0; b < blocks; ++b) {
      parts.push_back(random_energy(seed * 7 + b, p));
      for (const Edge& d : parts.back().edges) edges.push_back({d.i + 3 * b, d.j + 3 * b});
    }
    edges.push_back({2, 3});
    Energy e(3 * blocks, 3, edges);
    int at = 0;
    for (int b = 0; b < blocks; ++b) {
      e.unary.middleRows(3 * b, 3) = parts[b].unary;
      for (double v : parts[b].pairwise) e.pairwise[at++] = v;
    }
    if (seed % 3 == 0) e.pairwise[at + 4] = 0.5;  // the joining edge, (1,1)
    for (LabelConstraint mode : {LabelConstraint::exactly_one, LabelConstraint::at_most_one}) {
      SCOPED_TRACE("seed " + std::to_string(seed) + " " + to_string(mode));
      const double truth = solve_brute_force(e, mode).stats.objective;
      ExactParams params;
      params.constraint = mode;
      params.eliminate_dead_ends = seed % 2 == 0;
      const ExactReduction red = reduce_for_exact(e, params);
      expect_components_separate(e, red);
      split += red.num_components > 1;
      for (bool on : {true, false}) {
        params.split_components = on;
        const Labeling r = solve_exact(e, params);
        ASSERT_EQ(r.stats.status, SolveStatus::optimal);
        EXPECT_NEAR(r.stats.objective, truth, 1e-9 * (1 + std::abs(truth)));
        EXPECT_LE(r.stats.bound - r.stats.objective, 1e-9 * (1 + std::abs(r.stats.objective)));
      }
      params.split_components = false;
      EXPECT_LE(reduce_for_exact(e, params).num_components, 1);
    }
  }
  EXPECT_GT(split, 40);
}

TEST(ExactReduction, OppositeSignComponentsStillMeetTheWholeGap) {
  // Two separate blocks of values near +1000 and -1000: each block's share of the gap is
  // relative to its own value, the proof must hold for the (small) total.
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    RandomEnergyParams p;
    p.nodes = 4;
    p.labels = 3;
    p.pairwise_scale = 3.0;
    const Energy a = random_energy(seed, p), b = random_energy(seed + 50, p);
    std::vector<Edge> edges = a.edges;
    for (const Edge& d : b.edges) edges.push_back({d.i + 4, d.j + 4});
    Energy e(8, 3, edges);
    e.unary.topRows(4) = a.unary.array() + 250.0;
    e.unary.bottomRows(4) = b.unary.array() - 250.0;
    std::copy(a.pairwise.begin(), a.pairwise.end(), e.pairwise.begin());
    std::copy(b.pairwise.begin(), b.pairwise.end(),
              e.pairwise.begin() + static_cast<std::ptrdiff_t>(a.pairwise.size()));
    ExactParams params;
    params.relative_gap = 1e-6;
    const Labeling r = solve_exact(e, params);
    const double truth = solve_brute_force(e, LabelConstraint::exactly_one).stats.objective;
    ASSERT_EQ(r.stats.status, SolveStatus::optimal);
    EXPECT_LE(r.stats.bound - r.stats.objective, 1e-6 * (1 + std::abs(r.stats.objective)));
    EXPECT_LE(truth - r.stats.objective, 1e-6 * (1 + std::abs(truth)));
  }
}

TEST(ExactTriplets, FrustratedTriangleClosesAtTheRoot) {
  // Three nodes on a triangle, two labels, every pair prefers different labels: the local
  // polytope's optimum is fractional (all 1/2), the triplet cluster makes the LP exact.
  Energy e(3, 2, {{0, 1}, {1, 2}, {0, 2}});
  e.unary << 0.1, 0.0, 0.0, 0.05, 0.02, 0.0;
  for (int d = 0; d < 3; ++d) {
    e.pair(d, 0, 1) = 1.0;
    e.pair(d, 1, 0) = 1.0;
  }
  const double truth = solve_brute_force(e, LabelConstraint::exactly_one).stats.objective;
  ExactParams params;
  params.eliminate_dead_ends = false;
  const Labeling tight = solve_exact(e, params);
  EXPECT_EQ(tight.stats.status, SolveStatus::optimal);
  EXPECT_NEAR(tight.stats.objective, truth, 1e-12);
  EXPECT_EQ(tight.stats.iterations, 1);  // no branching
  params.max_triplets = 0;
  const Labeling plain = solve_exact(e, params);
  EXPECT_NEAR(plain.stats.objective, truth, 1e-12);
  EXPECT_GT(plain.stats.iterations, 1);  // the plain local polytope must branch
}

TEST(ExactTriplets, HardEnergiesAgreeWithAndWithoutClusters) {
  // Frustrated 6-node energies with 5 labels: both bounds prove the same optimum.
  int fewer = 0;
  for (std::uint64_t seed = 0; seed < 12; ++seed) {
    RandomEnergyParams p;
    p.nodes = 7;
    p.labels = 5;
    p.edge_probability = 0.7;
    p.pairwise_scale = 4.0;
    const Energy e = random_energy(seed + 300, p);
    const double truth = solve_brute_force(e, LabelConstraint::exactly_one).stats.objective;
    ExactParams params;
    const Labeling with = solve_exact(e, params);
    params.max_triplets = 0;
    const Labeling without = solve_exact(e, params);
    EXPECT_NEAR(with.stats.objective, truth, 1e-9 * (1 + std::abs(truth))) << seed;
    EXPECT_NEAR(without.stats.objective, truth, 1e-9 * (1 + std::abs(truth))) << seed;
    fewer += with.stats.iterations < without.stats.iterations;
  }
  EXPECT_GT(fewer, 3);  // the clusters save branching on a good share of them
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
