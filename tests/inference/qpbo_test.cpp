// QPBO against exhaustive search on small random energies: the bound is an upper bound and equals
// the roof-dual LP at y, the persistent indicators keep the unconstrained optimum, submodular
// energies are solved exactly, both max-flow routines agree, and degenerate input is handled.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "random_energy.hpp"
#include "scenelab/core/error.hpp"
#include "scenelab/inference/brute_force.hpp"
#include "scenelab/inference/qpbo.hpp"

namespace scenelab {
namespace {

using testing::max_any;
using testing::random_energy;
using testing::RandomEnergyParams;

double tolerance(double scale) { return 1e-9 * (1.0 + std::abs(scale)); }

void check_against_enumeration(const Energy& e, MaxFlowAlgorithm algorithm, std::uint64_t seed,
                               bool fix_dominated = true) {
  QpboParams params;
  params.algorithm = algorithm;
  params.fix_dominated = fix_dominated;
  QpboSolver solver(params);
  const Labeling r = solver.solve(e);
  const double optimum = max_any(e);
  SCOPED_TRACE("seed " + std::to_string(seed) + " algorithm " + to_string(algorithm) +
               (fix_dominated ? " with fixing" : " plain graph"));
  ASSERT_EQ(r.y.rows(), e.num_nodes);
  ASSERT_EQ(r.y.cols(), e.num_labels);
  EXPECT_GE(r.stats.bound, optimum - tolerance(optimum));
  EXPECT_NEAR(r.stats.bound, roof_dual_objective(e, r.y), tolerance(r.stats.bound));
  std::vector<int> fixed(e.num_nodes * e.num_labels, -1);
  for (int i = 0; i < e.num_nodes; ++i)
    for (int k = 0; k < e.num_labels; ++k) {
      const double y = r.y(i, k);
      ASSERT_TRUE(y == 0.0 || y == 0.5 || y == 1.0) << y;
      EXPECT_EQ(r.persistent[i * e.num_labels + k], y != 0.5);
      if (y != 0.5) fixed[i * e.num_labels + k] = static_cast<int>(y);
    }
  // Weak persistency: fixing all persistent indicators at once keeps the optimum.
  EXPECT_NEAR(max_any(e, fixed), optimum, tolerance(optimum));
  if (r.stats.status == SolveStatus::optimal) {
    EXPECT_NEAR(e.evaluate(r.y), optimum, tolerance(optimum));
    EXPECT_NEAR(r.stats.bound, optimum, tolerance(optimum));
  }
  // The one-label point is feasible and scored correctly.
  ASSERT_EQ(static_cast<int>(r.label.size()), e.num_nodes);
  for (int l : r.label) EXPECT_TRUE(l >= 0 && l < e.num_labels);
  EXPECT_NEAR(r.stats.objective, e.evaluate(r.label), tolerance(r.stats.objective));
}

TEST(Qpbo, BoundAndPersistencyOnRandomEnergies) {
  int seeds_with_half = 0, seeds_with_persistent = 0;
  for (std::uint64_t seed = 0; seed < 300; ++seed) {
    RandomEnergyParams p;
    p.nodes = 1 + static_cast<int>(seed % 6);
    p.labels = 1 + static_cast<int>((seed / 6) % 4);
    if (p.nodes * p.labels > 18) p.nodes = 18 / p.labels;
    p.pairwise_scale = seed % 3 == 0 ? 3.0 : 1.0;
    p.edge_probability = seed % 5 == 0 ? 1.0 : 0.5;
    const Energy e = random_energy(seed, p);
    for (auto algorithm : {MaxFlowAlgorithm::boykov_kolmogorov, MaxFlowAlgorithm::push_relabel})
      for (bool fix : {true, false}) check_against_enumeration(e, algorithm, seed, fix);
    const Labeling r = solve_qpbo(e);
    bool half = false, persistent = false;
    for (auto flag : r.persistent) (flag ? persistent : half) = true;
    seeds_with_half += half;
    seeds_with_persistent += persistent;
  }
  // The sample must exercise both outcomes, or the checks above prove little.
  EXPECT_GT(seeds_with_half, 20);
  EXPECT_GT(seeds_with_persistent, 100);
}

TEST(Qpbo, DominanceFixingKeepsTheRoofDualSolution) {
  // Weak pairwise scores make many indicators dominated by their unary; the fixing must give
  // the plain graph's y, bound and persistencies (strictly dominated indicators take the same
  // value in every optimum of the roof-dual LP, and the contracted graph has the same minimum
  // cuts), and must pass the enumeration checks.
  int some_fixed = 0, all_fixed = 0, partly_fixed = 0;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    RandomEnergyParams p;
    p.nodes = 2 + static_cast<int>(seed % 5);
    p.labels = 1 + static_cast<int>((seed / 5) % 4);
    if (p.nodes * p.labels > 16) p.nodes = 16 / p.labels;
    p.pairwise_scale = seed % 4 == 0 ? 0.1 : seed % 4 == 1 ? 0.3 : seed % 4 == 2 ? 0.6 : 1.5;
    const Energy e = random_energy(seed + 5000, p);
    for (auto algorithm : {MaxFlowAlgorithm::boykov_kolmogorov, MaxFlowAlgorithm::push_relabel}) {
      QpboParams with, without;
      with.algorithm = without.algorithm = algorithm;
      without.fix_dominated = false;
      QpboSolver fixing(with), plain(without);
      const Labeling a = fixing.solve(e), b = plain.solve(e);
      SCOPED_TRACE("seed " + std::to_string(seed) + " " + to_string(algorithm));
      EXPECT_EQ(plain.last_fixed(), 0);
      EXPECT_NEAR(a.stats.bound, b.stats.bound, tolerance(b.stats.bound));
      EXPECT_EQ(a.y, b.y);
      EXPECT_EQ(a.persistent, b.persistent);
      EXPECT_EQ(a.label, b.label);
      EXPECT_EQ(a.stats.status, b.stats.status);
      if (algorithm == MaxFlowAlgorithm::push_relabel) {
        const long long V = static_cast<long long>(e.num_nodes) * e.num_labels;
        some_fixed += fixing.last_fixed() > 0;
        all_fixed += fixing.last_fixed() == V;
        partly_fixed += fixing.last_fixed() > 0 && fixing.last_fixed() < V;
      }
      check_against_enumeration(e, algorithm, seed, true);
    }
  }
  // Exercise all three cases: nothing, something and everything fixed before the flow.
  EXPECT_GT(some_fixed, 100);
  EXPECT_GT(all_fixed, 20);
  EXPECT_GT(partly_fixed, 20);
  EXPECT_LT(some_fixed, 200);
}

TEST(Qpbo, DominanceFixingCascades) {
  // x0 has unary -5 against a pair term of -1: dominated to 0. With x0 gone, x1 has no pair
  // term left and its unary 0.5 sets it to 1. Before x0 was fixed, x1 was not dominated.
  Energy e(2, 1, {{0, 1}});
  e.unary << -5.0, 0.5;
  e.pair(0, 0, 0) = -1.0;
  QpboSolver solver;
  const Labeling r = solver.solve(e);
  EXPECT_EQ(solver.last_fixed(), 2);
  EXPECT_EQ(r.y(0, 0), 0.0);
  EXPECT_EQ(r.y(1, 0), 1.0);
  EXPECT_EQ(r.stats.status, SolveStatus::optimal);
  EXPECT_NEAR(r.stats.bound, 0.5, 1e-12);
  EXPECT_EQ(r.stats.iterations, 0);  // no flow graph was needed

  // A fixed-to-1 indicator turns its pair terms into linear ones: x0 (unary 3, pair +1 with
  // x1) is fixed to 1, then x1 sees unary -0.5 + 1 = 0.5 and no pair term, so it is 1 too.
  Energy g(2, 1, {{0, 1}});
  g.unary << 3.0, -0.5;
  g.pair(0, 0, 0) = 1.0;
  const Labeling s = solver.solve(g);
  EXPECT_EQ(solver.last_fixed(), 2);
  EXPECT_EQ(s.y(0, 0), 1.0);
  EXPECT_EQ(s.y(1, 0), 1.0);
  EXPECT_NEAR(s.stats.bound, 3.5, 1e-12);
}

TEST(Qpbo, SixNodesFourLabelsSparse) {
  for (std::uint64_t seed = 1000; seed < 1004; ++seed) {
    RandomEnergyParams p;
    p.nodes = 6;
    p.labels = 4;  // 24 indicators: 16M states
    p.edge_probability = 0.3;
    p.pairwise_scale = 2.0;
    check_against_enumeration(random_energy(seed, p), MaxFlowAlgorithm::boykov_kolmogorov, seed);
  }
}

TEST(Qpbo, BothAlgorithmsGiveTheSameSolution) {
  // The cut read is the one with the largest source side, unique among all minimum cuts, so
  // y does not depend on the max-flow routine.
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    RandomEnergyParams p;
    p.nodes = 8;
    p.labels = 4;
    p.pairwise_scale = 2.0;
    const Energy e = random_energy(seed, p);
    const Labeling bk = solve_qpbo(e, {MaxFlowAlgorithm::boykov_kolmogorov});
    const Labeling pr = solve_qpbo(e, {MaxFlowAlgorithm::push_relabel});
    EXPECT_NEAR(bk.stats.bound, pr.stats.bound, tolerance(bk.stats.bound)) << seed;
    EXPECT_EQ(bk.y, pr.y) << seed;
    EXPECT_EQ(bk.persistent, pr.persistent) << seed;
  }
}

