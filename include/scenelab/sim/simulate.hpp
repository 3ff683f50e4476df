// Capture and fusion: plans a robot-height Kinect's views in a RoomModel (8 to 9 overlapping
// views turning in place, or one view), renders them (two threads, bit-identical output) and
// fuses them into one gravity-aligned Scene (z up, floor at z = 0) with per-point view, pixel,
// class, instance and ground-truth part piece (Scene::segment). simulate_scene() does it all.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "scenelab/core/scene.hpp"
#include "scenelab/sim/kinect_model.hpp"
#include "scenelab/sim/room_model.hpp"

namespace scenelab::sim {

struct SimParams {
  std::string kind = "office";  ///< "office" or "home"
  std::uint64_t seed = 1;       ///< determines the room, the views and all sensor noise
  bool single_view = false;     ///< one view towards the main furniture instead of `views`
  int views = 9;                ///< multi-view: views turning in place (the paper's figure: 8-9)
  KinectModel kinect;
  double camera_height_min = 1.0;  ///< robot-mounted Kinect height range (metres)
  double camera_height_max = 1.2;
  double tilt_min_deg = 8.0;  ///< downward tilt range of the optical axis
  double tilt_max_deg = 18.0;
  /// Registration and gravity-alignment error of the fused cloud (SLAM, the robot's knowledge
  /// of its Kinect's orientation): per view, a tilt about horizontal axes through the floor
  /// point under the robot (sd per axis, degrees), a yaw error (sd, degrees) and a translation
  /// (sd per axis, metres) between the true and the estimated camera pose. Points are fused with
  /// the estimated pose, which is what Scene::views holds. Zero all three for a perfect fusion.
  double registration_tilt_deg = 0.7;
  double registration_yaw_deg = 0.3;
  double registration_translation = 0.005;
  /// Multi-view only: keep each view's pixels on a checkerboard (u + v + view even), about one
  /// million points from nine views, as a voxel-filtered fused cloud has.
  bool checkerboard = true;
  int threads = 2;  ///< views rendered in parallel; the output does not depend on this
  RoomParams room;

  /// Throws InvalidArgument naming the bad field.
  void validate() const;
};

/// The true and the estimated (registered) pose of one view, camera to world.
struct ViewPlan {
  Eigen::Isometry3d true_pose = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d estimated_pose = Eigen::Isometry3d::Identity();
};

/// Camera to world for a camera at `position` looking along heading `yaw` (radians about z),
/// tilted down by `tilt` (radians). Camera frame: x right, y down, z forward.
Eigen::Isometry3d camera_pose(const Eigen::Vector3d& position, double yaw, double tilt);

/// The views of a scene (deterministic in params.seed).
std::vector<ViewPlan> plan_views(const RoomModel& room, const SimParams& params);

/// Renders the planned views of `room` and fuses them into a Scene.
Scene capture_scene(const RoomModel& room, const SimParams& params);

/// generate_room(params.kind, params.seed, params.room), then capture_scene().
Scene simulate_scene(const SimParams& params);

}  // namespace scenelab::sim
