// Block-coordinate Frank-Wolfe for the n-slack structural SVM (Lacoste-Julien, Jaggi, Schmidt,
// Pletscher 2013): the same model, loss and loss-augmented QPBO oracle as train_ssvm, but one
// exact line-search step per example and oracle call instead of a QP over a working set of
// joint constraints. Minimises lambda/2 |w - w0|^2 + 1/n sum_i H_i(w), lambda = 1/C, which is
// the 1-slack problem's optimum (1/2|w|^2 + C xi) at the same C.
#pragma once

#include <cstdint>

#include "scenelab/learning/ssvm.hpp"

namespace scenelab {

/// The dual point of a BCFW run: per example its block (v_i, l_i) of the last iterate and its
/// cached corners, at the C of the run. A run at another C' started from it (a warm start along
/// a C path) scales the blocks and corners by C' / C: every example keeps the same convex
/// combination of its corners (v_i = C sum_y alpha_i(y) psi_i(y) / n, l_i free of C), which is a
/// feasible dual point of the problem at C'.
struct BcfwState {
  double C = 0.0;
  std::vector<Eigen::VectorXd> v_block;
  std::vector<double> l_block;
  std::vector<std::vector<std::pair<Eigen::VectorXd, double>>> corners;  ///< (v, l) at C
};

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
  /// Start from this dual point (rescaled to C) instead of zero; it must come from a run on the
  /// same examples, model layout and prior. The returned average restarts at the warm point.
  const BcfwState* warm_start = nullptr;
  BcfwState* final_state = nullptr;  ///< when set, receives the last iterate's dual point
};

/// Trains model.w in place; history has one record per pass (dual_objective: the FW dual
/// value, primal_objective: dual + gap, violation: the pass's summed duality gap).
TrainResult train_bcfw(Model& model, const std::vector<TrainingExample>& examples,
                       const BcfwParams& params);

}  // namespace scenelab
