// Which sim/ scenes the simulated-scene suites run, and how one is made: seeds 1-3 (the scenes
// the voxel method was tuned on) unless the environment variable SCENELAB_SIM_SEEDS lists others
// ("4,5,6"), in which case the suites print their figures and assert only the structural checks.
#pragma once

#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "scenelab/sim/simulate.hpp"

namespace scenelab::testing {

/// The seeds to run; `custom` is set when they came from SCENELAB_SIM_SEEDS.
inline std::vector<std::uint64_t> sim_seeds(bool& custom) {
  const char* env = std::getenv("SCENELAB_SIM_SEEDS");
  custom = env != nullptr && *env != '\0';
  if (!custom) return {1, 2, 3};
  std::vector<std::uint64_t> seeds;
  std::stringstream in(env);
  std::string item;
  while (std::getline(in, item, ',')) seeds.push_back(std::stoull(item));
  return seeds;
}

/// One fused 9-view scene of sim/ with the room and parameters it was captured from.
struct SimScene {
  sim::SimParams params;
  sim::RoomModel room;
  Scene scene;
};

inline SimScene capture_sim_scene(const std::string& kind, std::uint64_t seed) {
  SimScene out;
  out.params.kind = kind;
  out.params.seed = seed;
  out.room = sim::generate_room(kind, seed);
  out.scene = sim::capture_scene(out.room, out.params);
  return out;
}

}  // namespace scenelab::testing
