// Inline parts of mip.hpp (names of the formulations); the GLPK model is built in
// src/inference/mip.cpp so that glpk.h never reaches a user's translation unit.
#pragma once

namespace scenelab {

inline const char* to_string(MipFormulation formulation) {
  switch (formulation) {
    case MipFormulation::paper:
      return "paper";
    case MipFormulation::tight:
      return "tight";
  }
  return "unknown";
}

}  // namespace scenelab
