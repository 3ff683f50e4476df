// Tests of segment_scene: coverage (every valid point in exactly one segment), the growth rule
// checked by brute force (connected, and no rule edge between segments the seed order allows),
// determinism, small-segment policies, normal orientation, typed errors, and known geometry.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <set>

#include "check_coverage.hpp"
#include "scenelab/segmentation/quality.hpp"
#include "scenelab/segmentation/segmentation.hpp"
#include "segmentation/synthetic_scene.hpp"

namespace scenelab {
namespace {

using testing::Box;

/// A small fused (unorganized) room: two views of 64x48, mild noise, a few NaN points mixed in.
Scene small_fused(double noise = 0.001) {
  Scene s = testing::fused_room(2, 64, 48, noise);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t p = 0; p < s.size(); p += 97) {
    s.xyz[p] = Eigen::Vector3f(nan, nan, nan);
    s.label[p] = kNone;
  }
  return s;
}

Scene small_frame(double noise = 0.001) {
  return testing::render_frame(
      testing::room_boxes(), testing::look_at({1.2, 1.5, 1.8}, {-0.3, 0.6, -1.5}), 160, 120, noise);
}

/// The synthetic frames here are 4 to 16 times coarser than a Kinect's 640 x 480, so the
/// thresholds tied to pixel spacing are scaled: a wider distance factor, a smaller window.
SegmentationParams low_res() {
  SegmentationParams prm = SegmentationParams::paper();  // the per-point rule on every cloud
  prm.distance_factor = 0.04;
  prm.organized_normal_window = 2;
  prm.normal_radius_factor = 0.06;
  return prm;
}

/// The growth rule p -> q: q within distance_factor * d(q) of p, normals within the angle.
bool rule(const Scene& s, const Segmentation& seg, const SegmentationParams& prm, std::size_t p,
          std::size_t q) {
  // Computed in float exactly as the implementation does.
  const float dq = (s.xyz[q] - camera_of_point(s, q).cast<float>()).norm();
  const float t = static_cast<float>(prm.distance_factor) * dq;
  if ((s.xyz[p] - s.xyz[q]).squaredNorm() >= t * t) return false;
  return seg.normal[p].dot(seg.normal[q]) >=
         static_cast<float>(std::cos(prm.normal_angle_deg * M_PI / 180.0));
}

bool image_neighbours(const Scene& s, std::size_t p, std::size_t q) {
  const int w = s.width;
  const int du = std::abs(static_cast<int>(p % w) - static_cast<int>(q % w));
  const int dv = std::abs(static_cast<int>(p / w) - static_cast<int>(q / w));
  return p != q && du <= 1 && dv <= 1;
}

/// Brute force over all pairs: each segment is connected under the rule, and a rule edge p -> q
/// from segment A to another segment B, p flat enough to grow, only exists when B was grown
/// before A.
void check_growth_rule(const Scene& s, const Segmentation& seg, const SegmentationParams& prm,
                       bool organized) {
  std::vector<std::size_t> valid;
  for (std::size_t p = 0; p < s.size(); ++p)
    if (s.xyz[p].allFinite()) valid.push_back(p);
  std::vector<std::size_t> parent(s.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](std::size_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  int violations = 0;
  for (std::size_t a = 0; a < valid.size(); ++a)
    for (std::size_t b = 0; b < valid.size(); ++b) {
      const std::size_t p = valid[a], q = valid[b];
      if (p == q) continue;
      if (organized && !image_neighbours(s, p, q)) continue;
      if (!rule(s, seg, prm, p, q)) continue;
      const int sp = seg.segment[p], sq = seg.segment[q];
      if (sp == sq) {
        parent[find(p)] = find(q);
      } else if (seg.curvature[p] <= static_cast<float>(prm.curvature_threshold) &&
                 seg.growth_rank[static_cast<std::size_t>(sq)] >
                     seg.growth_rank[static_cast<std::size_t>(sp)]) {
        ++violations;
      }
    }
  EXPECT_EQ(violations, 0) << "rule edges into segments grown later";
  std::map<int, std::set<std::size_t>> roots;
  for (std::size_t p : valid) roots[seg.segment[p]].insert(find(p));
  for (const auto& [id, r] : roots) EXPECT_EQ(r.size(), 1u) << "segment " << id << " not connected";
}

using testing::check_coverage;

TEST(Segmentation, EveryValidPointInExactlyOneSegmentUnorganized) {
  const Scene s = small_fused();
  const Segmentation seg = segment_scene(s, low_res());
  EXPECT_FALSE(seg.organized_path);
  check_coverage(s, seg);
  EXPECT_EQ(seg.dropped_points, 0u);
}

TEST(Segmentation, EveryValidPointInExactlyOneSegmentOrganized) {
  const Scene s = small_frame();
  const Segmentation seg = segment_scene(s, low_res());
  EXPECT_TRUE(seg.organized_path);
  check_coverage(s, seg);
}

TEST(Segmentation, SegmentsFollowTheGrowthRuleUnorganized) {
  const Scene s = testing::fused_room(2, 40, 30, 0.002);
  SegmentationParams prm = low_res();
  prm.min_segment_size = 1;  // no merging: the raw growth result
  const Segmentation seg = segment_scene(s, prm);
  EXPECT_GT(seg.num_segments, 3);
  check_growth_rule(s, seg, prm, false);
}

TEST(Segmentation, SegmentsFollowTheGrowthRuleWithPaperThreshold) {
  const Scene s = testing::fused_room(2, 40, 30, 0.002);
  SegmentationParams prm = low_res();
  prm.min_segment_size = 1;
  prm.distance_factor = 0.1;  // the paper's text
  prm.seed = 7;
  const Segmentation seg = segment_scene(s, prm);
  check_growth_rule(s, seg, prm, false);
}

TEST(Segmentation, SegmentsFollowTheGrowthRuleOrganized) {
  const Scene s = testing::render_frame(
      testing::room_boxes(), testing::look_at({1.2, 1.5, 1.8}, {-0.3, 0.6, -1.5}), 48, 36, 0.003);
  SegmentationParams prm = low_res();
  prm.min_segment_size = 1;
  const Segmentation seg = segment_scene(s, prm);
  ASSERT_TRUE(seg.organized_path);
  check_growth_rule(s, seg, prm, true);
}

TEST(Segmentation, SameSeedSameOutput) {
  const Scene s = small_fused(0.003);
  SegmentationParams prm = low_res();
  prm.seed = 42;
  const Segmentation a = segment_scene(s, prm), b = segment_scene(s, prm);
  EXPECT_EQ(a.segment, b.segment);
  EXPECT_EQ(a.num_segments, b.num_segments);
  prm.threads = 1;  // threads change only the normal estimation's schedule
  const Segmentation c = segment_scene(s, prm);
  EXPECT_EQ(a.segment, c.segment);
  // Another seed is still a valid segmentation of the same points.
  prm.seed = 43;
  check_coverage(s, segment_scene(s, prm));
}

TEST(Segmentation, NormalsPointTowardsTheirCamera) {
  const Scene s = small_fused();
  const Segmentation seg = segment_scene(s, low_res());
  for (std::size_t p = 0; p < s.size(); ++p) {
    if (!s.xyz[p].allFinite()) {
      EXPECT_FALSE(seg.normal[p].allFinite());
      continue;
    }
    const Eigen::Vector3f to_cam = camera_of_point(s, p).cast<float>() - s.xyz[p];
    EXPECT_NEAR(seg.normal[p].norm(), 1.0f, 1e-4f);
    EXPECT_GE(seg.normal[p].dot(to_cam), 0.0f) << "point " << p;
  }
}

TEST(Segmentation, NormalsOfAPlaneAreItsNormal) {
  // A noiseless floor seen from above: every normal is +y (up, towards the camera).
  const Scene s = testing::render_frame({{{-3, -0.05f, -3}, {3, 0, 3}}},
                                        testing::look_at({0, 1.5, 1.0}, {0, 0, -1}), 160, 120);
  std::vector<Eigen::Vector3f> n;
  std::vector<float> c;
  estimate_normals(s, low_res(), n, c);
  SegmentationParams general = low_res();
  general.use_organized_fast_path = false;
  std::vector<Eigen::Vector3f> n2;
  std::vector<float> c2;
  estimate_normals(s, general, n2, c2);
  int checked = 0;
  for (std::size_t p = 0; p < s.size(); ++p) {
    if (!s.xyz[p].allFinite()) continue;
    EXPECT_GT(n[p].y(), 0.999f);
    EXPECT_GT(n2[p].y(), 0.999f);
    EXPECT_LT(c[p], 1e-3f);
    ++checked;
  }
  EXPECT_GT(checked, 500);
}

TEST(Segmentation, CameraFromViewsOrSensorOrigin) {
  Scene s;
  s.xyz = {{1, 2, 3}, {4, 5, 6}};
  s.sensor_origin = {0.5, 0.0, 0.0};
  EXPECT_EQ(camera_of_point(s, 0), Eigen::Vector3d(0.5, 0, 0));
  s.views.resize(2);
  s.views[1].pose.translation() = Eigen::Vector3d(9, 8, 7);
  s.view = {1, kNone};
  EXPECT_EQ(camera_of_point(s, 0), Eigen::Vector3d(9, 8, 7));
  EXPECT_EQ(camera_of_point(s, 1), Eigen::Vector3d(0.5, 0, 0));
}

TEST(Segmentation, PerpendicularFacesAreSeparateSegments) {
  const Scene s = small_frame(0.0);
  const Segmentation seg = segment_scene(s, low_res());
  const SegmentationQuality q = evaluate_segmentation(s.label, seg.segment, s.width, s.height);
  EXPECT_LT(q.under_segmentation_error, 0.05);
  EXPECT_GT(q.pure_point_fraction, 0.97);
}

TEST(Segmentation, OrganizedAndGeneralPathsAgreeOnCleanGeometry) {
  const Scene s = small_frame(0.0);
  SegmentationParams general = low_res();
  general.use_organized_fast_path = false;
  const Segmentation a = segment_scene(s, low_res()), b = segment_scene(s, general);
  EXPECT_TRUE(a.organized_path);
  EXPECT_FALSE(b.organized_path);
  const SegmentationQuality qa = evaluate_segmentation(s.label, a.segment);
  const SegmentationQuality qb = evaluate_segmentation(s.label, b.segment);
  EXPECT_GT(qa.pure_point_fraction, 0.97);
  EXPECT_GT(qb.pure_point_fraction, 0.95);  // kNN normals blur creases a little more
}

TEST(Segmentation, SmallSegmentPolicies) {
  Scene s = small_frame(0.0);
  // An isolated speck of 5 points far from everything.
  for (int k = 0; k < 5; ++k) {
    s.xyz[static_cast<std::size_t>(k)] = Eigen::Vector3f(5.0f + 0.001f * k, 5.0f, 5.0f);
    s.label[static_cast<std::size_t>(k)] = 999;
  }
  SegmentationParams prm = low_res();
  prm.min_segment_size = 50;
  prm.use_organized_fast_path = false;
  const Segmentation keep = segment_scene(s, prm);
  check_coverage(s, keep);
  EXPECT_EQ(keep.dropped_points, 0u);
  EXPECT_GT(keep.merged_points, 0u);
  // The speck is out of reach of every large segment: it stays a segment of its own, alone.
  const std::int32_t speck = keep.segment[0];
  EXPECT_EQ(keep.segment_size[static_cast<std::size_t>(speck)], 5);
  for (int k = 1; k < 5; ++k) EXPECT_EQ(keep.segment[static_cast<std::size_t>(k)], speck);
  prm.small_segment_policy = SmallSegmentPolicy::merge_then_drop;
  const Segmentation drop = segment_scene(s, prm);
  // Exactly the points of keep's small (unmerged) segments are dropped.
  std::size_t small_points = 0;
  for (std::size_t p = 0; p < s.size(); ++p) {
    if (keep.segment[p] == kNone) continue;
    const bool small = keep.segment_size[static_cast<std::size_t>(keep.segment[p])] < 50;
    small_points += small ? 1 : 0;
    EXPECT_EQ(drop.segment[p] == kNone, small) << "point " << p;
  }
  EXPECT_EQ(drop.dropped_points, small_points);
  EXPECT_GE(small_points, 5u);
  for (int sz : drop.segment_size) EXPECT_GE(sz, 50);
  prm.small_segment_policy = SmallSegmentPolicy::drop;
  const Segmentation pcl_like = segment_scene(s, prm);
  EXPECT_EQ(pcl_like.merged_points, 0u);
  EXPECT_GE(pcl_like.dropped_points, keep.merged_points);
  for (int sz : pcl_like.segment_size) EXPECT_GE(sz, 50);
}

TEST(Segmentation, LowestCurvatureSeedOrder) {
  const Scene s = small_fused();
  SegmentationParams prm = low_res();
  prm.seed_order = SeedOrder::lowest_curvature;
  const Segmentation seg = segment_scene(s, prm);
  check_coverage(s, seg);
}

TEST(Segmentation, TypedErrorsForEmptyAndAllNaN) {
  Scene empty;
  EXPECT_THROW(segment_scene(empty), EmptyCloudError);
  Scene nan;
  const float q = std::numeric_limits<float>::quiet_NaN();
  nan.xyz.assign(10, Eigen::Vector3f(q, q, q));
  EXPECT_THROW(segment_scene(nan), EmptyCloudError);
  nan.width = 5;
  nan.height = 2;
  EXPECT_THROW(segment_scene(nan), EmptyCloudError);
  try {
    segment_scene(nan);
  } catch (const EmptyCloudError& e) {
    EXPECT_NE(std::string(e.what()).find("10 points"), std::string::npos) << e.what();
  }
}

TEST(Segmentation, BadParametersAndScenes) {
  const Scene s = small_frame();
  SegmentationParams prm = low_res();
  prm.distance_factor = 0.0;
  EXPECT_THROW(segment_scene(s, prm), InvalidArgument);
  prm = {};
  prm.normal_neighbours = 2;
  EXPECT_THROW(segment_scene(s, prm), InvalidArgument);
  prm = {};
  prm.min_segment_size = 0;
  EXPECT_THROW(segment_scene(s, prm), InvalidArgument);
  Scene bad = s;
  bad.rgb.pop_back();
  EXPECT_THROW(segment_scene(bad), InvalidArgument);
}

// ---- the voxel (fused-scene) method ------------------------------------------------------------

/// The fused-scene method scaled to the coarse synthetic views (4 times fewer pixels per side than
/// a Kinect): larger voxels and normal support.
SegmentationParams low_res_voxels() {
  SegmentationParams prm = SegmentationParams::fused_scene();
  prm.voxel_size = 0.04;
  prm.voxel_normal_min_radius = 0.1;
  prm.voxel_min_segment_size = 30;
  return prm;
}

TEST(VoxelSegmentation, AutomaticMethodChoice) {
  EXPECT_EQ(resolve_method(small_fused(), {}), GrowthMethod::voxels);
  EXPECT_EQ(resolve_method(small_frame(), {}), GrowthMethod::points);
  EXPECT_EQ(resolve_method(small_frame(), SegmentationParams::fused_scene()), GrowthMethod::voxels);
  EXPECT_EQ(resolve_method(small_fused(), SegmentationParams::paper()), GrowthMethod::points);
  EXPECT_EQ(segment_scene(small_fused(), low_res_voxels()).method, GrowthMethod::voxels);
  EXPECT_EQ(segment_scene(small_frame(), low_res()).method, GrowthMethod::points);
}

TEST(VoxelSegmentation, CoverageNormalsAndDeterminism) {
  const Scene s = testing::fused_room(2, 160, 120, 0.001);
  SegmentationParams prm = low_res_voxels();
  const Segmentation a = segment_scene(s, prm);
  check_coverage(s, a);
  EXPECT_GT(a.voxels, 100u);
  EXPECT_LT(a.voxels, s.size());
  // Voxel normals face the mean direction to the cameras of the voxel's points: a point seen
  // from another side than most of its voxel may face away from its own camera (rare).
  std::size_t facing = 0, valid = 0;
  for (std::size_t p = 0; p < s.size(); ++p) {
    const Eigen::Vector3f to_cam = camera_of_point(s, p).cast<float>() - s.xyz[p];
    EXPECT_NEAR(a.normal[p].norm(), 1.0f, 1e-4f);
    facing += a.normal[p].dot(to_cam) >= 0.0f ? 1 : 0;
    ++valid;
  }
  EXPECT_GT(static_cast<double>(facing), 0.995 * static_cast<double>(valid));
  prm.threads = 1;
  const Segmentation b = segment_scene(s, prm);
  EXPECT_EQ(a.segment, b.segment);
  std::vector<Eigen::Vector3f> n;
  std::vector<float> c;
  estimate_normals(s, prm, n, c);
  EXPECT_EQ(n, a.normal);
}

TEST(VoxelSegmentation, BoxFacesAreSeparateSegments) {
  // Three noiseless views of the box room: the faces are planes meeting at right angles.
  const Scene s = testing::fused_room(3, 160, 120, 0.0);
  const Segmentation seg = segment_scene(s, low_res_voxels());
  const SegmentationQuality q = evaluate_segmentation(s.label, seg.segment);
  EXPECT_GT(q.pure_point_fraction, 0.9);
  EXPECT_LT(q.under_segmentation_error, 0.05);
  EXPECT_GE(seg.num_segments, 5);
}

TEST(VoxelSegmentation, SmallSegmentPolicies) {
  Scene s = testing::fused_room(2, 160, 120, 0.001);
  // An isolated speck of 5 points far from everything.
  for (int k = 0; k < 5; ++k)
    s.xyz[static_cast<std::size_t>(k)] = Eigen::Vector3f(9.0f + 0.001f * k, 9.0f, 9.0f);
  SegmentationParams prm = low_res_voxels();
  const Segmentation keep = segment_scene(s, prm);
  check_coverage(s, keep);
  EXPECT_EQ(keep.dropped_points, 0u);
  EXPECT_GT(keep.merged_points, 0u);
  EXPECT_EQ(keep.segment_size[static_cast<std::size_t>(keep.segment[0])], 5);
  prm.small_segment_policy = SmallSegmentPolicy::merge_then_drop;
  const Segmentation drop = segment_scene(s, prm);
  for (int k = 0; k < 5; ++k) EXPECT_EQ(drop.segment[static_cast<std::size_t>(k)], kNone);
  EXPECT_GE(drop.dropped_points, 5u);
  EXPECT_LT(drop.dropped_points, 100u);
  prm.small_segment_policy = SmallSegmentPolicy::drop;
  const Segmentation none = segment_scene(s, prm);
  EXPECT_EQ(none.merged_points, 0u);
  EXPECT_GE(none.dropped_points, 5u);
}

TEST(VoxelSegmentation, AbsorptionChainsDoNotDriftInColour) {
  // A grey floor (120) whose right half brightens evenly from 120 to 220 (x from 0.6 to 1.2 m),
  // with the small-segment absorption alone at work (no merges, leftover merge, colour split,
  // cap or border points). With a region colour limit of 10 the growth cuts the ramp into bands
  // of 2,880 points, all below voxel_min_segment_size (6,000), so the bands' voxels are absorbed
  // from the grey segment, voxel by voxel: each step to a neighbour 2.5 greys (4.3 in RGB) away.
  // The first pass also compares each voxel with its chain's anchor (the grey segment's voxel the
  // chain started from, grey 124): it stops where that difference reaches voxel_absorb_score x
  // voxel_colour_distance (40 in RGB, 23 greys), and the ramp beyond becomes a segment. Compared
  // with the neighbour only, the chain would cross the whole ramp.
  Scene s = testing::two_tone_floor({120, 120, 120}, {120, 120, 120}, 1.0f, 0.0f);
  for (std::size_t p = 0; p < s.size(); ++p) {
    const float x = s.xyz[p].x();
    const auto g = static_cast<std::uint8_t>(
        std::lround(x < 0.6f ? 120.0f : 120.0f + (x - 0.6f) / 0.6f * 100.0f));
    s.rgb[p] = Rgb{g, g, g};
  }
  SegmentationParams prm = SegmentationParams::fused_scene();
  prm.voxel_merge_angle_deg = 0.0;
  prm.voxel_leftover_size = 0;
  prm.voxel_colour_split = 0.0;
  prm.voxel_border_points = false;
  prm.voxel_max_segments = 0;
  prm.voxel_region_colour_distance = 10.0;
  prm.voxel_min_segment_size = 6000;
  // The grey where the first point's segment ends (row by row the same), for an absorption score.
  const auto end_of_grey = [&](double score) {
    prm.voxel_absorb_score = score;
    const Segmentation seg = segment_scene(s, prm);
    check_coverage(s, seg);
    int first_other = 256;
    for (std::size_t p = 0; p < s.size(); ++p)
      if (seg.segment[p] != seg.segment[0]) first_other = std::min<int>(first_other, s.rgb[p][0]);
    return first_other;
  };
  const int at2 = end_of_grey(2.0), at4 = end_of_grey(4.0);
  EXPECT_GE(at2, 124 + 23 - 3);  // 40 / sqrt(3) above the anchor, within about a voxel
  EXPECT_LE(at2, 124 + 23 + 3);
  EXPECT_GE(at4, 124 + 46 - 3);  // twice as far with twice the score
  EXPECT_LE(at4, 124 + 46 + 3);
}

/// A 1 m x 1 m floor (z = 0, points every 5 mm) with a 20 cm x 10 cm vertical flap standing on
/// it (y = 0.5, facing the camera), seen from (0.5, -0.6, 1.2); the flap's colour is `flap`.
/// Returns the scene; flap points are the last ones (`flap_points` of them).
Scene floor_with_flap(const Rgb& flap, std::size_t& flap_points) {
  Scene s;
  s.sensor_origin = Eigen::Vector3d(0.5, -0.6, 1.2);
  for (int i = 0; i < 200; ++i)
    for (int j = 0; j < 200; ++j) {
      s.xyz.emplace_back(0.0025f + 0.005f * i, 0.0025f + 0.005f * j, 0.0f);
      s.rgb.push_back(Rgb{120, 120, 120});
    }
  flap_points = 0;
  for (int i = 0; i < 40; ++i)
    for (int k = 0; k < 20; ++k) {
      s.xyz.emplace_back(0.4025f + 0.005f * i, 0.5f, 0.0025f + 0.005f * k);
      s.rgb.push_back(flap);
      ++flap_points;
    }
  return s;
}

TEST(VoxelSegmentation, LeftoverMergeJoinsSmallSegmentsOfTheSameColour) {
  std::size_t flap = 0;
  SegmentationParams prm = SegmentationParams::fused_scene();
  // Off: the flap is a segment of its own (its voxels above the crease band at least).
  prm.voxel_leftover_size = 0;
  const Scene grey = floor_with_flap(Rgb{120, 120, 120}, flap);
  const Segmentation off = segment_scene(grey, prm);
  check_coverage(grey, off);
  const std::size_t top = grey.size() - 1;  // the flap's top corner, far from the crease
  ASSERT_NE(off.segment[top], off.segment[0]);
  const int flap_size = off.segment_size[static_cast<std::size_t>(off.segment[top])];
  EXPECT_GE(flap_size, prm.voxel_min_segment_size);
  EXPECT_LT(flap_size, 1500);
  // On (the default): the flap, below 1500 points and 20 times smaller than the floor, joins it.
  prm.voxel_leftover_size = SegmentationParams{}.voxel_leftover_size;
  const Segmentation on = segment_scene(grey, prm);
  check_coverage(grey, on);
  EXPECT_EQ(on.segment[top], on.segment[0]);
  EXPECT_EQ(on.num_segments, off.num_segments - 1);
  // Not when the colours differ, nor when the floor is not 20 times larger.
  const Scene red = floor_with_flap(Rgb{200, 40, 40}, flap);
  const Segmentation other = segment_scene(red, prm);
  EXPECT_NE(other.segment[top], other.segment[0]);
  prm.voxel_leftover_ratio = 1000.0;
  const Segmentation ratio = segment_scene(grey, prm);
  EXPECT_NE(ratio.segment[top], ratio.segment[0]);
  EXPECT_EQ(ratio.segment, off.segment);
}

/// Points of one truth part (floor: before `flap_begin`, flap: from it) that are not in the
/// segment holding most of that part, and the largest distance of such a point from the crease
/// line (y = 0.5, z = 0).
struct CreaseErrors {
  std::size_t wrong = 0;
  double farthest = 0.0;
};
CreaseErrors crease_errors(const Scene& s, const Segmentation& seg, std::size_t flap_begin) {
  CreaseErrors e;
  for (const bool flap : {false, true}) {
    const std::size_t b = flap ? flap_begin : 0, end = flap ? s.size() : flap_begin;
    std::map<std::int32_t, std::size_t> count;
    for (std::size_t p = b; p < end; ++p) ++count[seg.segment[p]];
    const std::int32_t major =
        std::max_element(count.begin(), count.end(), [](const auto& x, const auto& y) {
          return x.second < y.second;
        })->first;
    for (std::size_t p = b; p < end; ++p)
      if (seg.segment[p] != major) {
        ++e.wrong;
        e.farthest = std::max(e.farthest, std::hypot(s.xyz[p].y() - 0.5, s.xyz[p].z()));
      }
  }
  return e;
}

TEST(VoxelSegmentation, BorderPointsFollowTheCreaseAndTheColourEdge) {
  // The flap stands at y = 0.5 m, inside a row of 1.5 cm voxels (0.495-0.51 m) that therefore
  // holds floor points and flap points both (up to 1.25 cm from the crease).
  std::size_t flap = 0;
  SegmentationParams prm = SegmentationParams::fused_scene();
  // At the classic minimum segment size: under the cap (the default) these small scenes can keep
  // pieces of 100-300 points as segments of their own (docs/segmentation.md, step 4b).
  prm.voxel_min_segment_size_under_cap = 0;
  const Scene red = floor_with_flap(Rgb{200, 40, 40}, flap);
  const std::size_t flap_begin = red.size() - flap;
  prm.voxel_border_points = false;
  const Segmentation off = segment_scene(red, prm);
  check_coverage(red, off);
  const CreaseErrors off_red = crease_errors(red, off, flap_begin);
  EXPECT_GE(off_red.wrong, 60u);
  EXPECT_GT(off_red.farthest, 0.01);
  // On (the default): the colour edge and the planes put every point on its side.
  prm.voxel_border_points = true;
  const Segmentation on = segment_scene(red, prm);
  check_coverage(red, on);
  EXPECT_EQ(crease_errors(red, on, flap_begin).wrong, 0u);
  EXPECT_EQ(on.num_segments, off.num_segments);
  // One colour (the leftover merge off, so that the flap stays a segment): only the planes tell
  // the points apart, and the hysteresis (voxel_border_keep = 0.5, tau = 1.13 cm at the crease's
  // 1.63 m) keeps the points within sqrt(0.5) tau = 8.0 mm of the other plane where they were
  // (the points lie 2.5, 7.5 and 12.5 mm from it: the 12.5 mm ones move).
  const Scene grey = floor_with_flap(Rgb{120, 120, 120}, flap);
  prm.voxel_leftover_size = 0;
  prm.voxel_border_points = false;
  const CreaseErrors off_grey = crease_errors(grey, segment_scene(grey, prm), flap_begin);
  EXPECT_GT(off_grey.farthest, 0.01);
  prm.voxel_border_points = true;
  const Segmentation grey_on = segment_scene(grey, prm);
  check_coverage(grey, grey_on);
  const CreaseErrors on_grey = crease_errors(grey, grey_on, flap_begin);
  EXPECT_LT(on_grey.wrong, off_grey.wrong);
  EXPECT_LT(on_grey.farthest, 0.008);
  // Without RGB, or with the colour tests off, the same (the colours are equal).
  Scene no_rgb = grey;
  no_rgb.rgb.clear();
  EXPECT_EQ(segment_scene(no_rgb, prm).segment, grey_on.segment);
  SegmentationParams no_colour = prm;
  no_colour.voxel_colour_distance = 0.0;
  EXPECT_EQ(segment_scene(grey, no_colour).segment, grey_on.segment);
  prm.voxel_border_keep = 0.0;  // no hysteresis: every point on its side
  EXPECT_EQ(crease_errors(grey, segment_scene(grey, prm), flap_begin).wrong, 0u);
}

/// Two layers of one 60 cm x 60 cm floor, 2 cm apart (z = 0 and z = 0.02, points every 5 mm),
/// seen from 1.5 m above: what the registration error makes of one surface seen by two views.
TEST(VoxelSegmentation, LayerMergeJoinsOverlappingLayersOfOneSurface) {
  Scene s;
  s.sensor_origin = Eigen::Vector3d(0.3, 0.3, 1.5);
  for (float z : {0.0f, 0.02f})
    for (int i = 0; i < 120; ++i)
      for (int j = 0; j < 120; ++j)
        s.xyz.emplace_back(0.0025f + 0.005f * i, 0.0025f + 0.005f * j, z);
  const std::size_t lower = 0, upper = s.size() - 1;
  SegmentationParams prm = SegmentationParams::fused_scene();
  // Off: the 2 cm step is above tau (1.05 cm at 1.5 m) and the merge pass's tau / 2, so the
  // layers stay two segments.
  prm.voxel_layer_overlap = 0.0;
  const Segmentation off = segment_scene(s, prm);
  check_coverage(s, off);
  EXPECT_NE(off.segment[lower], off.segment[upper]);
  EXPECT_EQ(off.num_segments, 2);
  // On (the default): every voxel of one layer touches the other, so they merge.
  prm.voxel_layer_overlap = SegmentationParams{}.voxel_layer_overlap;
  const Segmentation on = segment_scene(s, prm);
  check_coverage(s, on);
  EXPECT_EQ(on.segment[lower], on.segment[upper]);
  EXPECT_EQ(on.num_segments, 1);
  // Not when the layers are 2.9 cm apart (still adjacent voxels, but above 2.5 tau = 2.6 cm): a
  // board on a wall, not a layer.
  for (std::size_t p = s.size() / 2; p < s.size(); ++p) s.xyz[p].z() = 0.029f;
  const Segmentation far = segment_scene(s, prm);
  EXPECT_NE(far.segment[lower], far.segment[upper]);
}

/// A 1 m x 1 m grey floor (points every 5 mm) with a 15 cm x 15 cm patch, aligned to the voxels,
/// 8 mm higher and 25 grey levels brighter, seen from 1.3 m above: the growth stops at the colour
/// step, the merge pass at the height step (above tau / 2; tau = 9.4 mm at 1.3 m), the leftover
/// merge's cap of 1/50 at its size (900 points, 40,000 in the floor); only the surface rule joins
/// it.
TEST(VoxelSegmentation, SurfaceRuleJoinsALeftoverThatContinuesTheSurface) {
  Scene s;
  s.sensor_origin = Eigen::Vector3d(0.5, 0.5, 1.3);
  std::size_t patch = 0;
  for (int i = 0; i < 200; ++i)
    for (int j = 0; j < 200; ++j) {
      const bool in = i >= 90 && i < 120 && j >= 90 && j < 120;
      if (in) patch = s.xyz.size();
      s.xyz.emplace_back(0.0025f + 0.005f * i, 0.0025f + 0.005f * j, in ? 0.008f : 0.0f);
      const std::uint8_t g = in ? 145 : 120;
      s.rgb.push_back(Rgb{g, g, g});
    }
  SegmentationParams prm = SegmentationParams::fused_scene();
  prm.voxel_colour_split = 0.0;  // it would cut the joined patch off again (its edge is sharp)
  const Segmentation off = segment_scene(s, prm);  // the default: off
  check_coverage(s, off);
  ASSERT_NE(off.segment[patch], off.segment[0]);
  EXPECT_EQ(off.segment_size[static_cast<std::size_t>(off.segment[patch])], 900);
  prm.voxel_leftover_surface_ratio = 10.0;
  const Segmentation on = segment_scene(s, prm);
  check_coverage(s, on);
  EXPECT_EQ(on.segment[patch], on.segment[0]);
  EXPECT_EQ(on.num_segments, off.num_segments - 1);
  // Not when the floor is less than 10 times the patch.
  prm.voxel_leftover_surface_ratio = 50.0;
  EXPECT_NE(segment_scene(s, prm).segment[patch], on.segment[0]);
}

/// A 1 m x 1 m floor (points every 5 mm) whose half x >= 0.45 m (on a voxel boundary) is 3 mm
/// higher and 25 grey levels brighter, seen from 1.3 m above: the growth stops at the colour
/// step, both halves are large (about 20,000 points), and the border's mean step per voxel pair
/// (3 mm) is below the merge pass's tau / 2 (4.7 mm), so only the region step test keeps them
/// apart.
TEST(VoxelSegmentation, RegionStepTestKeepsASteppedBorderApart) {
  Scene s;
  s.sensor_origin = Eigen::Vector3d(0.5, 0.5, 1.3);
  const std::size_t low = 0;
  std::size_t high = 0;
  for (int i = 0; i < 200; ++i)
    for (int j = 0; j < 200; ++j) {
      const bool up = i >= 90;
      if (up) high = s.xyz.size();
      s.xyz.emplace_back(0.0025f + 0.005f * i, 0.0025f + 0.005f * j, up ? 0.003f : 0.0f);
      const std::uint8_t g = up ? 145 : 120;
      s.rgb.push_back(Rgb{g, g, g});
    }
  SegmentationParams prm = SegmentationParams::fused_scene();
  prm.voxel_merge_region_step = 0.0;  // off: the merge pass joins the halves
  prm.voxel_colour_split = 0.0;       // which the colour split would cut again (a sharp edge)
  prm.voxel_merge_colour_jump = 0.0;  // and the colour jump test would keep apart
  const Segmentation off = segment_scene(s, prm);
  check_coverage(s, off);
  EXPECT_EQ(off.segment[low], off.segment[high]);
  EXPECT_EQ(off.num_segments, 1);
  // At 2 mm the 3 mm offset over the whole border (hundreds of pairs) refuses the merge.
  prm.voxel_merge_region_step = 0.002;
  const Segmentation on = segment_scene(s, prm);
  check_coverage(s, on);
  EXPECT_NE(on.segment[low], on.segment[high]);
  EXPECT_EQ(on.num_segments, 2);
  // At 5 mm it passes; and a flush border (no step) passes at 2 mm.
  prm.voxel_merge_region_step = 0.005;
  EXPECT_EQ(segment_scene(s, prm).num_segments, 1);
  for (std::size_t p = 0; p < s.size(); ++p) s.xyz[p].z() = 0.0f;
  prm.voxel_merge_region_step = 0.002;
  const Segmentation flush = segment_scene(s, prm);
  EXPECT_EQ(flush.segment[low], flush.segment[high]);
  EXPECT_EQ(flush.num_segments, 1);
}

TEST(VoxelSegmentation, BadParameters) {
  const Scene s = small_fused();
  SegmentationParams prm = SegmentationParams::fused_scene();
  prm.voxel_size = 0.0;
  EXPECT_THROW(segment_scene(s, prm), InvalidArgument);
  prm = SegmentationParams::fused_scene();
  prm.voxel_local_angle_deg = 200.0;
  EXPECT_THROW(segment_scene(s, prm), InvalidArgument);
  prm = SegmentationParams::fused_scene();
  prm.voxel_step_base = 0.0;
  prm.voxel_step_per_d2 = 0.0;
  EXPECT_THROW(segment_scene(s, prm), InvalidArgument);
  prm = SegmentationParams::fused_scene();
  prm.voxel_min_segment_size = 0;
  EXPECT_THROW(segment_scene(s, prm), InvalidArgument);
  prm = SegmentationParams::fused_scene();
  prm.voxel_leftover_size = -1;
  EXPECT_THROW(segment_scene(s, prm), InvalidArgument);
  prm = SegmentationParams::fused_scene();
  prm.voxel_leftover_ratio = 0.5;
  EXPECT_THROW(segment_scene(s, prm), InvalidArgument);
  prm = SegmentationParams::fused_scene();
  prm.voxel_leftover_surface_ratio = 0.5;
  EXPECT_THROW(segment_scene(s, prm), InvalidArgument);
  prm.voxel_leftover_surface_ratio = 0.0;  // off
  EXPECT_NO_THROW(segment_scene(s, prm));
  prm = SegmentationParams::fused_scene();
  prm.voxel_layer_overlap = 1.5;
  EXPECT_THROW(segment_scene(s, prm), InvalidArgument);
  prm.voxel_layer_overlap = -0.1;
  EXPECT_THROW(segment_scene(s, prm), InvalidArgument);
  prm = SegmentationParams::fused_scene();
  prm.voxel_merge_region_step = -0.001;
  EXPECT_THROW(segment_scene(s, prm), InvalidArgument);
  prm.voxel_merge_region_step = 1.0;
  EXPECT_THROW(segment_scene(s, prm), InvalidArgument);
  prm = SegmentationParams::fused_scene();
  prm.voxel_leftover_gap = -0.01;
  EXPECT_THROW(segment_scene(s, prm), InvalidArgument);
  prm.voxel_leftover_gap = 0.6;
  EXPECT_THROW(segment_scene(s, prm), InvalidArgument);
  prm = SegmentationParams::fused_scene();
  prm.voxel_leftover_flush_size = -1;
  EXPECT_THROW(segment_scene(s, prm), InvalidArgument);
  prm = SegmentationParams::fused_scene();
  prm.voxel_border_colour_weight = -0.5;
  EXPECT_THROW(segment_scene(s, prm), InvalidArgument);
  prm.voxel_border_colour_weight = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(segment_scene(s, prm), InvalidArgument);
  prm = SegmentationParams::fused_scene();
  prm.voxel_border_keep = 101.0;
  EXPECT_THROW(segment_scene(s, prm), InvalidArgument);
  prm = SegmentationParams::fused_scene();
  prm.voxel_max_segments = -1;
  EXPECT_THROW(segment_scene(s, prm), InvalidArgument);
  prm = SegmentationParams::fused_scene();
  prm.voxel_max_segments_risk = -0.01;
  EXPECT_THROW(segment_scene(s, prm), InvalidArgument);
  prm.voxel_max_segments_risk = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(segment_scene(s, prm), InvalidArgument);
  prm.voxel_max_segments_risk = std::numeric_limits<double>::infinity();  // a hard cap
  EXPECT_NO_THROW(segment_scene(s, prm));
  prm = SegmentationParams::fused_scene();
  for (const double bad : {-1.0, 0.5, std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::quiet_NaN()}) {
    prm.voxel_colour_ratio = bad;
    EXPECT_THROW(segment_scene(s, prm), InvalidArgument) << bad;
    prm.voxel_colour_ratio = 1.5;
    prm.voxel_merge_colour_ratio = bad;
    EXPECT_THROW(segment_scene(s, prm), InvalidArgument) << bad;
    prm.voxel_merge_colour_ratio = 1.5;
  }
  EXPECT_NO_THROW(segment_scene(s, prm));
  prm.voxel_colour_ratio = 0.0;  // off
  prm.voxel_merge_colour_ratio = 1.0;
  EXPECT_NO_THROW(segment_scene(s, prm));
}

/// A 1.2 m x 1.2 m grey floor (z = 0, points every 5 mm) with a 15 cm x 15 cm piece (900 points,
/// x in [0.645, 0.795), y in [0, 0.15)) at its edge cut off from the rest by a 4.5 cm band without
/// points on its three other sides, as an occlusion shadow would; seen from 1.3 m above. `dz`
/// lifts the piece. `piece` is the index of its first point.
Scene floor_with_cut_off_piece(float dz, std::size_t& piece) {
  Scene s;
  s.sensor_origin = Eigen::Vector3d(0.6, 0.6, 1.3);
  piece = 0;
  for (int i = 0; i < 240; ++i)
    for (int j = 0; j < 240; ++j) {
      const float x = 0.0025f + 0.005f * i, y = 0.0025f + 0.005f * j;
      const bool in = x >= 0.645f && x < 0.795f && y < 0.15f;
      // Around the piece: the shadow (4.5 cm wide) on every side but the floor's edge (y = 0).
      const bool shadow = !in && x >= 0.6f && x < 0.84f && y < 0.195f;
      if (shadow) continue;
      if (in && piece == 0) piece = s.xyz.size();
      s.xyz.emplace_back(x, y, in ? dz : 0.0f);
      s.rgb.push_back(Rgb{120, 120, 120});
    }
  return s;
}

TEST(VoxelSegmentation, LeftoverGapJoinsAPieceOfTheSurfaceBeyondAShadow) {
  std::size_t piece = 0;
  const Scene flat = floor_with_cut_off_piece(0.0f, piece);
  SegmentationParams prm = SegmentationParams::fused_scene();
  // Off (the default): the piece touches nothing, so it stays a segment of its own.
  const Segmentation off = segment_scene(flat, prm);
  check_coverage(flat, off);
  ASSERT_NE(off.segment[piece], off.segment[0]);
  EXPECT_EQ(off.segment_size[static_cast<std::size_t>(off.segment[piece])], 900);
  // On at 6 cm (more than the 4.5 cm shadow): it continues the floor's plane, so it joins it.
  prm.voxel_leftover_gap = 0.06;
  const Segmentation on = segment_scene(flat, prm);
  check_coverage(flat, on);
  EXPECT_EQ(on.segment[piece], on.segment[0]);
  EXPECT_EQ(on.num_segments, off.num_segments - 1);
  // Not at 3 cm (less than the shadow), nor when the piece is 2 cm above the floor's plane
  // (tau = 9.4 mm at 1.3 m): a board on the floor, not a piece of it.
  prm.voxel_leftover_gap = 0.03;
  EXPECT_EQ(segment_scene(flat, prm).segment, off.segment);
  prm.voxel_leftover_gap = 0.06;
  const Scene lifted = floor_with_cut_off_piece(0.02f, piece);
  const Segmentation up = segment_scene(lifted, prm);
  EXPECT_NE(up.segment[piece], up.segment[0]);
}

TEST(VoxelSegmentation, BrightnessRatioSeparatesDarkColours) {
  // A dark grey foot rail (27, 27, 30) flush with a black leg panel (10, 10, 12), as in the
  // simulated offices: 30 apart (Euclidean), within the growth's region limit of 35 and the
  // merges' 45, and the blurred edge passes the step limit of 20. Without the ratio tests: one
  // segment.
  const Eigen::Vector3f black(10, 10, 12), grey(27, 27, 30);
  SegmentationParams prm = SegmentationParams::fused_scene();
  const SegmentationParams defaults;
  ASSERT_EQ(defaults.voxel_colour_ratio, 1.5);
  ASSERT_EQ(defaults.voxel_merge_colour_ratio, 1.5);
  auto count = [&](const Scene& s, double growth, double merges) {
    prm.voxel_colour_ratio = growth;
    prm.voxel_merge_colour_ratio = merges;
    return segment_scene(s, prm).num_segments;
  };
  const Scene dark = testing::two_tone_floor(grey, black);
  EXPECT_EQ(count(dark, 0.0, 0.0), 1);
  // With both (the defaults; brightness + 10: 38 / 20.7 = 1.84 > 1.5), two segments, split in
  // the blend.
  prm.voxel_colour_ratio = defaults.voxel_colour_ratio;
  prm.voxel_merge_colour_ratio = defaults.voxel_merge_colour_ratio;
  const Segmentation on = segment_scene(dark, prm);
  check_coverage(dark, on);
  ASSERT_EQ(on.num_segments, 2);
  const std::int32_t near = on.segment[0], far = on.segment[dark.size() - 1];
  EXPECT_NE(near, far);
  int wrong = 0;
  for (std::size_t p = 0; p < dark.size(); ++p)
    wrong += on.segment[p] != (dark.xyz[p].y() < 0.405f ? near : far);
  EXPECT_LT(wrong, 240 * 9);  // fewer than half of the blend's 18 point rows
  // Each test is needed: the growth's splits the floor (its distance tests do not), and the
  // merges' keeps the merge pass from joining the two parts again.
  EXPECT_EQ(count(dark, 0.0, 1.5), 1);
  EXPECT_EQ(count(dark, 1.5, 0.0), 1);
  // Not split: the same colours 140 brighter (ratio 1.1), nor a black floor whose shading rises
  // by 80% across it (any two of its voxels within 1.42 of each other).
  const Eigen::Vector3f lift(140, 140, 140);
  EXPECT_EQ(count(testing::two_tone_floor(grey + lift, black + lift), 1.5, 1.5), 1);
  EXPECT_EQ(count(testing::two_tone_floor(black, black, 1.8f), 1.5, 1.5), 1);
}

/// The segment cap's scene: floor_with_cut_off_piece's floor and piece (flat), four flush patches
/// of four colours on the floor (squares of 20, 24, 28 and 32 points a side, every 5 mm), and a
/// grey piece 70 cm beyond the floor's edge (30 x 30 points). `index` receives a point of each
/// (near the patches' centres):
/// the patches smallest first, then the cut-off piece, then the far piece.
Scene floor_with_patches(std::vector<std::size_t>& index) {
  std::size_t piece = 0;
  Scene s = floor_with_cut_off_piece(0.0f, piece);
  const int side[4] = {20, 24, 28, 32};
  const float x0[4] = {0.2f, 0.2f, 0.7f, 0.7f}, y0[4] = {0.4f, 0.8f, 0.4f, 0.8f};
  const Rgb colour[4] = {Rgb{200, 40, 40}, Rgb{40, 40, 200}, Rgb{40, 180, 40}, Rgb{220, 200, 40}};
  index.assign(6, 0);
  for (int k = 0; k < 4; ++k)
    for (std::size_t p = 0; p < s.size(); ++p) {
      const Eigen::Vector3f& q = s.xyz[p];
      if (q.x() >= x0[k] && q.x() < x0[k] + 0.005f * side[k] && q.y() >= y0[k] &&
          q.y() < y0[k] + 0.005f * side[k]) {
        s.rgb[p] = colour[k];
        if (index[static_cast<std::size_t>(k)] == 0 && q.x() >= x0[k] + 0.0025f * side[k] &&
            q.y() >= y0[k] + 0.0025f * side[k])
          index[static_cast<std::size_t>(k)] = p;  // near the patch's centre
      }
    }
  index[4] = piece;
  index[5] = s.size();
  for (int i = 0; i < 30; ++i)
    for (int j = 0; j < 30; ++j) {
      s.xyz.emplace_back(1.9025f + 0.005f * i, 0.5025f + 0.005f * j, 0.0f);
      s.rgb.push_back(Rgb{120, 120, 120});
    }
  return s;
}

/// The cap tests' parameters (border points off: segment sizes are then the cap's voxel-level
/// sizes; no last resort) and the segmentation of `s` without the cap, which must have `expect`
/// segments.
SegmentationParams cap_params(const Scene& s, int expect, Segmentation& off) {
  SegmentationParams prm = SegmentationParams::fused_scene();
  prm.voxel_border_points = false;
  prm.voxel_max_segments = 0;
  prm.voxel_max_segments_last_resort = false;  // the joins by risk alone (its own tests turn it on)
  off = segment_scene(s, prm);
  check_coverage(s, off);
  EXPECT_EQ(off.num_segments, expect);
  return prm;
}

/// The sizes in `off` of the segments that hold the points `at`.
std::vector<double> sizes_at(const Segmentation& off, const std::vector<std::size_t>& at) {
  std::vector<double> size;
  for (std::size_t p : at)
    size.push_back(off.segment_size[static_cast<std::size_t>(off.segment[p])]);
  return size;
}

/// The index into `at` of the host of at[k] in `seg`: the first of the points whose segment holds
/// at[k] too.
std::size_t host_of(const Segmentation& seg, const std::vector<std::size_t>& at, std::size_t k) {
  for (std::size_t h = 0; h < at.size(); ++h)
    if (seg.segment[at[h]] == seg.segment[at[k]]) return h;
  return k;
}

TEST(VoxelSegmentation, SegmentCapJoinsTheLeastRiskyFirst) {
  std::vector<std::size_t> at;
  const Scene s = floor_with_patches(at);
  // The floor, the four patches, the cut-off piece and the far piece: seven segments.
  Segmentation off;
  SegmentationParams prm = cap_params(s, 7, off);
  ASSERT_EQ(off.num_segments, 7);
  const std::int32_t floor = off.segment[0];
  std::vector<int> size;
  for (std::size_t p : at) {
    ASSERT_NE(off.segment[p], floor);
    size.push_back(off.segment_size[static_cast<std::size_t>(off.segment[p])]);
  }
  ASSERT_TRUE(std::is_sorted(size.begin(), size.begin() + 4));
  const double floor_size = off.segment_size[static_cast<std::size_t>(floor)];
  auto joined = [&](const Segmentation& seg) {
    std::vector<bool> j;
    for (std::size_t p : at) j.push_back(seg.segment[p] == seg.segment[0]);
    return j;
  };
  // A cap of five, no risk limit: the two patches of least risk (the smallest: one host) join
  // the floor. A patch joins nothing else: every other segment is beyond its border.
  prm.voxel_max_segments = 5;
  prm.voxel_max_segments_risk = std::numeric_limits<double>::infinity();
  Segmentation seg = segment_scene(s, prm);
  check_coverage(s, seg);
  EXPECT_EQ(seg.num_segments, 5);
  EXPECT_EQ(joined(seg), (std::vector<bool>{true, true, false, false, false, false}));
  // A cap of one: everything joins the floor but the far piece, which has no candidate (the
  // cut-off piece joins across its 4.5 cm shadow, as it continues the floor's plane and colour).
  prm.voxel_max_segments = 1;
  seg = segment_scene(s, prm);
  EXPECT_EQ(seg.num_segments, 2);
  EXPECT_EQ(joined(seg), (std::vector<bool>{true, true, true, true, true, false}));
  // A risk limit just above the first two joins' (their points over the floor's) allows those
  // two and no more, whatever the cap.
  prm.voxel_max_segments_risk = (size[0] + size[1] + 0.5) / floor_size;
  seg = segment_scene(s, prm);
  EXPECT_EQ(seg.num_segments, 5);
  EXPECT_EQ(joined(seg), (std::vector<bool>{true, true, false, false, false, false}));
  // The default limit (0.02) on this floor: the joins in order while their sum stays within it.
  prm.voxel_max_segments_risk = SegmentationParams{}.voxel_max_segments_risk;
  seg = segment_scene(s, prm);
  int expect = 0;
  for (double sum = 0.0;
       expect < 5 &&
       (sum + size[static_cast<std::size_t>(expect)]) / floor_size <= prm.voxel_max_segments_risk;
       ++expect)
    sum += size[static_cast<std::size_t>(expect)];
  ASSERT_GT(expect, 0);
  ASSERT_LT(expect, 5);
  EXPECT_EQ(seg.num_segments, 7 - expect);
  // A cut-off piece of another colour does not join across the shadow.
  Scene red = s;
  for (std::size_t p = 0; p < s.size(); ++p)
    if (s.xyz[p].x() >= 0.645f && s.xyz[p].x() < 0.795f && s.xyz[p].y() < 0.15f)
      red.rgb[p] = Rgb{200, 40, 40};
  prm.voxel_max_segments_risk = std::numeric_limits<double>::infinity();
  seg = segment_scene(red, prm);
  EXPECT_EQ(seg.num_segments, 3);
  EXPECT_EQ(joined(seg), (std::vector<bool>{true, true, true, true, false, false}));
  // The default cap (120) leaves this scene as it is.
  EXPECT_EQ(segment_scene(s, SegmentationParams::fused_scene()).num_segments,
            segment_scene(s,
                          [] {
                            SegmentationParams p = SegmentationParams::fused_scene();
                            p.voxel_max_segments = 0;
                            return p;
                          }())
                .num_segments);
}

/// A grey floor (1.2 m x 1.2 m, a point every 5 mm) with flush rectangular patches of five
/// colours, far apart and aligned with the 1.5 cm voxels (three points per voxel side): 144, 180,
/// 225, 252 and 270 points (below voxel_min_segment_size, above
/// voxel_min_segment_size_under_cap); with `big`, a sixth of 648. `at`: the centre point of each
/// patch, smallest first.
Scene floor_with_small_patches(bool big, std::vector<std::size_t>& at) {
  Scene s = testing::two_tone_floor(Eigen::Vector3f(120, 120, 120), Eigen::Vector3f(120, 120, 120));
  struct Patch {
    int i0, j0, wi, wj;
    Rgb colour;
  };
  std::vector<Patch> patches = {{21, 21, 12, 12, Rgb{200, 40, 40}},
                                {81, 21, 12, 15, Rgb{40, 180, 40}},
                                {150, 21, 15, 15, Rgb{40, 40, 200}},
                                {21, 120, 12, 21, Rgb{220, 200, 40}},
                                {99, 120, 15, 18, Rgb{200, 40, 200}}};
  if (big) patches.push_back({171, 171, 24, 27, Rgb{40, 200, 200}});
  at.clear();
  for (const Patch& q : patches) {
    for (int i = q.i0; i < q.i0 + q.wi; ++i)
      for (int j = q.j0; j < q.j0 + q.wj; ++j)
        s.rgb[static_cast<std::size_t>(240 * i + j)] = q.colour;
    at.push_back(static_cast<std::size_t>(240 * (q.i0 + q.wi / 2) + q.j0 + q.wj / 2));
  }
  return s;
}

TEST(VoxelSegmentation, SmallSegmentsStayWhileTheCountIsUnderTheCap) {
  std::vector<std::size_t> at;
  const Scene s = floor_with_small_patches(false, at);
  SegmentationParams prm = SegmentationParams::fused_scene();
  EXPECT_EQ(prm.voxel_min_segment_size_under_cap, 100);  // on by default (session 19)
  const auto own = [&](const Segmentation& seg) {
    std::vector<bool> o;
    for (std::size_t p : at) o.push_back(seg.segment[p] != seg.segment[0]);
    return o;
  };
  // Six segments are within the cap: every patch is a segment of its own.
  const Segmentation on = segment_scene(s, prm);
  check_coverage(s, on);
  EXPECT_EQ(on.num_segments, 6);
  EXPECT_EQ(on.min_segment_size, 100);
  EXPECT_EQ(own(on), std::vector<bool>(5, true));
  for (std::size_t p : at) {
    EXPECT_LT(on.segment_size[static_cast<std::size_t>(on.segment[p])], 300);
  }
  // At the classic minimum size alone, the floor absorbs them.
  prm.voxel_min_segment_size_under_cap = 0;
  const Segmentation classic = segment_scene(s, prm);
  EXPECT_EQ(classic.num_segments, 1);
  EXPECT_EQ(classic.min_segment_size, 300);
  // Two over a cap of four that the cap's own joins cannot meet (risk limit 0: no join): the
  // two smallest patches are absorbed, the others stay.
  prm.voxel_min_segment_size_under_cap = 100;
  prm.voxel_max_segments = 4;
  prm.voxel_max_segments_risk = 0.0;
  const Segmentation budget = segment_scene(s, prm);
  check_coverage(s, budget);
  EXPECT_EQ(budget.num_segments, 4);
  EXPECT_EQ(budget.min_segment_size, 100);
  EXPECT_EQ(own(budget), (std::vector<bool>{false, false, true, true, true}));
  // A patch of 648 points is not absorbed: with a cap of one the run under the cap ends with
  // two segments, so the result is the classic run's, label for label (here the two runs would
  // give the same labels: the size says which one stands). Without the cap's last resort, the
  // classic run misses the cap too; with it (the default), the patch joins the floor there, and
  // only there: the run under the cap has no last resort, or it would have stood.
  const Scene s2 = floor_with_small_patches(true, at);
  prm.voxel_max_segments = 1;
  prm.voxel_max_segments_last_resort = false;
  const Segmentation fallback = segment_scene(s2, prm);
  SegmentationParams off = prm;
  off.voxel_min_segment_size_under_cap = 0;
  const Segmentation classic2 = segment_scene(s2, off);
  EXPECT_EQ(classic2.num_segments, 2);
  EXPECT_EQ(fallback.segment, classic2.segment);
  EXPECT_EQ(fallback.min_segment_size, 300);
  prm.voxel_max_segments_last_resort = true;
  const Segmentation last = segment_scene(s2, prm);
  check_coverage(s2, last);
  EXPECT_EQ(last.num_segments, 1);
  EXPECT_EQ(last.min_segment_size, 300);
  // Under merge_then_drop, a speck dropped in the run under the cap (five points 1 m above the
  // floor, beyond voxel_merge_radius) leaves no absorption over the cap: that run ends at six
  // segments, over the cap of four, so the classic run stands (the speck dropped there too).
  Scene specked = s;
  for (int k = 0; k < 5; ++k) {
    specked.xyz.emplace_back(0.6f + 0.004f * static_cast<float>(k), 0.6f, 1.0f);
    specked.rgb.push_back(Rgb{120, 120, 120});
  }
  SegmentationParams drop = prm;
  drop.small_segment_policy = SmallSegmentPolicy::merge_then_drop;
  drop.voxel_max_segments = 4;
  const Segmentation dropped = segment_scene(specked, drop);
  EXPECT_EQ(dropped.min_segment_size, 300);
  EXPECT_EQ(dropped.num_segments, 1);
  EXPECT_EQ(dropped.dropped_points, 5u);
  // 300 or more (>= voxel_min_segment_size) is off too: the patches are absorbed within the
  // default cap; negative values are rejected.
  prm.voxel_max_segments = SegmentationParams{}.voxel_max_segments;
  prm.voxel_max_segments_risk = SegmentationParams{}.voxel_max_segments_risk;
  for (const int size : {300, 400}) {
    prm.voxel_min_segment_size_under_cap = size;
    const Segmentation off_again = segment_scene(s, prm);
    EXPECT_EQ(off_again.num_segments, 1) << size;
    EXPECT_EQ(off_again.min_segment_size, 300) << size;
    EXPECT_EQ(off_again.segment, classic.segment) << size;
  }
  prm.voxel_min_segment_size_under_cap = -1;
  EXPECT_THROW(segment_scene(s2, prm), InvalidArgument);
}

/// Flush patches on the floor of floor_with_cut_off_piece: a blue mat (60 x 60 points) holding a
/// red patch (20 x 20), a green patch (28 x 28), and a yellow patch B (48 x 48) holding a magenta
/// patch A (18 x 18); the cut-off piece is red (no candidate for the cap: it touches nothing and
/// has another colour than the floor). `at`: a point of the floor, mat, red, green, B and A.
Scene floor_with_nested_patches(std::vector<std::size_t>& at) {
  std::size_t piece = 0;
  Scene s = floor_with_cut_off_piece(0.0f, piece);
  struct Square {
    float x0, y0;
    int side;
    Rgb colour;
  };
  const Square sq[5] = {{0.15f, 0.45f, 60, Rgb{40, 40, 200}},
                        {0.25f, 0.55f, 20, Rgb{200, 40, 40}},
                        {0.3f, 0.9f, 28, Rgb{40, 180, 40}},
                        {0.65f, 0.3f, 48, Rgb{220, 200, 40}},
                        {0.75f, 0.4f, 18, Rgb{200, 40, 200}}};
  at.assign(6, 0);
  for (std::size_t p = 0; p < s.size(); ++p) {
    const Eigen::Vector3f& q = s.xyz[p];
    if (q.x() >= 0.645f && q.x() < 0.795f && q.y() < 0.15f) s.rgb[p] = Rgb{200, 40, 40};
    if (at[0] == 0 && q.x() > 0.5f && q.y() > 0.6f && q.y() < 0.7f) at[0] = p;
    for (int k = 0; k < 5; ++k) {
      const Square& e = sq[k];
      const float w = 0.005f * e.side;
      if (q.x() >= e.x0 && q.x() < e.x0 + w && q.y() >= e.y0 && q.y() < e.y0 + w) {
        s.rgb[p] = e.colour;
        // The mat's and B's recorded points lie outside the patches they hold.
        const bool centre = q.x() >= e.x0 + 0.5f * w && q.y() >= e.y0 + 0.5f * w;
        const bool edge = q.x() >= e.x0 + 0.1f * w && q.y() >= e.y0 + 0.1f * w;
        const bool holder = k == 0 || k == 3;
        if (at[static_cast<std::size_t>(k) + 1] == 0 && (holder ? edge : centre))
          at[static_cast<std::size_t>(k) + 1] = p;
      }
    }
  }
  return s;
}

TEST(VoxelSegmentation, SegmentCapPrefersBigHostsAndRequeuesLinkedSegments) {
  std::vector<std::size_t> at;
  const Scene s = floor_with_nested_patches(at);
  // The floor, the mat, red, green, B, A and the cut-off piece.
  Segmentation off;
  SegmentationParams prm = cap_params(s, 7, off);
  ASSERT_EQ(off.num_segments, 7);
  std::set<std::int32_t> id;
  for (std::size_t p : at) id.insert(off.segment[p]);
  ASSERT_EQ(id.size(), 6u);
  const std::vector<double> size = sizes_at(off, at);
  const double floor = size[0];
  // One join, no risk limit: green into the floor (risk green / floor), not red (the smallest
  // patch but one, into the mat: risk red / mat) nor A (the smallest, into B).
  ASSERT_LT(size[3] / floor, size[2] / size[1]);
  ASSERT_LT(size[3] / floor, size[5] / size[4]);
  prm.voxel_max_segments = 6;
  prm.voxel_max_segments_risk = std::numeric_limits<double>::infinity();
  Segmentation seg = segment_scene(s, prm);
  EXPECT_EQ(seg.num_segments, 6);
  EXPECT_EQ(host_of(seg, at, 3), 0u);
  EXPECT_EQ(host_of(seg, at, 2), 2u);
  EXPECT_EQ(host_of(seg, at, 5), 5u);
  // A risk limit that lets green, then B, then A (through B, now part of the floor) join: A's
  // first risk (A / B) is far above the limit, so A joins only because B's join queued it again.
  ASSERT_LT(size[3], size[4]);
  const double limit = (size[3] + size[4] + size[5] + 0.5) / floor;
  ASSERT_GT(size[5] / size[4], limit);
  ASSERT_GT((size[3] + size[4] + size[5] + size[1]) / floor, limit);  // the mat does not join
  prm.voxel_max_segments = 1;
  prm.voxel_max_segments_risk = limit;
  seg = segment_scene(s, prm);
  EXPECT_EQ(seg.num_segments, 4);  // the floor (with green, B and A), the mat, red, the piece
  EXPECT_EQ(host_of(seg, at, 3), 0u);
  EXPECT_EQ(host_of(seg, at, 4), 0u);
  EXPECT_EQ(host_of(seg, at, 5), 0u);
  EXPECT_EQ(host_of(seg, at, 1), 1u);
  EXPECT_EQ(host_of(seg, at, 2), 2u);
}

TEST(VoxelSegmentation, SegmentCapLastResortJoinsTheCheapestUnions) {
  std::vector<std::size_t> at;
  const Scene s = floor_with_nested_patches(at);
  Segmentation off;
  SegmentationParams prm = cap_params(s, 7, off);
  ASSERT_EQ(off.num_segments, 7);
  const std::vector<double> size = sizes_at(off, at);
  // No join by risk (limit 0) and no last resort: a cap of six is missed.
  prm.voxel_max_segments = 6;
  prm.voxel_max_segments_risk = 0.0;
  EXPECT_EQ(segment_scene(s, prm).num_segments, 7);
  // The last resort: every candidate pair differs in colour (weight 4), so the smallest union is
  // made, A into B; by risk (no limit) it would have been green into the floor.
  ASSERT_LT(size[4] + size[5], size[1] + size[2]);
  ASSERT_LT(size[4] + size[5], size[0]);
  prm.voxel_max_segments_last_resort = true;
  Segmentation seg = segment_scene(s, prm);
  check_coverage(s, seg);
  EXPECT_EQ(seg.num_segments, 6);
  EXPECT_EQ(host_of(seg, at, 5), 4u);
  for (std::size_t k : {1u, 2u, 3u, 4u}) EXPECT_EQ(host_of(seg, at, k), k) << k;
  // Then red into the mat; the floor takes nothing while smaller unions remain.
  ASSERT_LT(size[1] + size[2], size[0]);
  prm.voxel_max_segments = 5;
  seg = segment_scene(s, prm);
  EXPECT_EQ(seg.num_segments, 5);
  EXPECT_EQ(host_of(seg, at, 5), 4u);
  EXPECT_EQ(host_of(seg, at, 2), 1u);
  EXPECT_EQ(host_of(seg, at, 3), 3u);
  EXPECT_NE(seg.segment[at[4]], seg.segment[at[0]]);
  // A cap of one: all of them join, but the cut-off piece (red, touching nothing: no candidate)
  // stays, so even the last resort misses the cap.
  prm.voxel_max_segments = 1;
  seg = segment_scene(s, prm);
  EXPECT_EQ(seg.num_segments, 2);
  for (std::size_t k = 1; k < at.size(); ++k) EXPECT_EQ(host_of(seg, at, k), 0u) << k;
  // Joins by risk first, then the last resort: a risk limit that allows green into the floor
  // (green / floor, the least risk) and nothing after it (B's risk then counts green's points
  // too), and a cap of five: green joins the floor by risk, then A joins B by cost.
  ASSERT_LT(size[3] / size[0], size[4] / size[0]);
  ASSERT_LT(size[3] / size[0], size[5] / size[4]);
  ASSERT_LT(size[3] / size[0], size[2] / size[1]);
  ASSERT_LT(size[3] / size[0], size[1] / size[0]);
  prm.voxel_max_segments = 5;
  prm.voxel_max_segments_risk = (size[3] + 0.5) / size[0];
  seg = segment_scene(s, prm);
  EXPECT_EQ(seg.num_segments, 5);
  EXPECT_EQ(host_of(seg, at, 3), 0u);
  EXPECT_EQ(host_of(seg, at, 5), 4u);
  for (std::size_t k : {1u, 2u, 4u}) EXPECT_EQ(host_of(seg, at, k), k) << k;
  // Without the last resort, the one join by risk is all.
  prm.voxel_max_segments_last_resort = false;
  seg = segment_scene(s, prm);
  EXPECT_EQ(seg.num_segments, 6);
  EXPECT_EQ(host_of(seg, at, 3), 0u);
  EXPECT_EQ(host_of(seg, at, 5), 5u);
}

/// A grey floor (two_tone_floor, 1.2 m x 1.2 m, a point every 5 mm) with two upright panels
/// standing on it (points every 5 mm, in planes of constant y, each facing the sensor): a grey one
/// of 40 x 45 points (above voxel_leftover_size, or the leftover merge joins it to the floor) and a
/// red one of 30 x 20, and a red flush patch of 48 x 48 points on the floor. `at`: a point of the
/// floor, the grey panel, the red panel and the patch.
Scene floor_with_panels(std::vector<std::size_t>& at) {
  Scene s = testing::two_tone_floor(Eigen::Vector3f(120, 120, 120), Eigen::Vector3f(120, 120, 120));
  at.assign(1, 0);
  for (std::size_t p = 0; p < s.size(); ++p) {
    const Eigen::Vector3f& q = s.xyz[p];
    if (q.x() >= 0.7f && q.x() < 0.94f && q.y() >= 0.25f && q.y() < 0.49f)
      s.rgb[p] = Rgb{200, 40, 40};
  }
  const auto panel = [&](float x0, float y0, int wide, int tall, Rgb colour) {
    at.push_back(s.size() + static_cast<std::size_t>(tall / 2 * wide + wide / 2));
    for (int k = 0; k < tall; ++k)
      for (int i = 0; i < wide; ++i) {
        s.xyz.emplace_back(x0 + 0.005f * i, y0, 0.0025f + 0.005f * k);
        s.rgb.push_back(colour);
      }
  };
  panel(0.2025f, 0.3f, 40, 45, Rgb{120, 120, 120});
  panel(0.8025f, 0.9f, 30, 20, Rgb{200, 40, 40});
  at.push_back(static_cast<std::size_t>(240 * 163 + 73));  // the patch's centre (x 0.82, y 0.37)
  return s;
}

TEST(VoxelSegmentation, SegmentCapLastResortWeighsUnlikeColoursAndNormals) {
  std::vector<std::size_t> at;
  const Scene s = floor_with_panels(at);
  Segmentation off;
  SegmentationParams prm = cap_params(s, 4, off);
  ASSERT_EQ(off.num_segments, 4);
  ASSERT_EQ(std::set<std::int32_t>(
                {off.segment[at[0]], off.segment[at[1]], off.segment[at[2]], off.segment[at[3]]})
                .size(),
            4u);
  const std::vector<double> size = sizes_at(off, at);
  // The red panel is the smallest; the grey panel is smaller than the patch.
  ASSERT_LT(size[2], size[1]);
  ASSERT_LT(size[1], size[3]);
  const auto joined = [&](const Segmentation& seg) {
    std::vector<bool> j;
    for (std::size_t k = 1; k < at.size(); ++k)
      j.push_back(seg.segment[at[k]] == seg.segment[at[0]]);
    return j;
  };
  prm.voxel_max_segments_risk = 0.0;
  prm.voxel_max_segments_last_resort = true;
  // One join: the grey panel (unlike normals: weight 4), not the patch (unlike colours: 4, a
  // larger union) nor the red panel (both: 7), although the red panel's union is the smallest.
  prm.voxel_max_segments = 3;
  Segmentation seg = segment_scene(s, prm);
  check_coverage(s, seg);
  EXPECT_EQ(seg.num_segments, 3);
  EXPECT_EQ(seg.min_segment_size, 300);  // the classic run, the one with the last resort
  EXPECT_EQ(joined(seg), (std::vector<bool>{true, false, false}));
  // Two: the patch too; the red panel, unlike in both, still stays.
  prm.voxel_max_segments = 2;
  seg = segment_scene(s, prm);
  EXPECT_EQ(seg.num_segments, 2);
  EXPECT_EQ(joined(seg), (std::vector<bool>{true, false, true}));
}

/// Two 15 cm x 15 cm patches side by side in one plane (z = 0, points every 5 mm, 900 each), one
/// red and one blue, seen from 1.3 m above: the flush covers of two books, or two pieces of one
/// board. The growth and the merge pass keep them apart by colour, the leftover merge too (colour,
/// and their union of 1,800 points is above voxel_leftover_size).
TEST(VoxelSegmentation, LeftoverFlushSizeJoinsFlushFragmentsWhateverTheirColours) {
  auto patches = [](float dz) {
    Scene s;
    s.sensor_origin = Eigen::Vector3d(0.15, 0.075, 1.3);
    for (int i = 0; i < 60; ++i)
      for (int j = 0; j < 30; ++j) {
        const bool right = i >= 30;
        s.xyz.emplace_back(0.0025f + 0.005f * i, 0.0025f + 0.005f * j, right ? dz : 0.0f);
        s.rgb.push_back(right ? Rgb{40, 40, 200} : Rgb{200, 40, 40});
      }
    return s;
  };
  const Scene flush = patches(0.0f);
  const std::size_t left = 0, right = flush.size() - 1;
  SegmentationParams prm = SegmentationParams::fused_scene();
  prm.voxel_colour_split = 0.0;  // it would cut the joined patches again (two colours)
  const Segmentation off = segment_scene(flush, prm);  // the default: off
  check_coverage(flush, off);
  ASSERT_NE(off.segment[left], off.segment[right]);
  EXPECT_EQ(off.num_segments, 2);
  prm.voxel_leftover_flush_size = 3000;
  const Segmentation on = segment_scene(flush, prm);
  check_coverage(flush, on);
  EXPECT_EQ(on.segment[left], on.segment[right]);
  EXPECT_EQ(on.num_segments, 1);
  // Not when the union (1,800 points) would reach the limit, nor across a 2 cm step.
  prm.voxel_leftover_flush_size = 1800;
  EXPECT_EQ(segment_scene(flush, prm).segment, off.segment);
  prm.voxel_leftover_flush_size = 3000;
  const Scene stepped = patches(0.02f);
  const Segmentation step = segment_scene(stepped, prm);
  EXPECT_NE(step.segment[left], step.segment[right]);
}

// ---- quality metrics on hand-made examples ----------------------------------------------------

TEST(SegmentationQuality, HandComputedValues) {
  // truth:     A A A A B B   (6 points)
  // predicted: 0 0 1 1 1 kNone
  const std::vector<std::int32_t> truth{10, 10, 10, 10, 20, 20};
  const std::vector<std::int32_t> pred{0, 0, 1, 1, 1, kNone};
  const SegmentationQuality q = evaluate_segmentation(truth, pred);
  EXPECT_EQ(q.points, 6u);
  EXPECT_EQ(q.truth_segments, 2);
  EXPECT_EQ(q.predicted_segments, 2);
  // G=A: S0 min(2,0)=0, S1 min(2,1)=1; G=B: S1 min(1,2)=1 -> 2/6.
  EXPECT_NEAR(q.under_segmentation_error, 2.0 / 6.0, 1e-12);
  EXPECT_EQ(q.over_segmentation_count, 1);               // both segments have majority A
  EXPECT_EQ(q.missed_truth_segments, 1);                 // B is nobody's majority
  EXPECT_NEAR(q.pure_point_fraction, 2.0 / 6.0, 1e-12);  // only S0 is pure
  EXPECT_NEAR(q.unassigned_fraction, 1.0 / 6.0, 1e-12);
  EXPECT_EQ(q.boundary_f1, -1.0);
}

TEST(SegmentationQuality, BoundaryScore) {
  // 8x1 image: truth boundary between 3|4, predicted between 5|6: 2 pixels off.
  std::vector<std::int32_t> truth(8), pred(8);
  for (int i = 0; i < 8; ++i) {
    truth[static_cast<std::size_t>(i)] = i < 4 ? 1 : 2;
    pred[static_cast<std::size_t>(i)] = i < 6 ? 1 : 2;
  }
  QualityParams prm;
  prm.boundary_tolerance = 0;
  SegmentationQuality q = evaluate_segmentation(truth, pred, 8, 1, prm);
  EXPECT_EQ(q.boundary_f1, 0.0);
  prm.boundary_tolerance = 1;  // truth {3,4}, predicted {5,6}: 4 is within 1 of 5, 5 of 4
  q = evaluate_segmentation(truth, pred, 8, 1, prm);
  EXPECT_NEAR(q.boundary_recall, 0.5, 1e-12);
  EXPECT_NEAR(q.boundary_precision, 0.5, 1e-12);
  prm.boundary_tolerance = 3;
  q = evaluate_segmentation(truth, pred, 8, 1, prm);
  EXPECT_NEAR(q.boundary_f1, 1.0, 1e-12);
  EXPECT_EQ(evaluate_segmentation(truth, truth, 8, 1).boundary_f1, 1.0);
  EXPECT_THROW(evaluate_segmentation(truth, std::vector<std::int32_t>(3)), InvalidArgument);
}

}  // namespace
}  // namespace scenelab
