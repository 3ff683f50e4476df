// Inline definitions for energy.hpp.
#pragma once

#include <cmath>

#include "scenelab/core/error.hpp"

namespace scenelab {

inline Energy::Energy(int n, int k, std::vector<Edge> e)
    : num_nodes(n),
      num_labels(k),
      unary(Eigen::MatrixXd::Zero(n, k)),
      edges(std::move(e)),
      pairwise(edges.size() * static_cast<std::size_t>(k) * k, 0.0) {}

inline double Energy::evaluate(const Eigen::MatrixXd& y) const {
  double value = (y.array() * unary.array()).sum();
  const int K = num_labels;
  for (int e = 0; e < num_edges(); ++e) {
    const int i = edges[e].i, j = edges[e].j;
    for (int l = 0; l < K; ++l) {
      if (y(i, l) == 0.0) continue;
      for (int k = 0; k < K; ++k) value += y(i, l) * y(j, k) * pair(e, l, k);
    }
  }
  return value;
}

inline double Energy::evaluate(const std::vector<int>& labels) const {
  double value = 0.0;
  for (int i = 0; i < num_nodes; ++i)
    if (labels[i] >= 0) value += unary(i, labels[i]);
  for (int e = 0; e < num_edges(); ++e) {
    const int li = labels[edges[e].i], lj = labels[edges[e].j];
    if (li >= 0 && lj >= 0) value += pair(e, li, lj);
  }
  return value;
}

inline bool is_valid_energy(const Energy& energy, std::string* reason) {
  auto fail = [&](const std::string& why) {
    if (reason) *reason = why;
    return false;
  };
  if (energy.num_nodes < 0) return fail("negative node count");
  if (energy.num_labels < 1) return fail("num_labels must be at least 1");
  if (energy.unary.rows() != energy.num_nodes || energy.unary.cols() != energy.num_labels)
    return fail("unary is " + std::to_string(energy.unary.rows()) + "x" +
                std::to_string(energy.unary.cols()) + ", expected " +
                std::to_string(energy.num_nodes) + "x" + std::to_string(energy.num_labels));
  const std::size_t K = static_cast<std::size_t>(energy.num_labels);
  if (energy.pairwise.size() != energy.edges.size() * K * K)
    return fail("pairwise has " + std::to_string(energy.pairwise.size()) + " entries, expected " +
                std::to_string(energy.edges.size() * K * K));
  for (int i = 0; i < energy.num_nodes; ++i)
    for (int k = 0; k < energy.num_labels; ++k)
      if (!std::isfinite(energy.unary(i, k)))
        return fail("unary score of node " + std::to_string(i) + " label " + std::to_string(k) +
                    " is not finite");
  for (std::size_t e = 0; e < energy.edges.size(); ++e) {
    const Edge& edge = energy.edges[e];
    if (edge.i < 0 || edge.i >= energy.num_nodes || edge.j < 0 || edge.j >= energy.num_nodes)
      return fail("edge " + std::to_string(e) + " (" + std::to_string(edge.i) + "," +
                  std::to_string(edge.j) + ") names a node outside 0.." +
                  std::to_string(energy.num_nodes - 1));
    if (edge.i == edge.j) return fail("edge " + std::to_string(e) + " is a self-loop");
    for (std::size_t t = 0; t < K * K; ++t)
      if (!std::isfinite(energy.pairwise[e * K * K + t]))
        return fail("pairwise score of edge " + std::to_string(e) + " entry " + std::to_string(t) +
                    " is not finite");
  }
  return true;
}

inline void validate_energy(const Energy& energy) {
  std::string reason;
  if (!is_valid_energy(energy, &reason)) throw InvalidArgument(reason, "energy");
}

inline const char* to_string(SolveStatus status) {
  switch (status) {
    case SolveStatus::optimal:
      return "optimal";
    case SolveStatus::feasible:
      return "feasible";
    case SolveStatus::time_limit:
      return "time_limit";
    case SolveStatus::relaxed:
      return "relaxed";
  }
  return "unknown";
}

}  // namespace scenelab
