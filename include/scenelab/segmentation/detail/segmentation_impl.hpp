// Inline definitions for segmentation.hpp: the small helpers (camera of a point, path choice,
// parameter checks). The normals and the region growing are compiled in src/segmentation/.
#pragma once

#include <cmath>
#include <string>

namespace scenelab {

inline const char* to_string(SmallSegmentPolicy policy) {
  switch (policy) {
    case SmallSegmentPolicy::merge_then_keep:
      return "merge_then_keep";
    case SmallSegmentPolicy::merge_then_drop:
      return "merge_then_drop";
    case SmallSegmentPolicy::drop:
      return "drop";
  }
  return "?";
}

inline const char* to_string(SeedOrder order) {
  switch (order) {
    case SeedOrder::random:
      return "random";
    case SeedOrder::lowest_curvature:
      return "lowest_curvature";
  }
  return "?";
}

inline const char* to_string(GrowthMethod method) {
  switch (method) {
    case GrowthMethod::automatic:
      return "automatic";
    case GrowthMethod::points:
      return "points";
    case GrowthMethod::voxels:
      return "voxels";
  }
  return "?";
}

inline void validate(const SegmentationParams& params) {
  auto fail = [](const std::string& field, const std::string& why) {
    throw InvalidArgument(why, "SegmentationParams::" + field);
  };
  // A ratio that may be off: 0, or finite and at least 1.
  auto off_or_ratio = [&fail](double value, const std::string& field) {
    if (!(value == 0.0 || value >= 1.0) || !std::isfinite(value))
      fail(field, "must be 0 (off) or a finite ratio >= 1");
  };
  if (!(params.distance_factor > 0.0) || !std::isfinite(params.distance_factor) ||
      params.distance_factor >= 1.0)
    fail("distance_factor", "must be in (0, 1)");
  if (!(params.normal_angle_deg > 0.0) || !(params.normal_angle_deg <= 180.0))
    fail("normal_angle_deg", "must be in (0, 180]");
  if (!(params.curvature_threshold >= 0.0)) fail("curvature_threshold", "must be >= 0");
  if (params.min_segment_size < 1) fail("min_segment_size", "must be at least 1");
  if (!(params.small_segment_merge_radius >= 0.0) ||
      !std::isfinite(params.small_segment_merge_radius))
    fail("small_segment_merge_radius", "must be finite and >= 0");
  if (params.normal_neighbours < 3) fail("normal_neighbours", "must be at least 3");
  if (!(params.normal_radius_factor > 0.0) || !std::isfinite(params.normal_radius_factor))
    fail("normal_radius_factor", "must be finite and > 0");
  if (params.organized_normal_window < 1) fail("organized_normal_window", "must be at least 1");
  if (!(params.normal_depth_gate > 0.0) || !std::isfinite(params.normal_depth_gate))
    fail("normal_depth_gate", "must be finite and > 0");
  if (params.threads < 1) fail("threads", "must be at least 1");
  auto positive = [&](double v, const char* field) {
    if (!(v > 0.0) || !std::isfinite(v)) fail(field, "must be finite and > 0");
  };
  auto angle = [&](double v, const char* field) {
    if (!(v > 0.0) || !(v <= 180.0)) fail(field, "must be in (0, 180]");
  };
  positive(params.voxel_size, "voxel_size");
  positive(params.voxel_normal_radius_factor, "voxel_normal_radius_factor");
  positive(params.voxel_normal_min_radius, "voxel_normal_min_radius");
  if (!(params.voxel_step_base >= 0.0) || !std::isfinite(params.voxel_step_base))
    fail("voxel_step_base", "must be finite and >= 0");
  if (!(params.voxel_step_per_d2 >= 0.0) || !std::isfinite(params.voxel_step_per_d2))
    fail("voxel_step_per_d2", "must be finite and >= 0");
  if (!(params.voxel_step_base + params.voxel_step_per_d2 > 0.0))
    fail("voxel_step_base", "voxel_step_base + voxel_step_per_d2 must be > 0");
  angle(params.voxel_local_angle_deg, "voxel_local_angle_deg");
  angle(params.voxel_region_angle_deg, "voxel_region_angle_deg");
  if (!(params.voxel_merge_angle_deg >= 0.0) || !(params.voxel_merge_angle_deg <= 180.0))
    fail("voxel_merge_angle_deg", "must be in [0, 180] (0: no merge pass)");
  if (!(params.voxel_colour_distance >= 0.0) || !std::isfinite(params.voxel_colour_distance))
    fail("voxel_colour_distance", "must be finite and >= 0 (0: off)");
  if (!(params.voxel_region_colour_distance >= 0.0) ||
      !std::isfinite(params.voxel_region_colour_distance))
    fail("voxel_region_colour_distance", "must be finite and >= 0 (0: off)");
  if (!(params.voxel_merge_colour_distance >= 0.0) ||
      !std::isfinite(params.voxel_merge_colour_distance))
    fail("voxel_merge_colour_distance", "must be finite and >= 0 (0: off)");
  if (!(params.voxel_merge_chroma_distance >= 0.0) ||
      !std::isfinite(params.voxel_merge_chroma_distance))
    fail("voxel_merge_chroma_distance", "must be finite and >= 0 (0: off)");
  if (!(params.voxel_merge_colour_jump >= 0.0) || !std::isfinite(params.voxel_merge_colour_jump))
    fail("voxel_merge_colour_jump", "must be finite and >= 0 (0: off)");
  off_or_ratio(params.voxel_colour_ratio, "voxel_colour_ratio");
  off_or_ratio(params.voxel_merge_colour_ratio, "voxel_merge_colour_ratio");
  if (!(params.voxel_merge_radius >= 0.0) || !std::isfinite(params.voxel_merge_radius))
    fail("voxel_merge_radius", "must be finite and >= 0");
  if (params.voxel_step_ancestors < 0) fail("voxel_step_ancestors", "must be >= 0");
  if (!(params.voxel_absorb_score >= 0.0)) fail("voxel_absorb_score", "must be >= 0");
  if (params.voxel_min_segment_size < 1) fail("voxel_min_segment_size", "must be at least 1");
  if (params.voxel_min_segment_size_under_cap < 0)
    fail("voxel_min_segment_size_under_cap", "must be >= 0 (0: off)");
  if (params.voxel_leftover_size < 0) fail("voxel_leftover_size", "must be >= 0 (0: off)");
  if (!(params.voxel_leftover_ratio >= 1.0) || !std::isfinite(params.voxel_leftover_ratio))
    fail("voxel_leftover_ratio", "must be finite and >= 1");
  off_or_ratio(params.voxel_leftover_surface_ratio, "voxel_leftover_surface_ratio");
  if (!(params.voxel_leftover_gap >= 0.0 && params.voxel_leftover_gap <= 0.5))
    fail("voxel_leftover_gap", "must be in [0, 0.5] metres (0: off)");
  if (params.voxel_leftover_flush_size < 0)
    fail("voxel_leftover_flush_size", "must be >= 0 (0: off)");
  if (!(params.voxel_layer_overlap >= 0.0 && params.voxel_layer_overlap <= 1.0))
    fail("voxel_layer_overlap", "must be in [0, 1] (0: off)");
  if (!(params.voxel_merge_region_step >= 0.0 && params.voxel_merge_region_step < 1.0))
    fail("voxel_merge_region_step", "must be in [0, 1) metres (0: off)");
  if (!(params.voxel_split_step >= 0.0 && params.voxel_split_step < 1.0))
    fail("voxel_split_step", "must be in [0, 1) metres (0: off)");
  if (!(params.voxel_split_cut_smoothness >= 0.0 && params.voxel_split_cut_smoothness <= 100.0))
    fail("voxel_split_cut_smoothness", "must be in [0, 100] (0: the two-means partition)");
  if (!(params.voxel_split_tilt_deg >= 0.0 && params.voxel_split_tilt_deg <= 45.0))
    fail("voxel_split_tilt_deg", "must be in [0, 45] degrees (0: off)");
  if (!(params.voxel_split_crease_deg >= 0.0 && params.voxel_split_crease_deg <= 45.0))
    fail("voxel_split_crease_deg", "must be in [0, 45] degrees (0: off)");
  if (!(params.voxel_slab_edge >= 0.0 && params.voxel_slab_edge < 0.2))
    fail("voxel_slab_edge", "must be in [0, 0.2) metres (0: off)");
  if (!(params.voxel_slab_band >= 0.0 && params.voxel_slab_band < 0.5))
    fail("voxel_slab_band", "must be in [0, 0.5) metres (0: off)");
  if (!(params.voxel_slab_band_outlier >= 0.0) || !std::isfinite(params.voxel_slab_band_outlier))
    fail("voxel_slab_band_outlier", "must be finite and >= 0 metres (0: off)");
  if (!(params.voxel_front_band >= 0.0 && params.voxel_front_band < 0.5))
    fail("voxel_front_band", "must be in [0, 0.5) metres (0: off)");
  if (!(params.voxel_leg_strip_drop >= 0.0 && params.voxel_leg_strip_drop < 1.0))
    fail("voxel_leg_strip_drop", "must be in [0, 1) metres (0: off)");
  if (!(params.voxel_leg_strip_recess >= 0.0 && params.voxel_leg_strip_recess < 0.5))
    fail("voxel_leg_strip_recess", "must be in [0, 0.5) metres (0: off)");
  if (!(params.voxel_border_colour_weight >= 0.0 && params.voxel_border_colour_weight <= 100.0))
    fail("voxel_border_colour_weight", "must be in [0, 100] (0: planes only)");
  if (!(params.voxel_border_keep >= 0.0 && params.voxel_border_keep <= 100.0))
    fail("voxel_border_keep", "must be in [0, 100]");
  if (!(params.voxel_colour_split >= 0.0) || !std::isfinite(params.voxel_colour_split))
    fail("voxel_colour_split", "must be finite and >= 0 (0: off)");
  if (!(params.voxel_colour_split_chroma >= 0.0) ||
      !std::isfinite(params.voxel_colour_split_chroma))
    fail("voxel_colour_split_chroma", "must be finite and >= 0 (0: off)");
  if (!(params.voxel_texture_split >= 0.0) || !std::isfinite(params.voxel_texture_split))
    fail("voxel_texture_split", "must be finite and >= 0 (0: off)");
  if (params.voxel_max_segments < 0) fail("voxel_max_segments", "must be >= 0 (0: no cap)");
  if (!(params.voxel_max_segments_risk >= 0.0))
    fail("voxel_max_segments_risk", "must be >= 0 (infinity: no limit)");
  if (!params.up.allFinite() || !(params.up.stableNorm() > 0.0))
    fail("up", "must have finite components and a non-zero norm");
}

inline GrowthMethod resolve_method(const Scene& scene, const SegmentationParams& params) {
  if (params.method != GrowthMethod::automatic) return params.method;
  return is_organized_single_view(scene) ? GrowthMethod::points : GrowthMethod::voxels;
}

inline Eigen::Vector3d camera_of_point(const Scene& scene, std::size_t p) {
  if (scene.has_views() && p < scene.view.size()) {
    const std::int32_t v = scene.view[p];
    if (v != kNone && v >= 0 && static_cast<std::size_t>(v) < scene.views.size())
      return scene.views[static_cast<std::size_t>(v)].pose.translation();
  }
  return scene.sensor_origin;
}

inline bool is_organized_single_view(const Scene& scene) {
  if (!scene.organized()) return false;
  if (static_cast<std::size_t>(scene.width) * static_cast<std::size_t>(scene.height) !=
      scene.size())
    return false;
  if (!scene.has_views()) return true;
  std::int32_t first = kNone;
  for (std::int32_t v : scene.view) {
    if (v == kNone) continue;
    if (first == kNone) first = v;
    if (v != first) return false;
  }
  return true;
}

}  // namespace scenelab
