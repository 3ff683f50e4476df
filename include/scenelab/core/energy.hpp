// Energy: the labelling problem inference/ solves, independent of features. Maximize
//   f(y) = sum_i sum_k y_ik u_ik + sum_{e=(i,j)} sum_{l,k} y_il y_jk p_e(l,k)
// over y in {0,1}^{N x K}. Scores, not costs: larger is better. Labeling is a solver's answer.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace scenelab {

/// A directed edge between two nodes (segments).
struct Edge {
  int i = 0;
  int j = 0;
  friend bool operator==(const Edge& a, const Edge& b) { return a.i == b.i && a.j == b.j; }
};

/// The objective of one scene. Pairwise blocks are dense K x K per edge, row-major, l indexing
/// node i's label and k node j's label; a zero entry is absent from the model's clique structure
/// (solvers skip zeros).
struct Energy {
  int num_nodes = 0;
  int num_labels = 0;
  Eigen::MatrixXd unary;         ///< num_nodes x num_labels, u_ik
  std::vector<Edge> edges;       ///< directed; (i,j) and (j,i) may both be present
  std::vector<double> pairwise;  ///< edges.size() * K * K, p_e(l,k) at (e*K + l)*K + k

  Energy() = default;
  /// Zero scores for n nodes, k labels and the given edges.
  Energy(int n, int k, std::vector<Edge> e);

  int num_edges() const { return static_cast<int>(edges.size()); }
  double& pair(int e, int l, int k) {
    return pairwise[(static_cast<std::size_t>(e) * num_labels + l) * num_labels + k];
  }
  double pair(int e, int l, int k) const {
    return pairwise[(static_cast<std::size_t>(e) * num_labels + l) * num_labels + k];
  }

  /// f(y) for y given as N x K values (integral or half-integral; products taken as given).
  double evaluate(const Eigen::MatrixXd& y) const;
  /// f(y) for one label per node (label -1: the node takes no label).
  double evaluate(const std::vector<int>& labels) const;
};

/// Checks sizes, finite scores, edge endpoints in range and no self-loops. Returns false and sets
/// `reason` (when given) to what is wrong and where.
bool is_valid_energy(const Energy& energy, std::string* reason = nullptr);
/// Throws InvalidArgument with the reason when the energy is not valid.
void validate_energy(const Energy& energy);

/// How a solver ended.
enum class SolveStatus { optimal, feasible, time_limit, relaxed };

const char* to_string(SolveStatus status);

/// Figures a solver reports about one call.
struct SolverStats {
  std::string method;  ///< "qpbo", "mip_paper", "mip_tight", "exact", "brute_force", ...
  SolveStatus status = SolveStatus::optimal;
  double objective = 0.0;  ///< f at the returned y
  double bound = 0.0;      ///< an upper bound on the optimum of the solved problem
  double seconds = 0.0;
  long long iterations = 0;  ///< solver specific: LPs, branch nodes, flow augmentations
};

/// A solver's answer for one Energy.
struct Labeling {
  Eigen::MatrixXd y;                     ///< N x K, values in {0, 0.5, 1}
  std::vector<std::uint8_t> persistent;  ///< N*K flags (row-major), 1 when y_ik is provably optimal
  std::vector<int> label;                ///< one label per node, -1 when the node has none
  SolverStats stats;

  int num_nodes() const { return static_cast<int>(y.rows()); }
};

}  // namespace scenelab

#include "scenelab/core/detail/energy_impl.hpp"
