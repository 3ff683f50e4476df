// Exhaustive MAP by enumeration: the oracle that the real solvers are tested against on tiny
// energies (a few nodes, a few labels). Three label modes, as the paper's three problems:
// exactly one label per node (labelling), at most one (detection), any subset (attributes).
#pragma once

#include "scenelab/core/energy.hpp"

namespace scenelab {

/// How many labels a node may take.
enum class LabelConstraint {
  exactly_one,  ///< sum_k y_ik = 1 (object labelling)
  at_most_one,  ///< sum_k y_ik <= 1 (detection: a node may stay unlabelled)
  any,          ///< no constraint (attributes; the problem QPBO relaxes)
};

const char* to_string(LabelConstraint mode);

/// Enumerates every assignment allowed by `mode` and returns one of maximum f. `y` is 0/1,
/// `label` the node's label (-1 when none; in mode `any`, the lowest label set, or -1).
/// Throws InvalidArgument for an invalid energy or when the search space exceeds 2^26 states.
Labeling solve_brute_force(const Energy& energy, LabelConstraint mode);

}  // namespace scenelab

#include "scenelab/inference/detail/brute_force_impl.hpp"
