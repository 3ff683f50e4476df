// The voxel (fused-scene) method of segment_scene (GrowthMethod::voxels): voxel grid, normals
// over the voxel centroids, region growing with smoothness, plane and step tests, a merge pass of
// compatible adjacent segments and the small-segment policy, all at voxel level; then the points
// of voxels at a segment border choose between the adjacent segments (border points).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "scenelab/core/scene.hpp"
#include "scenelab/segmentation/segmentation.hpp"

namespace scenelab::detail {

/// Per point: a segment rank (creation order of the segment that finally holds it; kNone for
/// invalid or dropped points). Ranks are in [0, num_ranks); not every rank is used.
struct VoxelGrowth {
  std::vector<std::int32_t> rank;
  int num_ranks = 0;
  std::size_t voxels = 0;
  std::size_t merged_points = 0;
  std::size_t dropped_points = 0;
  /// The minimum segment size the result was made at (voxel_min_segment_size_under_cap when
  /// that run ended within the cap, else voxel_min_segment_size).
  int min_segment_size = 0;
};

/// valid: the finite points (ascending); camera and depth: per point (all points). normal and
/// curvature (sized scene.size(), NaN-filled by the caller) receive each valid point's voxel
/// normal and curvature. With segment == false only the normals are computed.
VoxelGrowth grow_voxels(const Scene& scene, const std::vector<std::uint32_t>& valid,
                        const std::vector<Eigen::Vector3f>& camera, const std::vector<float>& depth,
                        const SegmentationParams& params, bool segment,
                        std::vector<Eigen::Vector3f>& normal, std::vector<float>& curvature);

}  // namespace scenelab::detail
