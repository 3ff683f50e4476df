// One entry point for every solver, chosen by name (the CLI's --inference qpbo|mip|exact and the
// learning module's oracle use it), so callers need not know each solver's parameters.
#pragma once

#include <string>

#include "scenelab/core/energy.hpp"
#include "scenelab/inference/brute_force.hpp"

namespace scenelab {

enum class InferenceMethod { qpbo, mip, exact, brute_force };

const char* to_string(InferenceMethod method);

/// "qpbo" | "mip" | "exact" | "brute_force"; throws InvalidArgument naming the bad value.
InferenceMethod parse_inference_method(const std::string& name);

/// Solves `energy` with `method` under `constraint`:
///  - qpbo: the roof dual (always of the unconstrained problem); `label` is then
///    round_to_one_label (exactly_one), detection_labels (at_most_one) or, for any, the lowest
///    label with y = 1 (-1 if none). y stays half-integral.
///  - mip: solve_mip with the tight formulation and the QPBO result as warm start.
///  - exact: solve_exact (exactly_one, at_most_one); for `any` the tight MIP (also exact).
///  - brute_force: solve_brute_force (tiny energies only).
Labeling solve(const Energy& energy, InferenceMethod method, LabelConstraint constraint);

}  // namespace scenelab

#include "scenelab/inference/detail/solve_impl.hpp"
