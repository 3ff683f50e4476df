// Over-segmentation of a Scene by region growing, as in the paper's section "Segmentation" and
// its authors' code: PCA normals oriented towards each point's camera, then segments grown from
// seeds in a random (seeded) order through neighbours that are close and have similar normals.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "scenelab/core/error.hpp"
#include "scenelab/core/scene.hpp"

namespace scenelab {

/// Thrown when a cloud has no point to segment (no points at all, or none with finite xyz).
class EmptyCloudError : public InvalidArgument {
  using InvalidArgument::InvalidArgument;
};

/// curvature_threshold value that turns the curvature test off (the paper's rule).
inline constexpr double kPaperCurvatureThreshold = 1.0;

/// What happens to the points of segments smaller than min_segment_size.
enum class SmallSegmentPolicy {
  /// Each such point takes the segment of its nearest point in a large segment within
  /// small_segment_merge_radius (repeated until nothing changes, so regions of small segments fill
  /// from their borders
  /// inward);
  /// the small
  /// segments that are still out of reach (isolated clusters) are kept as segments of their own.
  /// Every valid point ends in exactly one segment.
  merge_then_keep,
  /// As merge_then_keep, but the unreachable small segments are dropped (segment kNone).
  merge_then_drop,
  /// No merging: every small segment is dropped (its points get kNone), as PCL does.
  drop,
};

/// The order in which region growing picks its seeds.
enum class SeedOrder {
  random,            ///< a random permutation of the valid points, seeded by `seed` (the paper)
  lowest_curvature,  ///< flattest points first (as pcl::RegionGrowing), ties by point index
};

const char* to_string(SmallSegmentPolicy policy);
const char* to_string(SeedOrder order);

/// Region-growing parameters; the defaults are the paper's and its authors' code.
struct SegmentationParams {
  /// A candidate point q joins when it is within distance_factor * d(q) of the segment point p
  /// it is reached from, d(q) being q's distance from its camera. 0.01 as the authors' code; the
  /// paper's text says 0.1 (set 0.1 for that).
  double distance_factor = 0.01;
  /// ... and when the angle between the (camera-oriented) normals of p and q is below this.
  double normal_angle_deg = 30.0;
  /// Not in the paper (an addition, as pcl::RegionGrowing's curvature test): a point whose
  /// curvature (lambda_min / sum of PCA eigenvalues, 0 flat .. 1/3 isotropic) exceeds this joins
  /// a segment but does not grow it further, so segments stop at creases instead of leaking
  /// around them through the gradual normal change of the PCA window. Any value >= 1 (e.g.
  /// kPaperCurvatureThreshold) disables it: the paper's rule exactly.
  double curvature_threshold = 0.02;
  /// Segments with fewer points are handled by small_segment_policy.
  int min_segment_size = 100;
  SmallSegmentPolicy small_segment_policy = SmallSegmentPolicy::merge_then_keep;
  /// Metres; how far a small segment's point may be from the large segment it is merged into.
  double small_segment_merge_radius = 0.05;
  SeedOrder seed_order = SeedOrder::random;
  std::uint64_t seed = 0;
  /// Unorganized (and fused) clouds: normals by PCA over about normal_neighbours points sampled
  /// evenly from the ball of radius normal_radius_factor * d(p) around the point (0.015 d spans
  /// about 8 Kinect pixels, as the organized window).
  double normal_radius_factor = 0.015;
  int normal_neighbours = 25;
  /// Organized frames: normals by PCA over a 5 x 5 grid of pixels spread over the window of
  /// (2w+1)^2 pixels around the point (every pixel for w <= 2, every (w/2)-th beyond) ...
  int organized_normal_window = 8;
  /// ... keeping only window points within normal_depth_gate * d(p) of p (no mixing of
  /// surfaces across depth discontinuities).
  double normal_depth_gate = 0.03;
  /// Use the image-neighbourhood fast path (8-connected pixels as growth neighbours) when the
  /// cloud is organized and single-view. false: always the general 3D path.
  bool use_organized_fast_path = true;
  /// Threads for normal estimation (the growth itself is sequential).
  int threads = 2;
};

/// Throws InvalidArgument naming the field when a parameter is out of range.
void validate(const SegmentationParams& params);

/// A segment id per point plus what the segmentation computed on the way.
struct Segmentation {
  std::vector<std::int32_t> segment;    ///< per point: 0..num_segments-1, kNone for invalid points
  int num_segments = 0;                 ///< ids are ordered by decreasing size (ties: first point)
  std::vector<int> segment_size;        ///< points per segment
  std::vector<Eigen::Vector3f> normal;  ///< per point, unit, towards its camera; NaN if invalid
  std::vector<float> curvature;         ///< per point, lambda_min / sum(lambda); NaN if invalid
  std::size_t valid_points = 0;         ///< points with finite xyz
  std::size_t merged_points = 0;        ///< points of small segments merged into large ones
  std::size_t dropped_points = 0;       ///< valid points left without a segment (kNone)
  bool organized_path = false;          ///< the image-neighbourhood fast path was used
  /// Per segment: the rank at which region growing created it (0 first). Segments that were
  /// kept although small keep their rank; used by tests of the growth rule.
  std::vector<int> growth_rank;
};

/// The camera position of point p (world frame): the translation of Scene::views[view[p]].pose
/// when the scene has per-point views (and view[p] != kNone); otherwise Scene::sensor_origin
/// (a PCD file's VIEWPOINT, or the origin).
Eigen::Vector3d camera_of_point(const Scene& scene, std::size_t p);

/// True when segment_scene would take the organized fast path: organized, and every point has
/// the same view (points with view kNone aside), or there are no per-point views.
bool is_organized_single_view(const Scene& scene);

/// Normals and curvature only (the same estimator segment_scene uses): organized single-view
/// frames by an image window, other clouds by k nearest neighbours. NaN for invalid points.
void estimate_normals(const Scene& scene, const SegmentationParams& params,
                      std::vector<Eigen::Vector3f>& normal, std::vector<float>& curvature);

/// Segments the scene. Throws EmptyCloudError for an empty or all-NaN cloud, InvalidArgument for
/// an inconsistent scene or bad parameters. Deterministic for a given seed.
Segmentation segment_scene(const Scene& scene, const SegmentationParams& params = {});

}  // namespace scenelab

#include "scenelab/segmentation/detail/segmentation_impl.hpp"
