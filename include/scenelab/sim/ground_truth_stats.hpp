// Shape statistics of ground-truth segments with the definitions of the Cornell node features
// (the paper's N6, N7, N8): centroid_z, zExtent, horizontalExtent and normal_z. The one place
// where these definitions are written down for the simulator; features/ should compute the same
// columns the same way. Used to check the simulator against ../shared/data/cornell/.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "scenelab/core/scene.hpp"

namespace scenelab::sim {

/// The four shape columns of one segment. Input points are in the gravity-aligned world frame
/// (z up, metres, floor at z = 0), as the paper aligns its clouds before computing features.
struct SegmentShape {
  std::int32_t segment = kNone;   ///< group id (Scene::segment, or kNone when grouped otherwise)
  std::int32_t label = kNone;     ///< the group's class (majority of its points)
  std::int32_t instance = kNone;  ///< the group's instance (majority)
  std::size_t points = 0;
  /// Mean z of the points: height above the floor (real floors: median 0.00, tables 0.72).
  double centroid_z = 0.0;
  /// max z - min z over the points (noise and registration widen it: real paper is 0.05).
  double z_extent = 0.0;
  /// Length of the points' horizontal (xy) projection along its principal axis (the
  /// eigenvector of the 2x2 xy covariance with the larger eigenvalue): max - min of the
  /// projections. Invariant to horizontal rotation, as the paper requires of its features
  /// (a computer case front 0.19 m wide gives 0.19 at any heading).
  double horizontal_extent = 0.0;
  /// z component of the unit segment normal: the eigenvector of the 3x3 scatter matrix with the
  /// smallest eigenvalue, oriented towards the camera that captured the segment (r . n < 0 for
  /// r the ray from the camera centre to the centroid). Signed: floors +1, walls ~0, the back
  /// of a reclined chair backrest negative (real chairBack median -0.23).
  double normal_z = 0.0;
};

/// The statistics of `points` seen from `camera` (world frame). Requires at least 3 points.
SegmentShape segment_shape(const std::vector<Eigen::Vector3d>& points,
                           const Eigen::Vector3d& camera);

enum class GroupBy {
  kSegment,        ///< by Scene::segment (the simulator's ground-truth part pieces)
  kInstanceLabel,  ///< by (instance, label)
};

/// Shapes of every labelled group (label != kNone) with at least `min_points` valid points.
/// The camera of a group is the mean of the centres of the views of its points (or
/// Scene::sensor_origin when the scene has no views). Throws InvalidArgument when the scene
/// lacks labels, or the grouping's fields.
std::vector<SegmentShape> ground_truth_shapes(const Scene& scene, GroupBy group = GroupBy::kSegment,
                                              std::size_t min_points = 200);

/// The q-quantile (0..1) of `values` with linear interpolation between order statistics
/// (numpy's default); NaN for an empty input.
double quantile(std::vector<double> values, double q);

}  // namespace scenelab::sim

#include "scenelab/sim/detail/ground_truth_stats_impl.hpp"
