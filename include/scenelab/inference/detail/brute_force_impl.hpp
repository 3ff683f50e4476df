// Inline definition of solve_brute_force: odometer enumeration over per-node states.
#pragma once

#include <chrono>
#include <cmath>
#include <limits>

#include "scenelab/core/error.hpp"

namespace scenelab {

inline const char* to_string(LabelConstraint mode) {
  switch (mode) {
    case LabelConstraint::exactly_one:
      return "exactly_one";
    case LabelConstraint::at_most_one:
      return "at_most_one";
    case LabelConstraint::any:
      return "any";
  }
  return "unknown";
}

inline Labeling solve_brute_force(const Energy& energy, LabelConstraint mode) {
  validate_energy(energy);
  const auto start = std::chrono::steady_clock::now();
  const int N = energy.num_nodes, K = energy.num_labels;
  // A node's state: in exactly_one a label 0..K-1; in at_most_one 0..K (K = none); in any a
  // bit mask over the K labels.
  long long states_per_node = mode == LabelConstraint::exactly_one   ? K
                              : mode == LabelConstraint::at_most_one ? K + 1
                                                                     : (1LL << K);
  double log_space = N * std::log2(static_cast<double>(states_per_node));
  if (K > 20 || log_space > 26.0)
    throw InvalidArgument(
        "search space too large for brute force (2^" + std::to_string(log_space) + " states)",
        "solve_brute_force");

  auto to_y = [&](const std::vector<long long>& state, Eigen::MatrixXd& y) {
    y.setZero();
    for (int i = 0; i < N; ++i) {
      if (mode == LabelConstraint::any) {
        for (int k = 0; k < K; ++k)
          if (state[i] >> k & 1) y(i, k) = 1.0;
      } else if (state[i] < K) {
        y(i, state[i]) = 1.0;
      }
    }
  };

  std::vector<long long> state(N, 0), best_state(N, 0);
  Eigen::MatrixXd y(N, K);
  double best = -std::numeric_limits<double>::infinity();
  long long visited = 0;
  while (true) {
    to_y(state, y);
    const double value = energy.evaluate(y);
    ++visited;
    if (value > best) {
      best = value;
      best_state = state;
    }
    int i = 0;
    while (i < N && ++state[i] == states_per_node) state[i++] = 0;
    if (i == N) break;
  }

  Labeling result;
  result.y.resize(N, K);
  to_y(best_state, result.y);
  result.persistent.assign(static_cast<std::size_t>(N) * K, 1);
  result.label.assign(N, -1);
  for (int i = 0; i < N; ++i)
    for (int k = 0; k < K; ++k)
      if (result.y(i, k) == 1.0) {
        result.label[i] = k;
        break;
      }
  result.stats.method = "brute_force";
  result.stats.status = SolveStatus::optimal;
  result.stats.objective = best;
  result.stats.bound = best;
  result.stats.iterations = visited;
  result.stats.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace scenelab
