// Inline definitions for scene.hpp.
#pragma once

#include "scenelab/core/error.hpp"

namespace scenelab {

inline std::size_t Scene::valid_points() const {
  std::size_t n = 0;
  for (const auto& p : xyz) n += p.allFinite() ? 1 : 0;
  return n;
}

inline void Scene::check_consistent() const {
  const std::size_t n = size();
  auto check = [&](std::size_t got, const char* name) {
    if (got != 0 && got != n)
      throw InvalidArgument(std::string(name) + " has " + std::to_string(got) + " entries for " +
                                std::to_string(n) + " points",
                            "scene");
  };
  check(rgb.size(), "rgb");
  check(view.size(), "view");
  check(pixel_u.size(), "pixel_u");
  check(pixel_v.size(), "pixel_v");
  check(label.size(), "label");
  check(instance.size(), "instance");
  check(segment.size(), "segment");
  if (organized() && static_cast<std::size_t>(width) * height != n)
    throw InvalidArgument("organized as " + std::to_string(width) + "x" + std::to_string(height) +
                              " but has " + std::to_string(n) + " points",
                          "scene");
  for (std::size_t p = 0; p < view.size(); ++p)
    if (view[p] != kNone && (view[p] < 0 || view[p] >= static_cast<std::int32_t>(views.size())))
      throw InvalidArgument("point " + std::to_string(p) + " names view " +
                                std::to_string(view[p]) + " of " + std::to_string(views.size()),
                            "scene");
}

}  // namespace scenelab
