// Exact one-label MAP with a proof of optimality: depth-first branch and bound whose bounds come
// from the dual of the tight local-polytope LP, optimized by MPLP coordinate ascent (Globerson &
// Jaakkola 2007) and warm-started from the parent's messages. Our own code; docs/inference.md.
#pragma once

#include "scenelab/core/energy.hpp"
#include "scenelab/inference/brute_force.hpp"

namespace scenelab {

struct ExactParams {
  double time_limit_seconds = 0;  ///< 0: no limit
  /// exactly_one (labelling) or at_most_one (detection: a zero-score "no label" state is added).
  LabelConstraint constraint = LabelConstraint::exactly_one;
  /// Optimality is declared when bound - value <= relative_gap * (1 + |value|).
  double relative_gap = 1e-9;
  /// > 0: stop after this many branch-and-bound nodes with the incumbent (status feasible,
  /// bound = the largest open bound). A deterministic budget, unlike the time limit.
  long long max_nodes = 0;
};

/// Maximizes f under params.constraint. stats.objective = f(label) (the incumbent), stats.bound =
/// a proven upper bound; on return bound - objective <= relative_gap * (1 + |objective|) and
/// status = optimal, unless the time limit was hit (status = time_limit, bound = the largest
/// bound among the subproblems still open). stats.iterations = branch-and-bound nodes.
/// persistent: all 1 when optimal. Throws InvalidArgument for an invalid energy or for
/// constraint = any (use QPBO's persistencies or the MIP for attributes).
Labeling solve_exact(const Energy& energy, const ExactParams& params = {});

}  // namespace scenelab
