// Inline parts of qpbo.hpp: merging of the two directions of an edge into one pair table, the
// roof-dual objective at a half-integral point, and the two rules from relaxation to labels.
// The flow-graph construction and the max-flow call are compiled in src/inference/qpbo.cpp.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <utility>

namespace scenelab {

namespace inference_detail {

/// Calls visit(a, b, table) once per unordered node pair {a < b} joined by at least one edge, with
/// `table` (K*K, row-major, row = a's label) the sum of p_(a,b)(l,k) and p_(b,a)(k,l) over every
/// edge between them. `order` and `table` are scratch buffers, reused by the caller.
template <class Visit>
void for_each_merged_pair(const Energy& energy, std::vector<int>& order, std::vector<double>& table,
                          Visit&& visit) {
  const int K = energy.num_labels;
  const int E = energy.num_edges();
  order.resize(E);
  std::iota(order.begin(), order.end(), 0);
  auto key = [&](int e) {
    const Edge& d = energy.edges[e];
    return std::make_pair(std::min(d.i, d.j), std::max(d.i, d.j));
  };
  std::sort(order.begin(), order.end(), [&](int x, int y) { return key(x) < key(y); });
  table.resize(static_cast<std::size_t>(K) * K);
  for (int g = 0; g < E;) {
    const auto [a, b] = key(order[g]);
    std::fill(table.begin(), table.end(), 0.0);
    for (; g < E && key(order[g]) == std::make_pair(a, b); ++g) {
      const int e = order[g];
      const double* p = &energy.pairwise[static_cast<std::size_t>(e) * K * K];
      if (energy.edges[e].i == a) {
        for (int t = 0; t < K * K; ++t) table[t] += p[t];
      } else {
        for (int l = 0; l < K; ++l)
          for (int k = 0; k < K; ++k) table[k * K + l] += p[l * K + k];
      }
    }
    visit(a, b, table.data());
  }
}

/// Neighbour lists of every node: (neighbour, edge, node is the edge's i).
struct Incidence {
  int other;
  int edge;
  bool first;
};

inline std::vector<std::vector<Incidence>> incidence_lists(const Energy& energy) {
  std::vector<std::vector<Incidence>> lists(energy.num_nodes);
  for (int e = 0; e < energy.num_edges(); ++e) {
    lists[energy.edges[e].i].push_back({energy.edges[e].j, e, true});
    lists[energy.edges[e].j].push_back({energy.edges[e].i, e, false});
  }
  return lists;
}

}  // namespace inference_detail

inline const char* to_string(MaxFlowAlgorithm algorithm) {
  switch (algorithm) {
    case MaxFlowAlgorithm::boykov_kolmogorov:
      return "boykov_kolmogorov";
    case MaxFlowAlgorithm::push_relabel:
      return "push_relabel";
  }
  return "unknown";
}

inline Labeling solve_qpbo(const Energy& energy, const QpboParams& params) {
  QpboSolver solver(params);
  return solver.solve(energy);
}

inline double roof_dual_objective(const Energy& energy, const Eigen::MatrixXd& y) {
  validate_energy(energy);
  if (y.rows() != energy.num_nodes || y.cols() != energy.num_labels)
    throw InvalidArgument("y has the wrong shape", "roof_dual_objective");
  const int K = energy.num_labels;
  double value = (y.array() * energy.unary.array()).sum();
  std::vector<int> order;
  std::vector<double> table;
  inference_detail::for_each_merged_pair(energy, order, table, [&](int a, int b, const double* t) {
    for (int l = 0; l < K; ++l)
      for (int k = 0; k < K; ++k) {
        const double p = t[l * K + k];
        if (p > 0) value += p * std::min(y(a, l), y(b, k));
        if (p < 0) value += p * std::max(0.0, y(a, l) + y(b, k) - 1.0);
      }
  });
  return value;
}

inline std::vector<int> detection_labels(const Labeling& relaxed) {
  const int N = static_cast<int>(relaxed.y.rows()), K = static_cast<int>(relaxed.y.cols());
  std::vector<int> labels(N, -1);
  for (int i = 0; i < N; ++i) {
    int ones = 0, which = -1;
    for (int k = 0; k < K; ++k)
      if (relaxed.y(i, k) == 1.0) ++ones, which = k;
    if (ones == 1) labels[i] = which;
  }
  return labels;
}

inline std::vector<int> round_to_one_label(const Labeling& relaxed, const Energy& energy) {
  validate_energy(energy);
  const int N = energy.num_nodes, K = energy.num_labels;
  if (relaxed.y.rows() != N || relaxed.y.cols() != K)
    throw InvalidArgument("relaxed labeling is " + std::to_string(relaxed.y.rows()) + "x" +
                              std::to_string(relaxed.y.cols()) + ", energy is " +
                              std::to_string(N) + "x" + std::to_string(K),
                          "round_to_one_label");
  std::vector<int> labels = detection_labels(relaxed);
  std::vector<std::vector<int>> candidates(N);
  std::vector<int> undecided;
  for (int i = 0; i < N; ++i) {
    if (labels[i] >= 0) continue;
    undecided.push_back(i);
    for (int k = 0; k < K; ++k)
      if (relaxed.y(i, k) == 1.0) candidates[i].push_back(k);
    if (candidates[i].empty())
      for (int k = 0; k < K; ++k)
        if (relaxed.y(i, k) == 0.5) candidates[i].push_back(k);
    if (candidates[i].empty())
      for (int k = 0; k < K; ++k) candidates[i].push_back(k);
    int best = candidates[i][0];
    for (int k : candidates[i])
      if (energy.unary(i, k) > energy.unary(i, best)) best = k;
    labels[i] = best;
  }
  if (undecided.empty()) return labels;
  const auto lists = inference_detail::incidence_lists(energy);
  for (int sweep = 0; sweep < 50; ++sweep) {
    bool changed = false;
    for (int i : undecided) {
      auto local = [&](int k) {
        double score = energy.unary(i, k);
        for (const auto& inc : lists[i])
          score += inc.first ? energy.pair(inc.edge, k, labels[inc.other])
                             : energy.pair(inc.edge, labels[inc.other], k);
        return score;
      };
      int best = labels[i];
      double best_score = local(best);
      for (int k : candidates[i]) {
        const double score = local(k);
        if (score > best_score + 1e-12 * (1.0 + std::abs(best_score))) {
          best_score = score;
          best = k;
        }
      }
      if (best != labels[i]) {
        labels[i] = best;
        changed = true;
      }
    }
    if (!changed) break;
  }
  return labels;
}

}  // namespace scenelab
