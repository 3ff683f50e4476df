// The renderer: z-buffer rasterization of a RoomModel's box faces into one Kinect view, then the
// sensor model (range, grazing-angle, edge and glass dropout, depth noise and disparity
// quantization from KinectModel) and a shaded, textured, noisy RGB image. Every random draw is a
// hash of (noise seed, pixel), so a view renders identically on any thread.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "scenelab/sim/kinect_model.hpp"
#include "scenelab/sim/room_model.hpp"

namespace scenelab::sim {

/// One renderable face of a room box (world frame).
struct FaceGeometry {
  Eigen::Vector3d centre, normal, tangent_u, tangent_v;  ///< unit normal and tangents
  double half_u = 0, half_v = 0;                         ///< half extents along the tangents
  std::int32_t box = 0, label = kNone, piece = kNone, instance = kNone;
  Material material = Material::kPaint;
  Eigen::Vector3f colour = Eigen::Vector3f::Zero();
  std::uint32_t texture_seed = 0;
};

/// What one view saw. Index of pixel (u, v) is v * width + u.
struct RenderedView {
  int width = 0, height = 0;
  std::vector<float> depth;        ///< measured depth along the optical axis, 0 when missing
  std::vector<std::int32_t> face;  ///< face hit by the pixel's ray (kNone: nothing)
  cv::Mat rgb;                     ///< CV_8UC3 BGR
};

class Renderer {
 public:
  explicit Renderer(const RoomModel& room);

  /// Noise-free z-buffer: depth along the optical axis (0 where nothing is hit) and face index.
  void rasterize(const Eigen::Isometry3d& camera_to_world, const Intrinsics& k,
                 std::vector<float>& depth, std::vector<std::int32_t>& face) const;
  /// A full Kinect view from `camera_to_world` (camera: z forward, y down).
  RenderedView render(const Eigen::Isometry3d& camera_to_world, const KinectModel& kinect,
                      std::uint64_t noise_seed) const;

  const std::vector<FaceGeometry>& faces() const { return faces_; }
  const RoomModel& room() const { return room_; }

 private:
  const RoomModel& room_;
  std::vector<FaceGeometry> faces_;
};

/// A fixed colour per class (BGR), grey for unlabelled, black for missing: for label images.
cv::Vec3b label_colour(std::int32_t label);
/// The view coloured by ground-truth class (black where depth is missing).
cv::Mat label_image(const RenderedView& view, const Renderer& renderer);

}  // namespace scenelab::sim
