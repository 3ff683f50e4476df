// Block-coordinate Frank-Wolfe for the n-slack structural SVM (Lacoste-Julien, Jaggi, Schmidt,
// Pletscher 2013): the same model, loss and loss-augmented QPBO oracle as train_ssvm, but one
// exact line-search step per example and oracle call instead of a QP over a working set of
// joint constraints. Minimises lambda/2 |w - w0|^2 + 1/n sum_i H_i(w), lambda = 1/C, which is
// the 1-slack problem's optimum (1/2|w|^2 + C xi) at the same C.
#pragma once

#include <cstdint>

#include "scenelab/learning/ssvm.hpp"

namespace scenelab {

struct BcfwParams {
  double C = 1.0;
  int passes = 100;             ///< passes over the examples (n oracle calls each)
  double gap_tolerance = 1e-3;  ///< stop when the duality gap of the last pass is below this
  std::uint64_t seed = 1;       ///< example order: a seeded permutation per pass
  bool average = true;          ///< return the weighted average 2/(k(k+1)) sum_t t w_t
  bool round_oracle = false;    ///< as TrainParams::round_oracle
  /// Loss-augmented inference by the exact one-label solver (solve_exact) instead of the QPBO
  /// relaxation: the n-slack SVM over one-label labelings, the labelings test-time inference
  /// returns. A call that hits exact_time_limit or exact_max_nodes uses its incumbent (a valid,
  /// possibly not the most violated, corner).
  bool exact_oracle = false;
  double exact_time_limit = 2.0;
  /// Branch-and-bound nodes per exact oracle call (ExactParams::max_nodes; 0: no limit). A
  /// deterministic budget: the incumbent after it is the oracle's answer.
  long long exact_max_nodes = 0;
  LabelConstraint node_only_constraint = LabelConstraint::any;
  bool progress = false;  ///< one line per pass on stderr
  Eigen::VectorXd prior;  ///< w0 (empty: zero)
  /// Multi-plane steps (Shah, Kolmogorov, Lampert 2015): the last `cache_size` distinct oracle
  /// corners of each example are kept, and after every pass of oracle calls `cache_passes`
  /// cheap passes step each example towards its most violated cached corner (exact line
  /// search, the same dual). 0 turns either off (plain BCFW).
  int cache_size = 8;
  int cache_passes = 5;
};

/// Trains model.w in place; history has one record per pass (dual_objective: the FW dual
/// value, primal_objective: dual + gap, violation: the pass's summed duality gap).
TrainResult train_bcfw(Model& model, const std::vector<TrainingExample>& examples,
                       const BcfwParams& params);

}  // namespace scenelab
