// Inline definitions for solve.hpp: dispatch to the four solvers.
#pragma once

#include "scenelab/core/error.hpp"
#include "scenelab/inference/exact.hpp"
#include "scenelab/inference/mip.hpp"
#include "scenelab/inference/qpbo.hpp"

namespace scenelab {

inline const char* to_string(InferenceMethod method) {
  switch (method) {
    case InferenceMethod::qpbo:
      return "qpbo";
    case InferenceMethod::mip:
      return "mip";
    case InferenceMethod::exact:
      return "exact";
    case InferenceMethod::brute_force:
      return "brute_force";
  }
  return "unknown";
}

inline InferenceMethod parse_inference_method(const std::string& name) {
  for (InferenceMethod m : {InferenceMethod::qpbo, InferenceMethod::mip, InferenceMethod::exact,
                            InferenceMethod::brute_force})
    if (name == to_string(m)) return m;
  throw InvalidArgument(
      "unknown inference method '" + name + "' (expected qpbo, mip, exact or brute_force)",
      "inference");
}

inline Labeling solve(const Energy& energy, InferenceMethod method, LabelConstraint constraint) {
  switch (method) {
    case InferenceMethod::qpbo: {
      Labeling r = solve_qpbo(energy);
      if (constraint == LabelConstraint::at_most_one) {
        r.label = detection_labels(r);
      } else if (constraint == LabelConstraint::any) {
        for (int i = 0; i < r.num_nodes(); ++i) {
          r.label[i] = -1;
          for (int k = 0; k < energy.num_labels; ++k)
            if (r.y(i, k) == 1.0) {
              r.label[i] = k;
              break;
            }
        }
      }
      return r;
    }
    case InferenceMethod::mip: {
      const Labeling start = solve_qpbo(energy);
      MipParams params;
      params.constraint = constraint;
      params.warm_start = &start;
      return solve_mip(energy, params);
    }
    case InferenceMethod::exact: {
      if (constraint == LabelConstraint::any) {
        MipParams params;
        params.constraint = constraint;
        return solve_mip(energy, params);
      }
      ExactParams params;
      params.constraint = constraint;
      return solve_exact(energy, params);
    }
    case InferenceMethod::brute_force:
      return solve_brute_force(energy, constraint);
  }
  throw InvalidArgument("unknown inference method", "inference");
}

}  // namespace scenelab
