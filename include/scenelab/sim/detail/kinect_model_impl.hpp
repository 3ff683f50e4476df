// Inline definitions for kinect_model.hpp.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "scenelab/core/error.hpp"

namespace scenelab::sim {

inline Intrinsics KinectModel::intrinsics() const {
  const double deg = std::numbers::pi / 180.0;
  Intrinsics k;
  k.width = width;
  k.height = height;
  k.fx = 0.5 * width / std::tan(0.5 * horizontal_fov_deg * deg);
  k.fy = 0.5 * height / std::tan(0.5 * vertical_fov_deg * deg);
  k.cx = 0.5 * width - 0.5;
  k.cy = 0.5 * height - 0.5;
  return k;
}

inline double KinectModel::measured_depth(double z, double n) const {
  const double noisy = z + depth_sigma(z) * n;
  if (noisy <= 0.0) return 0.0;
  const double bf = baseline * disparity_focal;
  const double disparity = bf / noisy;
  const double quantized =
      disparity_step > 0.0 ? std::round(disparity / disparity_step) * disparity_step : disparity;
  return quantized > 0.0 ? bf / quantized : 0.0;
}

inline double KinectModel::grazing_dropout(double cos_incidence) const {
  const double deg = std::numbers::pi / 180.0;
  const double angle = std::acos(std::clamp(cos_incidence, 0.0, 1.0)) / deg;
  if (angle <= grazing_start_deg) return 0.0;
  if (angle >= grazing_max_deg) return 1.0;
  const double t = (angle - grazing_start_deg) / (grazing_max_deg - grazing_start_deg);
  return t * t;
}

inline void KinectModel::validate() const {
  auto fail = [](const std::string& what) { throw InvalidArgument(what, "KinectModel"); };
  if (width < 8 || height < 8 || width > 8192 || height > 8192)
    fail("image size " + std::to_string(width) + "x" + std::to_string(height) + " out of range");
  if (!(horizontal_fov_deg > 1.0 && horizontal_fov_deg < 170.0) ||
      !(vertical_fov_deg > 1.0 && vertical_fov_deg < 170.0))
    fail("field of view out of (1, 170) degrees");
  if (!(min_range > 0.0) || !(max_range > min_range))
    fail("range must satisfy 0 < min_range < max_range");
  if (!(noise_coefficient >= 0.0) || !(baseline > 0.0) || !(disparity_focal > 0.0) ||
      !(disparity_step >= 0.0))
    fail("noise coefficient, baseline, disparity focal and step must be non-negative");
  if (!(grazing_start_deg >= 0.0) || !(grazing_max_deg > grazing_start_deg) ||
      !(grazing_max_deg <= 90.0))
    fail("grazing angles must satisfy 0 <= start < max <= 90");
  if (!(edge_dropout >= 0.0 && edge_dropout <= 1.0) ||
      !(random_dropout >= 0.0 && random_dropout <= 1.0) || !(edge_jump > 0.0))
    fail("dropout probabilities must be in [0, 1] and edge_jump positive");
  if (!(rgb_noise_sigma >= 0.0)) fail("rgb_noise_sigma must be non-negative");
  if (!(distortion_amplitude >= 0.0 && distortion_amplitude < 0.2) || !(distortion_cell > 1.0))
    fail("distortion_amplitude must be in [0, 0.2) and distortion_cell > 1");
}

}  // namespace scenelab::sim
