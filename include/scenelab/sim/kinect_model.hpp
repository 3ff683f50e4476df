// KinectModel: the parameters of the simulated first-generation Kinect (640x480, 57 x 43 degree
// field of view, 0.5 to 4.5 m range, depth noise sigma = 1.425e-3 z^2, disparity quantized to
// 1/8 pixel, missing depth at grazing angles, depth edges and on glass) and the pure functions
// that apply it to one ideal depth sample. The renderer (renderer.hpp) calls these per pixel.
#pragma once

#include <cstdint>

#include "scenelab/core/scene.hpp"

namespace scenelab::sim {

struct KinectModel {
  int width = 640;
  int height = 480;
  double horizontal_fov_deg = 57.0;
  double vertical_fov_deg = 43.0;
  double min_range = 0.5;  ///< metres along the optical axis; nearer samples are missing
  double max_range = 4.5;  ///< farther samples are missing
  double noise_coefficient = 1.425e-3;  ///< depth sigma = noise_coefficient * z^2 (metres)
  double baseline = 0.075;              ///< IR projector to camera, metres (for disparity)
  double disparity_focal = 580.0;       ///< IR camera focal length in pixels (for disparity)
  double disparity_step = 0.125;        ///< disparity quantum, pixels (1/8 sub-pixel)
  double grazing_start_deg = 62.0;      ///< incidence angle where dropout starts
  double grazing_max_deg = 80.0;        ///< incidence angle beyond which depth is always missing
  double edge_jump = 0.05;        ///< relative depth jump to a neighbour that marks a depth edge
  double edge_dropout = 0.7;      ///< probability that a depth-edge pixel is missing
  double random_dropout = 0.005;  ///< probability that any pixel is missing
  double rgb_noise_sigma = 3.0;   ///< colour noise, 8-bit units
  /// Low-frequency depth distortion of the device (the Kinect's known systematic error): depth
  /// is scaled by 1 + distortion_amplitude * f(u, v), f a smooth field in [-1, 1] with features
  /// of about distortion_cell pixels, fixed per device (distortion_seed).
  double distortion_amplitude = 0.014;
  double distortion_cell = 140.0;
  std::uint64_t distortion_seed = 0;

  /// Pinhole intrinsics of the RGB/depth camera (registered), from the fields of view.
  Intrinsics intrinsics() const;
  /// Depth noise standard deviation at depth z (metres).
  double depth_sigma(double z) const { return noise_coefficient * z * z; }
  /// Depth after Gaussian noise (standard normal draw `n`) and disparity quantization.
  double measured_depth(double z, double n) const;
  /// Probability that a sample at incidence angle `cos_incidence` (|cos| between ray and normal)
  /// is missing, from the grazing-angle model (1 beyond grazing_max_deg).
  double grazing_dropout(double cos_incidence) const;
  /// Throws InvalidArgument when a field is out of its sensible range.
  void validate() const;
};

}  // namespace scenelab::sim

#include "scenelab/sim/detail/kinect_model_impl.hpp"