TEST(Qpbo, SubmodularEnergiesAreSolvedExactly) {
  // Only attractive pairwise scores (p >= 0): -f is submodular, the roof dual is tight and the
  // cut is integral.
  for (std::uint64_t seed = 0; seed < 60; ++seed) {
    RandomEnergyParams p;
    p.nodes = 5;
    p.labels = 3;
    p.only_positive_pairwise = true;
    p.pairwise_scale = 2.0;
    const Energy e = random_energy(seed, p);
    const Labeling r = solve_qpbo(e);
    EXPECT_EQ(r.stats.status, SolveStatus::optimal) << seed;
    EXPECT_NEAR(e.evaluate(r.y), max_any(e), 1e-9) << seed;
  }
}

TEST(Qpbo, SolverReuseGivesTheSameAnswers) {
  QpboSolver solver;
  std::vector<Labeling> first;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    RandomEnergyParams p;
    p.nodes = 2 + static_cast<int>(seed % 7);
    p.labels = 1 + static_cast<int>(seed % 4);
    first.push_back(solver.solve(random_energy(seed, p)));
  }
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    RandomEnergyParams p;
    p.nodes = 2 + static_cast<int>(seed % 7);
    p.labels = 1 + static_cast<int>(seed % 4);
    const Labeling again = solve_qpbo(random_energy(seed, p));
    EXPECT_EQ(again.y, first[seed].y);
    EXPECT_DOUBLE_EQ(again.stats.bound, first[seed].stats.bound);
  }
}

