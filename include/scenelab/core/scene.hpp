// Scene: a fused RGB-D point cloud and the views that captured it. Per point: position, colour,
// the view that saw it and its pixel there, and optional ground truth (class, object instance)
// and segment id. Stored as parallel arrays; optional arrays are empty when absent.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace scenelab {

/// Pinhole intrinsics of one camera, pixels.
struct Intrinsics {
  int width = 640;
  int height = 480;
  double fx = 525.0;
  double fy = 525.0;
  double cx = 319.5;
  double cy = 239.5;
};

/// One captured view: where the camera was and what it saw.
struct View {
  Eigen::Isometry3d pose =
      Eigen::Isometry3d::Identity();  ///< camera to world (camera: z forward, y down)
  Intrinsics intrinsics;
  cv::Mat rgb;  ///< CV_8UC3 BGR image of intrinsics size, or empty
};

using Rgb = std::array<std::uint8_t, 3>;  ///< r, g, b

/// The unlabelled / absent value for label, instance, segment and view fields.
inline constexpr std::int32_t kNone = -1;

struct Scene {
  std::string kind;                    ///< label set name ("office", "home") or empty
  std::vector<Eigen::Vector3f> xyz;    ///< metres; NaN for an invalid pixel of an organized cloud
  std::vector<Rgb> rgb;                ///< empty or one per point
  std::vector<std::int32_t> view;      ///< empty or one per point: index into views
  std::vector<std::int32_t> pixel_u;   ///< empty or one per point: column in its view
  std::vector<std::int32_t> pixel_v;   ///< empty or one per point: row in its view
  std::vector<std::int32_t> label;     ///< empty or one per point: class (kNone: unlabelled)
  std::vector<std::int32_t> instance;  ///< empty or one per point: object instance (kNone)
  std::vector<std::int32_t> segment;   ///< empty or one per point: segment id (kNone)
  std::vector<View> views;
  int width = 0;  ///< organized clouds: columns (width*height == size()); 0 when unorganized
  int height = 0;
  Eigen::Vector3d sensor_origin = Eigen::Vector3d::Zero();  ///< for single clouds with no views

  std::size_t size() const { return xyz.size(); }
  bool empty() const { return xyz.empty(); }
  bool organized() const { return width > 0 && height > 0; }
  bool has_rgb() const { return !rgb.empty(); }
  bool has_views() const { return !view.empty(); }
  bool has_labels() const { return !label.empty(); }
  bool has_instances() const { return !instance.empty(); }
  bool has_segments() const { return !segment.empty(); }
  /// Points whose coordinates are all finite.
  std::size_t valid_points() const;
  /// Throws InvalidArgument when a present optional array has the wrong size, a view index is out
  /// of range, or width*height disagrees with the point count.
  void check_consistent() const;
};

}  // namespace scenelab

#include "scenelab/core/detail/scene_impl.hpp"
