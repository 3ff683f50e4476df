// Exact one-label MAP with a proof of optimality: dead-end elimination and a split into connected
// components, then per component a depth-first branch and bound whose bounds come from the dual of
// the local-polytope LP tightened by triplet clusters on frustrated triangles, optimized by MPLP
// coordinate ascent (Globerson & Jaakkola 2007; Sontag et al. 2008). Our own code;
// docs/inference.md.
#pragma once

#include <cstdint>
#include <vector>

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
  /// Remove labels by Goldstein's dead-end criterion before the search (no optimum uses them).
  bool eliminate_dead_ends = true;
  /// Solve the connected components of the undecided nodes separately.
  bool split_components = true;
  /// Most triplet clusters added to tighten the LP (0: the plain local polytope).
  int max_triplets = 300;
};

/// Maximizes f under params.constraint. stats.objective = f(label) (the incumbent), stats.bound =
/// a proven upper bound; on return bound - objective <= relative_gap * (1 + |objective|) and
/// status = optimal, unless the time limit was hit (status = time_limit, bound = the largest
/// bound among the subproblems still open). stats.iterations = branch-and-bound nodes.
/// persistent: all 1 when optimal. Throws InvalidArgument for an invalid energy or for
/// constraint = any (use QPBO's persistencies or the MIP for attributes).
Labeling solve_exact(const Energy& energy, const ExactParams& params = {});

/// What solve_exact's reduction leaves before the search: dead-end elimination on the merged
/// node-pair tables (a state s of node i goes when another state s' scores strictly more whatever
/// the neighbours take among their remaining states, so no optimum uses s), then the connected
/// components of the nodes left with more than one state.
struct ExactReduction {
  int num_states = 0;                 ///< K, or K + 1 for at_most_one (state K = no label)
  std::vector<std::uint8_t> allowed;  ///< N x num_states, row-major: 0 = removed
  std::vector<int> component;         ///< per node: its component, -1 when one state is left
  int num_components = 0;
  int removed = 0;  ///< states removed
};

/// The reduction of solve_exact (params.eliminate_dead_ends and split_components as given).
/// Throws like solve_exact.
ExactReduction reduce_for_exact(const Energy& energy, const ExactParams& params = {});

}  // namespace scenelab
