// Seeded random energies for the inference tests: small graphs with mixed-sign unary and
// pairwise scores, some pairwise entries absent (zero), some node pairs joined in both
// directions; plus a fast exhaustive maximizer for mode `any` with optional fixed indicators.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <random>
#include <vector>

#include "scenelab/core/energy.hpp"

namespace scenelab::testing {

struct RandomEnergyParams {
  int nodes = 5;
  int labels = 3;
  double edge_probability = 0.5;  ///< per ordered pair (i, j), i != j
  double zero_fraction = 0.3;     ///< pairwise entries left absent
  double pairwise_scale = 1.0;    ///< pairwise magnitude relative to unary
  bool only_positive_pairwise = false;
};

inline Energy random_energy(std::uint64_t seed, const RandomEnergyParams& p) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0), score(-1.0, 1.0);
  std::vector<Edge> edges;
  for (int i = 0; i < p.nodes; ++i)
    for (int j = 0; j < p.nodes; ++j)
      if (i != j && unit(rng) < p.edge_probability) edges.push_back({i, j});
  Energy e(p.nodes, p.labels, edges);
  for (int i = 0; i < p.nodes; ++i)
    for (int k = 0; k < p.labels; ++k) e.unary(i, k) = score(rng);
  for (double& v : e.pairwise) {
    const double s = p.pairwise_scale * score(rng);
    v = unit(rng) < p.zero_fraction ? 0.0 : (p.only_positive_pairwise ? std::abs(s) : s);
  }
  return e;
}

/// A large dense energy for the time- and node-limit tests of the exact solver and the MIP: K = 17,
/// every pairwise entry present, pairwise scores `pairwise_scale` times the unary ones.
inline Energy hard_energy(std::uint64_t seed, int nodes, double edge_probability,
                          double pairwise_scale) {
  RandomEnergyParams p;
  p.nodes = nodes;
  p.labels = 17;
  p.edge_probability = edge_probability;
  p.zero_fraction = 0.0;
  p.pairwise_scale = pairwise_scale;
  return random_energy(seed, p);
}

/// Every labelling (exactly_one: states 0..K-1; at_most_one: also -1) whose score is within
/// `tolerance` of the best, by enumeration. Requires (K + 1)^N <= 2^22.
inline std::vector<std::vector<int>> optimal_labelings(const Energy& e, bool with_none,
                                                       double tolerance) {
  const int N = e.num_nodes, S = e.num_labels + (with_none ? 1 : 0);
  std::vector<std::pair<double, std::vector<int>>> all;
  std::vector<int> labels(N, 0);
  double best = -std::numeric_limits<double>::infinity();
  while (true) {
    std::vector<int> y(labels);
    for (int& l : y)
      if (l == e.num_labels) l = -1;
    const double v = e.evaluate(y);
    best = std::max(best, v);
    all.push_back({v, std::move(y)});
    int i = 0;
    while (i < N && ++labels[i] == S) labels[i++] = 0;
    if (i == N) break;
  }
  std::vector<std::vector<int>> out;
  for (auto& [v, y] : all)
    if (v >= best - tolerance) out.push_back(y);
  return out;
}

/// max f over y in {0,1}^{N x K} (mode any) by Gray-code enumeration with incremental updates.
/// fixed[v] = -1 leaves x_v free, 0 or 1 fixes it. Requires N*K <= 26.
inline double max_any(const Energy& e, const std::vector<int>& fixed = {}) {
  const int V = e.num_nodes * e.num_labels, K = e.num_labels;
  // Symmetric coefficient lists: for each indicator, (partner, coefficient).
  std::vector<std::vector<std::pair<int, double>>> partners(V);
  for (int d = 0; d < e.num_edges(); ++d)
    for (int l = 0; l < K; ++l)
      for (int k = 0; k < K; ++k) {
        const double c = e.pair(d, l, k);
        if (c == 0.0) continue;
        const int a = e.edges[d].i * K + l, b = e.edges[d].j * K + k;
        partners[a].push_back({b, c});
        partners[b].push_back({a, c});
      }
  std::vector<int> free_vars;
  std::vector<char> x(V, 0);
  double value = 0.0;
  auto flip = [&](int v) {
    double delta = e.unary(v / K, v % K);
    for (auto [w, c] : partners[v])
      if (x[w]) delta += c;
    if (x[v])
      value -= delta, x[v] = 0;
    else
      value += delta, x[v] = 1;
  };
  for (int v = 0; v < V; ++v) {
    if (!fixed.empty() && fixed[v] >= 0) {
      if (fixed[v] == 1) flip(v);
    } else {
      free_vars.push_back(v);
    }
  }
  double best = value;
  const std::uint64_t count = std::uint64_t{1} << free_vars.size();
  for (std::uint64_t g = 1; g < count; ++g) {
    flip(free_vars[__builtin_ctzll(g)]);
    if (value > best) best = value;
  }
  return best;
}

}  // namespace scenelab::testing