TEST(Qpbo, DegenerateInput) {
  const Labeling empty = solve_qpbo(Energy(0, 3, {}));
  EXPECT_EQ(empty.y.rows(), 0);
  EXPECT_TRUE(empty.label.empty());
  EXPECT_DOUBLE_EQ(empty.stats.bound, 0.0);

  Energy one(1, 3, {});
  one.unary << -1.0, 2.0, 0.5;
  const Labeling r1 = solve_qpbo(one);
  EXPECT_EQ(r1.stats.status, SolveStatus::optimal);
  EXPECT_DOUBLE_EQ(r1.stats.bound, 2.5);  // mode any takes both positive labels
  EXPECT_EQ(r1.y(0, 0), 0.0);
  EXPECT_EQ(r1.y(0, 1), 1.0);
  EXPECT_EQ(r1.y(0, 2), 1.0);
  EXPECT_EQ(r1.label, std::vector<int>{1});  // several ones: the best-scoring of them

  // No edges: separable, always exact.
  Energy no_edges(4, 2, {});
  no_edges.unary << 1, -1, -2, -3, 0.5, 0.25, -1, 1;
  const Labeling r2 = solve_qpbo(no_edges);
  EXPECT_EQ(r2.stats.status, SolveStatus::optimal);
  EXPECT_DOUBLE_EQ(r2.stats.bound, 1 + 0.5 + 0.25 + 1);
  EXPECT_EQ(r2.label, (std::vector<int>{0, 0, 0, 1}));

  // K = 1 with a repulsive pair: x0 x1 both on would cost 5.
  Energy k1(2, 1, {{0, 1}});
  k1.unary << 2.0, 1.0;
  k1.pair(0, 0, 0) = -5.0;
  const Labeling r3 = solve_qpbo(k1);
  EXPECT_GE(r3.stats.bound, 2.0 - 1e-12);
  EXPECT_NEAR(max_any(k1), 2.0, 1e-12);

  Energy bad(2, 2, {{0, 1}});
  bad.unary(1, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(solve_qpbo(bad), InvalidArgument);
  Energy inf(2, 2, {{0, 1}});
  inf.pair(0, 1, 0) = std::numeric_limits<double>::infinity();
  EXPECT_THROW(solve_qpbo(inf), InvalidArgument);
  Energy loop(2, 2, {{1, 1}});
  EXPECT_THROW(solve_qpbo(loop), InvalidArgument);
}

TEST(QpboRounding, DetectionLabelsKeepOnlySingleOnes) {
  Labeling r;
  r.y.resize(4, 3);
  r.y << 1, 0, 0,  //
      1, 1, 0,     //
      0.5, 0, 0,   //
      0, 0, 0;
  EXPECT_EQ(detection_labels(r), (std::vector<int>{0, -1, -1, -1}));
}

TEST(QpboRounding, OneLabelRuleUsesCandidatesAndNeighbours) {
  // Node 0 is decided (label 2). Node 1 is half on labels 0 and 1 and all zero elsewhere;
  // its unary prefers 0 but the pairwise term with node 0 prefers 1.
  Energy e(3, 3, {{0, 1}});
  e.unary << 0, 0, 1,  //
      1, 0, 5,         //
      0, 0.2, 0.1;
  e.pair(0, 2, 1) = 3.0;
  Labeling r;
  r.y.resize(3, 3);
  r.y << 0, 0, 1,   //
      0.5, 0.5, 0,  //
      0, 0, 0;
  // Node 1 never takes label 2 (y = 0 there) despite its unary 5; node 2 has no candidate set
  // and takes its best unary.
  EXPECT_EQ(round_to_one_label(r, e), (std::vector<int>{2, 1, 1}));
}

}  // namespace
}  // namespace scenelab
