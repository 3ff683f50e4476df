// Exact MAP by mixed-integer programming with GLPK (glp_intopt), in the paper's three label modes
// (exactly one label per node, at most one, any number) and two formulations: the paper's
// product linearization (for comparison) and a tight local-polytope one. GLPK stays in src/.
#pragma once

#include "scenelab/core/energy.hpp"
#include "scenelab/inference/brute_force.hpp"

namespace scenelab {

enum class MipFormulation {
  /// The paper's MIP: a binary z_e(l,k) for every directed edge e and nonzero p_e(l,k) with
  /// z <= y_il, z <= y_jk and y_il + y_jk - z <= 1 (all three for every term, as the paper states).
  paper,
  /// Edges (i,j) and (j,i) merged into one pair table p_ij; continuous z_ij(l,k) for every label
  /// pair of a joined node pair, with the local-polytope marginalization constraints
  /// sum_k z_ij(l,k) = y_il and sum_l z_ij(l,k) = y_jk (exactly_one). For at_most_one the node's
  /// "no label" state is the slack: both sums <= y and sum_lk z >= sum_l y_il + sum_k y_jk - 1.
  /// For `any` (no one-label structure to exploit) it is the standard linearization of the merged
  /// terms with continuous z: z <= y_a, z <= y_b for p > 0, z >= y_a + y_b - 1 for p < 0.
  tight,
};

const char* to_string(MipFormulation formulation);

struct MipParams {
  LabelConstraint constraint = LabelConstraint::exactly_one;
  MipFormulation formulation = MipFormulation::tight;
  double time_limit_seconds = 0;  ///< 0: no limit (LP and branch and bound together)
  /// A feasible start handed to GLPK as its first incumbent. In the one-label modes its `label`
  /// is used (a -1 in exactly_one is replaced by the node's best unary label); in `any`, its y
  /// with every entry == 1 on and the rest (0 and 0.5) off.
  const Labeling* warm_start = nullptr;
};

/// Solves max f(y) under params.constraint. stats.status: optimal (proved, relative gap 0 up to
/// GLPK's tolerances), feasible (stopped with an incumbent, not proved) or time_limit (the limit
/// was hit; y is the incumbent, or the warm start / the best-unary labelling if none was found).
/// stats.bound is GLPK's best bound (the best open node, or the root LP), so the gap is
/// stats.bound - stats.objective. stats.objective = f(y). stats.iterations = branch-and-bound
/// nodes. persistent is all 1 when optimal, all 0 otherwise. label: the node's label (-1 none;
/// in `any`, the lowest label on).
/// Throws InvalidArgument for an invalid energy, SolverError when GLPK fails.
Labeling solve_mip(const Energy& energy, const MipParams& params = {});

}  // namespace scenelab

#include "scenelab/inference/detail/mip_impl.hpp"
