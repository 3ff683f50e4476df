// Tests of the split of grown regions (SegmentationParams::voxel_split_step, session 6; the cut,
// s6-cut; the tilt band, voxel_split_tilt_deg, session 7; the crease split,
// voxel_split_crease_deg, session 16) and of the slab edges
// (voxel_slab_edge, session 8, and voxel_slab_band, session 13) and the colour split
// (voxel_colour_split, session 14, and its chroma test, session 15) at the end of the file: a floor
// whose two halves are parallel planes 8 mm apart, joined by a gentle ramp that the growth
// crosses, is one segment without the split and two with it (and the merge passes do not join
// them again); a flat noisy floor and a gently curved surface stay one segment; the output is
// deterministic and does not depend on the number of threads.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <tuple>
#include <utility>
#include <vector>

#include "check_coverage.hpp"
#include "scenelab/segmentation/segmentation.hpp"
#include "synthetic_scene.hpp"

namespace scenelab {
namespace {

using testing::index_noise;

/// A 1.2 m x 0.6 m grey surface (points every 5 mm) seen from `above` metres above its centre,
/// of height z(x) and with noise of +-noise_mm along z.
template <class Height>
Scene surface(Height z, float noise_mm, double above = 2.0) {
  return testing::height_field([&z](float x, float) { return z(x); }, noise_mm, above);
}

/// Two parallel planes `step` metres apart (x < 0.57 m at 0, x > 0.63 m at `step`), a linear ramp
/// between.
float stepped(float x, float step = 0.008f) {
  return step * std::clamp((x - 0.57f) / 0.06f, 0.0f, 1.0f);
}

using testing::check_coverage;
using testing::off_the_cut;

/// The largest segment's share of the points with x in [x0, x1).
double majority_share(const Scene& s, const Segmentation& seg, float x0, float x1,
                      std::int32_t& label) {
  std::vector<int> count(static_cast<std::size_t>(seg.num_segments), 0);
  int total = 0;
  for (std::size_t p = 0; p < s.size(); ++p)
    if (s.xyz[p].x() >= x0 && s.xyz[p].x() < x1) {
      ++count[static_cast<std::size_t>(seg.segment[p])];
      ++total;
    }
  const auto it = std::max_element(count.begin(), count.end());
  label = static_cast<std::int32_t>(it - count.begin());
  return total > 0 ? static_cast<double>(*it) / total : 0.0;
}

/// The two planes of a stepped surface (away from the ramp at 0.57-0.63 m) each lie in one
/// segment, and the two are different; 2 or 3 segments in all.
void expect_two_planes(const Scene& s, const Segmentation& seg) {
  std::int32_t low = kNone, high = kNone;
  EXPECT_GT(majority_share(s, seg, 0.0f, 0.54f, low), 0.98);
  EXPECT_GT(majority_share(s, seg, 0.66f, 1.2f, high), 0.98);
  EXPECT_NE(low, high);
  EXPECT_GE(seg.num_segments, 2);
  EXPECT_LE(seg.num_segments, 3);
}

/// Segments `s` twice on one thread and once on two, expects the same output every time, and
/// returns it.
Segmentation segment_deterministically(const Scene& s, SegmentationParams prm) {
  prm.threads = 1;
  const Segmentation a = segment_scene(s, prm);
  const Segmentation b = segment_scene(s, prm);
  prm.threads = 2;
  const Segmentation c = segment_scene(s, prm);
  EXPECT_EQ(a.segment, b.segment);
  EXPECT_EQ(a.segment, c.segment);
  EXPECT_EQ(a.segment_size, c.segment_size);
  return a;
}

TEST(VoxelRegionSplit, TwoParallelPlanesAreSplit) {
  // 8 mm apart, seen from 2 m (tau = 14 mm: the gap lies between 6 mm and 0.7 tau = 9.8 mm).
  const Scene s = surface([](float x) { return stepped(x); }, 1.0f);
  SegmentationParams prm = SegmentationParams::fused_scene();
  EXPECT_EQ(prm.voxel_split_step, 0.006);  // on by default (session 6)
  prm.voxel_split_step = 0.0;              // off: the growth crosses the ramp
  const Segmentation off = segment_scene(s, prm);
  check_coverage(s, off);
  EXPECT_EQ(off.num_segments, 1);
  prm.voxel_split_step = 0.006;
  const Segmentation on = segment_scene(s, prm);
  check_coverage(s, on);
  expect_two_planes(s, on);
  // A gap test above the step keeps the region whole.
  prm.voxel_split_step = 0.009;
  EXPECT_EQ(segment_scene(s, prm).num_segments, 1);
}

/// A gap above 0.7 tau(d) is taken for the sensor's (disparity terraces, layers of far walls): a
/// 12 mm step seen from 1.3 m (tau = 9.4 mm) is not split, the same step at 9 mm from 2 m is.
TEST(VoxelRegionSplit, GapsAboveTheSensorLimitAreNotSplit) {
  SegmentationParams prm = SegmentationParams::fused_scene();
  const Scene near = surface([](float x) { return stepped(x, 0.012f); }, 1.0f, 1.3);
  EXPECT_EQ(segment_scene(near, prm).num_segments, 1);
  const Scene far = surface([](float x) { return stepped(x, 0.009f); }, 1.0f, 2.0);
  EXPECT_GE(segment_scene(far, prm).num_segments, 2);
}

TEST(VoxelRegionSplit, FlatNoisyPlaneIsNotSplit) {
  const Scene s = surface([](float) { return 0.0f; }, 3.0f);
  SegmentationParams prm = SegmentationParams::fused_scene();
  prm.voxel_split_step = 0.006;
  const Segmentation on = segment_scene(s, prm);
  check_coverage(s, on);
  EXPECT_EQ(on.num_segments, 1);
  // Even with a gap limit far below the noise, nothing is split (the gap of a noise split is
  // about 0).
  prm.voxel_split_step = 0.001;
  EXPECT_EQ(segment_scene(s, prm).num_segments, 1);
}

TEST(VoxelRegionSplit, GentlyCurvedSurfaceIsNotSplit) {
  // A cylinder of radius 2 m about an axis along y through (0.6, *, -2): 1.2 m wide, 90 mm of
  // sagitta, normals within 17.5 degrees of vertical.
  const auto arc = [](float x) {
    const float u = x - 0.6f;
    return std::sqrt(4.0f - u * u) - 2.0f;
  };
  const Scene s = surface(arc, 1.0f);
  SegmentationParams prm = SegmentationParams::fused_scene();
  prm.voxel_split_step = 0.0;
  const Segmentation off = segment_scene(s, prm);
  check_coverage(s, off);
  ASSERT_EQ(off.num_segments, 1);
  prm.voxel_split_step = 0.006;
  const Segmentation on = segment_scene(s, prm);
  check_coverage(s, on);
  EXPECT_EQ(on.num_segments, 1);
}

/// `a` with `b` beside it, shifted by dy metres along y (separate surfaces, separate regions).
Scene beside(Scene a, const Scene& b, float dy) {
  for (std::size_t p = 0; p < b.size(); ++p) {
    a.xyz.push_back(b.xyz[p] + Eigen::Vector3f(0.0f, dy, 0.0f));
    a.rgb.push_back(b.rgb[p]);
  }
  return a;
}

TEST(VoxelRegionSplit, DeterministicAndThreadIndependent) {
  // Four separate stepped surfaces (8, 9, 8 and 7 mm), so that both threads get regions to test.
  Scene s = surface([](float x) { return stepped(x); }, 2.0f);
  s = beside(s, surface([](float x) { return stepped(x, 0.009f); }, 2.0f), 0.9f);
  s = beside(s, surface([](float x) { return stepped(1.2f - x); }, 2.0f), 1.8f);
  s = beside(s, surface([](float x) { return stepped(x, 0.007f); }, 2.0f), -0.9f);
  s.sensor_origin = Eigen::Vector3d(0.6, 0.75, 2.0);
  SegmentationParams prm = SegmentationParams::fused_scene();
  prm.voxel_split_step = 0.006;
  const Segmentation a = segment_deterministically(s, prm);
  // More than one region was split (each surface is one region without the split).
  prm.voxel_split_step = 0.0;
  EXPECT_EQ(segment_scene(s, prm).num_segments, 4);
  EXPECT_GE(a.num_segments, 6);
}

/// Segmenting `s` with `field` set to each of `values` (and NaN) throws InvalidArgument.
void expect_rejected(const Scene& s, double SegmentationParams::*field,
                     std::initializer_list<double> values) {
  for (double v : values) {
    SegmentationParams prm = SegmentationParams::fused_scene();
    prm.*field = v;
    EXPECT_THROW(segment_scene(s, prm), InvalidArgument) << v;
  }
  SegmentationParams prm = SegmentationParams::fused_scene();
  prm.*field = std::nan("");
  EXPECT_THROW(segment_scene(s, prm), InvalidArgument);
}

TEST(VoxelRegionSplit, BadParameter) {
  expect_rejected(surface([](float x) { return stepped(x); }, 1.0f),
                  &SegmentationParams::voxel_split_step, {-0.001, 1.0});
}

// The step-following partition (SegmentationParams::voxel_split_cut_smoothness, s6-cut): a floor
// made of a flat plane and, 8 mm above it across a gentle ramp, a second plane that tilts up 3 cm/m
// away from the step. The default two-means partition leaves it whole (the guards refuse it); the
// minimum cut of the two planes' distances splits it at the step.

/// Flat for x < 0.57 m; a ramp to `step` at x = 0.63 m; beyond, a plane rising by `slope` per
/// metre of x.
float tilted_step(float x, float step, float slope) {
  const float ramp = step * std::clamp((x - 0.57f) / 0.06f, 0.0f, 1.0f);
  return ramp + slope * std::max(0.0f, x - 0.63f);
}

TEST(VoxelRegionSplitCut, TiltedSecondPlaneIsSplitByTheCutOnly) {
  // The second plane rises 3 cm per metre (1.7 degrees): 8 mm above the first at the step, 25 mm
  // at the far end.
  const Scene s = surface([](float x) { return tilted_step(x, 0.008f, 0.03f); }, 1.0f);
  SegmentationParams prm = SegmentationParams::fused_scene();
  EXPECT_EQ(prm.voxel_split_cut_smoothness, 0.0);  // off by default
  const Segmentation two_means = segment_scene(s, prm);
  EXPECT_EQ(two_means.num_segments, 1);
  prm.voxel_split_cut_smoothness = 0.5;
  const Segmentation cut = segment_scene(s, prm);
  expect_two_planes(s, cut);
  // Without the split at all the region is one segment (the growth crosses the ramp).
  prm.voxel_split_step = 0.0;
  EXPECT_EQ(segment_scene(s, prm).num_segments, 1);
}

TEST(VoxelRegionSplitCut, FlatAndCurvedSurfacesAreNotSplit) {
  SegmentationParams prm = SegmentationParams::fused_scene();
  prm.voxel_split_cut_smoothness = 0.5;
  const Scene flat = surface([](float) { return 0.0f; }, 1.0f);
  EXPECT_EQ(segment_scene(flat, prm).num_segments, 1);
  // A cylinder of radius 2 m (90 mm of sagitta over the 1.2 m).
  const Scene arc = surface(
      [](float x) {
        const float u = x - 0.6f;
        return std::sqrt(4.0f - u * u) - 2.0f;
      },
      1.0f);
  EXPECT_EQ(segment_scene(arc, prm).num_segments, 1);
}

TEST(VoxelRegionSplitCut, DeterministicAndThreadIndependent) {
  const Scene s = surface([](float x) { return tilted_step(x, 0.008f, 0.03f); }, 1.0f);
  SegmentationParams prm = SegmentationParams::fused_scene();
  prm.voxel_split_cut_smoothness = 0.5;
  const Segmentation a = segment_deterministically(s, prm);
  EXPECT_GE(a.num_segments, 2);
}

TEST(VoxelRegionSplitCut, BadParameter) {
  expect_rejected(surface([](float) { return 0.0f; }, 1.0f),
                  &SegmentationParams::voxel_split_cut_smoothness, {-0.1, 101.0});
}

// The tilt band (SegmentationParams::voxel_split_tilt_deg, s7-seg): a table-like slab seen from
// the front and above, a 1.2 m x 0.6 m horizontal top at 0.75 m and, below its front edge, a
// 1.2 m x 0.4 m vertical front. The front's top 4 cm stand for the top's edge, flush with the
// front (another part of the object, the same colour): next to the crease the voxel normals tilt
// towards the top, so that band is split from the rest of the front.

/// The slab: top (z = 0.75, y in [0, 0.005 top_rows]: 0.6 m unless given, x in (top_x0, top_x1):
/// the whole width, 1.2 m, unless given) and front (y = 0, z in [0.75 - 0.005 front_rows, 0.75]:
/// [0.35, 0.75] unless given, x in [front_x0, front_x1]: the whole width unless given), points
/// every 5 mm (on the same columns x = 2.5 mm + 5 mm i), noise of +-1 mm along each face's
/// normal, seen from (0.6, -1.6, 1.8).
Scene slab(int top_rows = 120, float front_x0 = 0.0f, float front_x1 = 1.2f, int front_rows = 80,
           float top_x0 = 0.0f, float top_x1 = 1.2f) {
  Scene s;
  s.sensor_origin = Eigen::Vector3d(0.6, -1.6, 1.8);
  std::uint64_t k = 0;
  for (int i = 0; i < 240; ++i) {
    const float x = 0.0025f + 0.005f * static_cast<float>(i);
    for (int j = 0; j < top_rows && x > top_x0 && x < top_x1; ++j, ++k)
      s.xyz.emplace_back(x, 0.0025f + 0.005f * static_cast<float>(j),
                         0.75f + index_noise(k, 0.001f));
    if (x < front_x0 || x > front_x1) continue;
    for (int j = 0; j < front_rows; ++j, ++k)
      s.xyz.emplace_back(x, index_noise(k, 0.001f), 0.7475f - 0.005f * static_cast<float>(j));
  }
  s.rgb.assign(s.size(), Rgb{140, 110, 80});
  return s;
}

/// The segment holding most of the points that `where` selects.
template <class Where>
std::int32_t majority_segment(const Scene& s, const Segmentation& seg, Where where) {
  std::vector<int> count(static_cast<std::size_t>(seg.num_segments), 0);
  for (std::size_t p = 0; p < s.size(); ++p)
    if (where(s.xyz[p])) ++count[static_cast<std::size_t>(seg.segment[p])];
  return static_cast<std::int32_t>(std::max_element(count.begin(), count.end()) - count.begin());
}

/// The share of the slab front's points with z in [z0, z1) that lie in segment `id`.
double front_share_in(const Scene& s, const Segmentation& seg, std::int32_t id, float z0,
                      float z1) {
  int in = 0, total = 0;
  for (std::size_t p = 0; p < s.size(); ++p)
    if (s.xyz[p].y() < 0.002f && s.xyz[p].z() >= z0 && s.xyz[p].z() < z1) {
      ++total;
      in += seg.segment[p] == id ? 1 : 0;
    }
  return total > 0 ? static_cast<double>(in) / total : 0.0;
}

bool top_middle(const Eigen::Vector3f& x) { return x.z() > 0.745f && x.y() > 0.2f && x.y() < 0.4f; }
bool front_middle(const Eigen::Vector3f& x) {
  return x.y() < 0.002f && x.z() >= 0.45f && x.z() < 0.65f;
}

/// The share of the front's points with z in [z0, z1) that lie in the segment holding most of the
/// front's middle (z in [0.45, 0.65)).
double share_with_front_middle(const Scene& s, const Segmentation& seg, float z0, float z1) {
  return front_share_in(s, seg, majority_segment(s, seg, front_middle), z0, z1);
}

TEST(VoxelRegionSplitTilt, BandOfTiltedNormalsUnderACreaseIsSplit) {
  const Scene s = slab();
  SegmentationParams prm = SegmentationParams::fused_scene();
  // At the classic minimum segment size: under the cap (the default) these small scenes can keep
  // pieces of 100-300 points as segments of their own (docs/segmentation.md, step 4b).
  prm.voxel_min_segment_size_under_cap = 0;
  EXPECT_EQ(prm.voxel_split_tilt_deg, 0.0);  // off by default (session 7)
  prm.voxel_slab_edge = 0.0;                 // which would move that band to the top
  prm.voxel_split_tilt_deg = 8.0;
  const Segmentation on = segment_scene(s, prm);
  check_coverage(s, on);
  prm.voxel_split_tilt_deg = 0.0;
  const Segmentation off = segment_scene(s, prm);
  check_coverage(s, off);
  // Without the tilt band the front's top edge lies in the front's segment; with it, not.
  EXPECT_GT(share_with_front_middle(s, off, 0.71f, 0.735f), 0.9);
  EXPECT_LT(share_with_front_middle(s, on, 0.71f, 0.735f), 0.1);
  // The front's lower part stays with its middle.
  EXPECT_GT(share_with_front_middle(s, on, 0.36f, 0.6f), 0.98);
  // One band (the top's own band along the crease may be split too).
  EXPECT_GE(on.num_segments, off.num_segments + 1);
  EXPECT_LE(on.num_segments, off.num_segments + 2);
  // A band angle above the band's tilt leaves the front whole.
  prm.voxel_split_tilt_deg = 40.0;
  EXPECT_GT(share_with_front_middle(s, segment_scene(s, prm), 0.71f, 0.735f), 0.9);
}

TEST(VoxelRegionSplitTilt, FlatAndCurvedSurfacesAreNotSplit) {
  SegmentationParams prm = SegmentationParams::fused_scene();
  prm.voxel_split_tilt_deg = 8.0;
  const Scene flat = surface([](float) { return 0.0f; }, 3.0f);
  EXPECT_EQ(segment_scene(flat, prm).num_segments, 1);
  // A cylinder of radius 2 m (normals within 17.5 degrees of vertical) and one of 1.5 m.
  for (float r : {2.0f, 1.5f}) {
    const Scene arc = surface(
        [r](float x) {
          const float u = x - 0.6f;
          return std::sqrt(r * r - u * u) - r;
        },
        1.0f);
    SegmentationParams off = prm;
    off.voxel_split_tilt_deg = 0.0;
    const int whole = segment_scene(arc, off).num_segments;
    EXPECT_EQ(segment_scene(arc, prm).num_segments, whole) << "radius " << r;
  }
}

TEST(VoxelRegionSplitTilt, DeterministicAndThreadIndependent) {
  Scene s = slab();
  const Scene second = slab();
  for (std::size_t p = 0; p < second.size(); ++p) {
    s.xyz.push_back(second.xyz[p] + Eigen::Vector3f(1.6f, 0.0f, 0.0f));
    s.rgb.push_back(second.rgb[p]);
  }
  s.sensor_origin = Eigen::Vector3d(1.4, -1.8, 1.8);
  SegmentationParams prm = SegmentationParams::fused_scene();
  prm.voxel_slab_edge = 0.0;
  prm.voxel_split_tilt_deg = 8.0;
  const Segmentation a = segment_deterministically(s, prm);
  prm.voxel_split_tilt_deg = 0.0;
  EXPECT_GE(a.num_segments, segment_scene(s, prm).num_segments + 2);
}

TEST(VoxelRegionSplitTilt, AWideBentStripIsNotABand) {
  // The last 10 cm of the surface bent up by 11 degrees: its normals are tilted past the band
  // angle and its points stay within tau of the plane on average, but it is about 7 voxels wide,
  // not a crease band, so the narrowness guard refuses it. (Checked when written: with that guard
  // removed, a temporary edit, this strip is split off; 5 cm bent by 18 degrees is split with it.)
  const float slope = std::tan(11.0f * static_cast<float>(M_PI) / 180.0f);
  const Scene bent =
      surface([slope](float x) { return x < 1.1f ? 0.0f : (x - 1.1f) * slope; }, 1.0f);
  SegmentationParams prm = SegmentationParams::fused_scene();
  prm.voxel_split_tilt_deg = 0.0;
  const int off = segment_scene(bent, prm).num_segments;
  prm.voxel_split_tilt_deg = 8.0;
  const Segmentation on = segment_scene(bent, prm);
  check_coverage(bent, on);
  EXPECT_EQ(off, 1);
  EXPECT_EQ(on.num_segments, off);
}

TEST(VoxelRegionSplitTilt, BadParameter) {
  expect_rejected(surface([](float) { return 0.0f; }, 1.0f),
                  &SegmentationParams::voxel_split_tilt_deg, {-1.0, 46.0});
}

// The crease split (SegmentationParams::voxel_split_crease_deg, session 16): two flat faces that
// meet at a crease shallower than the growth's plane test (25 degrees) grow into one region (the
// normals turn gradually over the normals' support); such a region is cut in two.

TEST(VoxelRegionSplitCrease, TwoFacesAtAShallowCreaseAreSplit) {
  const Scene s = testing::creased_surface(20.0f);
  SegmentationParams prm = SegmentationParams::fused_scene();
  EXPECT_EQ(prm.voxel_split_crease_deg, 16.0);  // on by default (session 16)
  const Segmentation on = segment_scene(s, prm);
  check_coverage(s, on);
  std::int32_t flat = kNone, rising = kNone;
  EXPECT_GT(majority_share(s, on, 0.0f, 0.55f, flat), 0.98);
  EXPECT_GT(majority_share(s, on, 0.65f, 1.2f, rising), 0.98);
  EXPECT_NE(flat, rising);
  EXPECT_EQ(on.num_segments, 2);
  prm.voxel_split_crease_deg = 0.0;
  EXPECT_EQ(segment_scene(s, prm).num_segments, 1);
  // An angle above the crease's leaves the region whole, and so does a crease below the angle.
  prm.voxel_split_crease_deg = 25.0;
  EXPECT_EQ(segment_scene(s, prm).num_segments, 1);
  prm.voxel_split_crease_deg = 16.0;
  EXPECT_EQ(segment_scene(testing::creased_surface(12.0f), prm).num_segments, 1);
}

TEST(VoxelRegionSplitCrease, ANarrowFaceToo) {
  // The last 7 cm rise at 22 degrees (a sofa frame's strip above a reclined back cushion): too
  // narrow to test its own flatness, but the wide face is flat and the strip lies off its plane.
  // (The strip is narrower than twice the normals' support, so none of its normals has its true
  // tilt and the cut follows the blurred ones: a 5 cm strip was cut about 2 cm out from the
  // crease when this was written.)
  const Scene s = testing::creased_surface(22.0f, 1.13f);
  SegmentationParams prm = SegmentationParams::fused_scene();
  const Segmentation on = segment_scene(s, prm);
  check_coverage(s, on);
  std::int32_t flat = kNone, strip = kNone;
  EXPECT_GT(majority_share(s, on, 0.0f, 1.1f, flat), 0.98);
  EXPECT_GT(majority_share(s, on, 1.145f, 1.2f, strip), 0.95);
  EXPECT_NE(flat, strip);
  prm.voxel_split_crease_deg = 0.0;
  EXPECT_EQ(segment_scene(s, prm).num_segments, 1);
}

/// A sofa back seen from above (2 m over the middle; points every 5 mm, +-1 mm of noise): two
/// cushions (y < frame_y; x below and above 0.6 m, 2 cm apart) reclined by a_deg and b_deg from
/// the frame (y >= frame_y, z = 0) that they meet along y = frame_y.
Scene sofa_back(float a_deg, float b_deg, float frame_y) {
  const float ta = std::tan(a_deg * static_cast<float>(M_PI) / 180.0f);
  const float tb = std::tan(b_deg * static_cast<float>(M_PI) / 180.0f);
  return testing::height_field([=](float x, float y) {
    if (y >= frame_y) return 0.0f;
    if (x > 0.59f && x < 0.61f) return std::numeric_limits<float>::quiet_NaN();
    return (frame_y - y) * (x < 0.6f ? ta : tb);
  });
}

TEST(VoxelRegionSplitCrease, AFrameAboveTwoCushionsOfDifferentRecline) {
  // Cushions at 18 and 30 degrees and an 8 cm frame: the two-class cut of the tilt parts the 30
  // degree cushion from the 18 degree one and the frame (checked when written: with it instead of
  // the three-class cut, a temporary edit, this was one segment); the three-class cut's choice
  // parts the frame from both.
  const float frame_y = 0.52f;
  const Scene s = sofa_back(18.0f, 30.0f, frame_y);
  SegmentationParams prm = SegmentationParams::fused_scene();
  const Segmentation on = segment_scene(s, prm);
  check_coverage(s, on);
  const std::int32_t frame =
      majority_segment(s, on, [&](const Eigen::Vector3f& x) { return x.y() > frame_y + 0.02f; });
  const auto cushion = [&](bool first) {
    return majority_segment(s, on, [&](const Eigen::Vector3f& x) {
      return x.y() < frame_y - 0.05f && (x.x() < 0.6f) == first;
    });
  };
  EXPECT_NE(frame, cushion(true));
  EXPECT_NE(frame, cushion(false));
  int frame_in_frame = 0, frame_points = 0;
  for (std::size_t p = 0; p < s.size(); ++p)
    if (s.xyz[p].y() > frame_y + 0.02f) {
      ++frame_points;
      frame_in_frame += on.segment[p] == frame ? 1 : 0;
    }
  EXPECT_GT(frame_in_frame, 0.98 * frame_points);
  prm.voxel_split_crease_deg = 0.0;
  EXPECT_EQ(segment_scene(s, prm).num_segments, 1);
}

/// A cylinder of radius r about an axis along y through (0.6, *, -r), points every 5 mm within
/// 0.98 r of the axis (+-1 mm of noise), seen from `above` metres over its top.
Scene cylinder_arc(float r, double above) {
  return testing::height_field(
      [r](float x, float) {
        const float u = x - 0.6f;
        return std::abs(u) < 0.98f * r ? std::sqrt(r * r - u * u) - r
                                       : std::numeric_limits<float>::quiet_NaN();
      },
      1.0f, above);
}

TEST(VoxelRegionSplitCrease, CurvedSurfacesAreNotSplit) {
  // Cylinders of radius 2 m down to 0.3 m: the growth's plane test parts the smaller ones into
  // regions whose normals span up to about 50 degrees, and their halves' mean normals are 17-25
  // degrees apart, but beyond the normals' support from the cut the normals keep turning (by
  // 0.2-0.5 of the halves' difference, against 0 on flat faces): no more segments than without
  // the crease split. (Checked when written: without the flatness test, a temporary edit, radius
  // 2 m gave 2 segments instead of 1, 1.5 and 1 m 3 instead of 2, 0.7 m 5 instead of 3.)
  // Radii 0.3-0.5 m, and all of them seen from 3 m as well, were added after the code review
  // (no difference either).
  for (double above : {2.0, 3.0})
    for (float r : {2.0f, 1.5f, 1.0f, 0.7f, 0.5f, 0.4f, 0.3f}) {
      const Scene arc = cylinder_arc(r, above);
      SegmentationParams prm = SegmentationParams::fused_scene();
      const Segmentation on = segment_scene(arc, prm);
      check_coverage(arc, on);
      prm.voxel_split_crease_deg = 0.0;
      EXPECT_EQ(on.num_segments, segment_scene(arc, prm).num_segments)
          << "radius " << r << " from " << above << " m";
    }
}

TEST(VoxelRegionSplitCrease, ABandOfBlurredNormalsIsNotAFace) {
  // The slab's front, without the slab edges: next to the 90-degree crease its top band's normals
  // tilt towards the top (the tilt band's case), but the band lies on the front's plane (0.03-0.13
  // tau(d) off it on average, against the 0.5 tau a face must be). (Checked when written: without
  // that test, a temporary edit, the band was cut off and the slab edges' tests failed.)
  const Scene s = slab();
  SegmentationParams prm = SegmentationParams::fused_scene();
  prm.voxel_slab_edge = 0.0;
  const Segmentation on = segment_scene(s, prm);
  check_coverage(s, on);
  prm.voxel_split_crease_deg = 0.0;
  EXPECT_EQ(on.segment, segment_scene(s, prm).segment);
}

TEST(VoxelRegionSplitCrease, DeterministicAndThreadIndependent) {
  const Scene s = beside(testing::creased_surface(20.0f), testing::creased_surface(24.0f), 0.8f);
  SegmentationParams prm = SegmentationParams::fused_scene();
  const Segmentation a = segment_deterministically(s, prm);
  check_coverage(s, a);
  EXPECT_EQ(a.num_segments, 4);
  prm.voxel_split_crease_deg = 0.0;
  EXPECT_EQ(segment_scene(s, prm).num_segments, 2);
}

TEST(VoxelRegionSplitCrease, BadParameter) {
  expect_rejected(testing::creased_surface(20.0f), &SegmentationParams::voxel_split_crease_deg,
                  {-1.0, 46.0});
}

// Slab edges (SegmentationParams::voxel_slab_edge, session 8): the slab's front top 3 cm stand for
// the top's own edge face. Under the convex crease they are grown with the front, whose normals
// they share; the rule gives them to the top.

/// The slab (world coordinates `s`) in two segments, the top and the front, with the front's top
/// 2.5-3 cm in the top's and the front from 5 cm below the crease down whole.
void expect_band_with_top(const Scene& s, const Segmentation& seg) {
  const std::int32_t top = majority_segment(s, seg, top_middle);
  const std::int32_t front = majority_segment(s, seg, front_middle);
  ASSERT_NE(top, front);
  EXPECT_GT(front_share_in(s, seg, top, 0.72f, 0.735f), 0.9);
  EXPECT_GT(front_share_in(s, seg, top, 0.725f, 0.75f), 0.9);
  EXPECT_GT(front_share_in(s, seg, front, 0.36f, 0.70f), 0.98);
  EXPECT_EQ(seg.num_segments, 2);
}

TEST(VoxelSlabEdge, TopEdgeUnderAConvexCreaseJoinsTheTop) {
  const Scene s = slab();
  SegmentationParams prm = SegmentationParams::fused_scene();
  EXPECT_EQ(prm.voxel_slab_edge, 0.03);  // on by default (session 8)
  const Segmentation on = segment_deterministically(s, prm);
  check_coverage(s, on);
  expect_band_with_top(s, on);
  // Off, the band stays with the front.
  prm.voxel_slab_edge = 0.0;
  const Segmentation off = segment_scene(s, prm);
  const std::int32_t front_off = majority_segment(s, off, front_middle);
  EXPECT_GT(front_share_in(s, off, front_off, 0.72f, 0.735f), 0.9);
  EXPECT_EQ(off.num_segments, 2);
}

TEST(VoxelSlabEdge, OnlyUnderFacesThatLookUp) {
  // The same slab with `up` pointing down or sideways: the top is no slab top, nothing moves.
  const Scene s = slab();
  for (const Eigen::Vector3d& up : {Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(1, 0, 0)}) {
    SegmentationParams prm = SegmentationParams::fused_scene();
    prm.up = up;
    const Segmentation seg = segment_scene(s, prm);
    const std::int32_t front = majority_segment(s, seg, front_middle);
    ASSERT_NE(majority_segment(s, seg, top_middle), front);
    EXPECT_GT(front_share_in(s, seg, front, 0.72f, 0.735f), 0.9) << up.transpose();
  }
}

TEST(VoxelSlabEdge, UpInACameraFrame) {
  // The slab in an upright camera's optical frame (world (x, y, z) -> (x, -z, y)) with up = -y:
  // the band joins the top and the rest of the front stays whole, as in the world frame.
  const Scene s = slab();
  Scene cam = s;
  auto to_camera = [](const Eigen::Vector3f& x) { return Eigen::Vector3f(x.x(), -x.z(), x.y()); };
  for (Eigen::Vector3f& x : cam.xyz) x = to_camera(x);
  cam.sensor_origin = Eigen::Vector3d(0.6, -1.8, -1.6);
  SegmentationParams prm = SegmentationParams::fused_scene();
  prm.up = Eigen::Vector3d(0, -1, 0);
  const Segmentation seg = segment_scene(cam, prm);
  check_coverage(cam, seg);
  expect_band_with_top(s, seg);  // by the world coordinates (the points are in the same order)
}

TEST(VoxelSlabEdge, NotUnderANarrowTop) {
  // A top 6 cm deep (a backrest's top face, a board's edge) is a narrow face itself, not a slab's
  // top: it reaches less than 7.5 cm behind the front's plane, and the front keeps its band.
  // Also when the front spans only the middle of the top's length, so that a search within the
  // top can run along it beyond the front's ends (it must reach 7.5 cm behind the front's plane).
  for (const auto& [x0, x1] : {std::pair{0.0f, 1.2f}, std::pair{0.45f, 0.75f}}) {
    const Scene s = slab(12, x0, x1);
    const Segmentation seg = segment_scene(s, SegmentationParams::fused_scene());
    check_coverage(s, seg);
    const std::int32_t front = majority_segment(s, seg, front_middle);
    const auto top = majority_segment(s, seg, [](const Eigen::Vector3f& x) {
      return x.z() > 0.745f && x.y() > 0.035f && x.x() > 0.5f && x.x() < 0.7f;  // its far half
    });
    ASSERT_NE(top, front) << x0;
    EXPECT_GT(front_share_in(s, seg, front, 0.72f, 0.735f), 0.9) << x0;
  }
}

TEST(VoxelSlabEdge, NotUnderAShortTop) {
  // A block's top 20 cm long along the crease (a sofa arm's top is 15-26 cm wide in sim/) over a
  // flush front as wide: the front is as likely the block's own side as the top's edge (an arm's
  // front is no part of the arm's top), so it keeps its band (session 17). Under a top 40 cm
  // long (and its front) the band joins the top, as under the 1.2 m slab.
  for (const float len : {0.2f, 0.4f}) {
    const float x0 = 0.6f - 0.5f * len, x1 = 0.6f + 0.5f * len;
    const Scene s = slab(120, x0, x1, 80, x0, x1);
    const Segmentation seg = segment_scene(s, SegmentationParams::fused_scene());
    check_coverage(s, seg);
    const std::int32_t top = majority_segment(s, seg, top_middle);
    const std::int32_t front = majority_segment(s, seg, front_middle);
    ASSERT_NE(top, front) << len;
    EXPECT_GT(front_share_in(s, seg, len < 0.3f ? front : top, 0.72f, 0.735f), 0.9) << len;
    EXPECT_GT(front_share_in(s, seg, front, 0.36f, 0.70f), 0.98) << len;
  }
  // A stepped band still joins a short top: a seat 20 cm long over a band 9 cm tall and 1 cm
  // proud (the front goes on flush beside the seat).
  const Scene s = testing::sofa_front(0.01f, 0.09f, 0.5f, 0.7f);
  const Segmentation seg = segment_scene(s, SegmentationParams::fused_scene());
  check_coverage(s, seg);
  const std::int32_t seat = majority_segment(s, seg, [](const Eigen::Vector3f& x) {
    return x.z() > 0.445f && x.y() > 0.2f && x.x() > 0.55f && x.x() < 0.65f;
  });
  ASSERT_NE(seat, majority_segment(s, seg, [](const Eigen::Vector3f& x) {
              return x.y() > -0.004f && x.y() < 0.004f && x.z() > 0.1f && x.z() < 0.3f;
            }));
  int in = 0, total = 0;
  for (std::size_t p = 0; p < s.size(); ++p) {
    const Eigen::Vector3f& x = s.xyz[p];
    if (x.y() < -0.006f && x.z() > 0.37f && x.z() < 0.44f && x.x() > 0.53f && x.x() < 0.67f) {
      ++total;
      in += seg.segment[p] == seat ? 1 : 0;
    }
  }
  ASSERT_GT(total, 100);
  EXPECT_GT(static_cast<double>(in) / total, 0.9);
}

TEST(VoxelSlabEdge, NotFromAFaceThatIsANarrowBandItself) {
  // A front only 6 cm tall (the top's edge as a segment of its own, a drawer's rail): its band
  // would be half of it, more than a quarter, so it keeps all of it.
  const Scene s = slab(120, 0.0f, 1.2f, 12);
  const Segmentation seg = segment_scene(s, SegmentationParams::fused_scene());
  check_coverage(s, seg);
  const std::int32_t top = majority_segment(s, seg, top_middle);
  const std::int32_t front = majority_segment(
      s, seg, [](const Eigen::Vector3f& x) { return x.y() < 0.002f && x.z() < 0.71f; });
  ASSERT_NE(top, front);
  EXPECT_GT(front_share_in(s, seg, front, 0.715f, 0.735f), 0.9);
}

TEST(VoxelSlabEdge, RsQuarterCountsOverAllItsTops) {
  // A front 10 cm tall under a top made of two halves of different colours (two segments): each
  // half's band is about 15% of the front, both together about 30%, more than a quarter, so the
  // front keeps both (with the quarter counted per top it would lose both).
  Scene s = slab(120, 0.0f, 1.2f, 20);
  for (std::size_t p = 0; p < s.size(); ++p)
    if (s.xyz[p].z() > 0.749f && s.xyz[p].y() > 0.002f && s.xyz[p].x() > 0.6f)
      s.rgb[p] = Rgb{80, 110, 140};
  const Segmentation seg = segment_deterministically(s, SegmentationParams::fused_scene());
  check_coverage(s, seg);
  const std::int32_t left = majority_segment(s, seg, [](const Eigen::Vector3f& x) {
    return x.z() > 0.745f && x.y() > 0.2f && x.x() < 0.5f;
  });
  const std::int32_t right = majority_segment(s, seg, [](const Eigen::Vector3f& x) {
    return x.z() > 0.745f && x.y() > 0.2f && x.x() > 0.7f;
  });
  const std::int32_t front = majority_segment(
      s, seg, [](const Eigen::Vector3f& x) { return x.y() < 0.002f && x.z() < 0.7f; });
  ASSERT_NE(left, right);
  ASSERT_NE(left, front);
  ASSERT_NE(right, front);
  EXPECT_GT(front_share_in(s, seg, front, 0.72f, 0.735f), 0.9);
}

TEST(VoxelSlabEdge, NotUnderATopInFrontOfIt) {
  // A wall (x = 0, z in [0.3, 1.2]) with a table top against it (z = 0.75, x in [0.01, 0.6]):
  // the wall goes on below the top, but the top lies in front of the wall, not behind it, so
  // the wall just below the top is no edge of the top.
  Scene s;
  s.sensor_origin = Eigen::Vector3d(1.6, 0.6, 1.5);
  std::uint64_t k = 0;
  for (int j = 0; j < 240; ++j) {
    const float y = 0.0025f + 0.005f * static_cast<float>(j);
    for (int i = 0; i < 180; ++i, ++k)
      s.xyz.emplace_back(index_noise(k, 0.001f), y, 0.3025f + 0.005f * static_cast<float>(i));
    for (int i = 0; i < 118; ++i, ++k)
      s.xyz.emplace_back(0.0125f + 0.005f * static_cast<float>(i), y,
                         0.75f + index_noise(k, 0.001f));
  }
  s.rgb.assign(s.size(), Rgb{150, 150, 150});
  SegmentationParams prm = SegmentationParams::fused_scene();
  const Segmentation seg = segment_scene(s, prm);
  check_coverage(s, seg);
  auto wall_below = [](const Eigen::Vector3f& x) {
    return x.x() < 0.002f && x.z() >= 0.72f && x.z() < 0.735f;
  };
  const auto wall = majority_segment(
      s, seg, [](const Eigen::Vector3f& x) { return x.x() < 0.002f && x.z() < 0.6f; });
  const auto top = majority_segment(
      s, seg, [](const Eigen::Vector3f& x) { return x.z() > 0.745f && x.x() > 0.2f; });
  ASSERT_NE(wall, top);
  int in = 0, total = 0;
  for (std::size_t p = 0; p < s.size(); ++p)
    if (wall_below(s.xyz[p])) {
      ++total;
      in += seg.segment[p] == wall ? 1 : 0;
    }
  EXPECT_GT(static_cast<double>(in) / total, 0.9);
}

TEST(VoxelSlabEdge, NotForATopWithFewerThanAThirdOfItsClaimsPoints) {
  // A 12 cm deep top (z = 0.75) sampled once per 1.5 cm voxel (640 points, blue so that the
  // leftover merge keeps it apart) over a front sampled every 2.5 mm (76,800 points): the front's
  // band under the crease holds thousands of points, more than three times the top's, so the top
  // takes none (a cluttered or sparsely seen top is not trusted with more than 3 times itself).
  // With the top sampled every 5 mm (5,760 points) the band joins it.
  auto scene = [](float top_step) {
    Scene s;
    s.sensor_origin = Eigen::Vector3d(0.6, -1.6, 1.8);
    std::uint64_t k = 0;
    const int nx = static_cast<int>(std::lround(1.2f / top_step));
    const int ny = static_cast<int>(std::lround(0.12f / top_step));
    for (int i = 0; i < nx; ++i)
      for (int j = 0; j < ny; ++j, ++k) {
        s.xyz.emplace_back(0.5f * top_step + top_step * static_cast<float>(i),
                           0.5f * top_step + top_step * static_cast<float>(j),
                           0.75f + index_noise(k, 0.001f));
        s.rgb.push_back(Rgb{60, 60, 160});
      }
    for (int i = 0; i < 480; ++i)
      for (int j = 0; j < 160; ++j, ++k) {
        s.xyz.emplace_back(0.00125f + 0.0025f * static_cast<float>(i), index_noise(k, 0.001f),
                           0.74875f - 0.0025f * static_cast<float>(j));
        s.rgb.push_back(Rgb{140, 110, 80});
      }
    return s;
  };
  const auto top_of = [](const Eigen::Vector3f& x) { return x.z() > 0.745f && x.y() > 0.05f; };
  for (const float step : {0.015f, 0.005f}) {
    const Scene s = scene(step);
    SegmentationParams prm = SegmentationParams::fused_scene();
    // At the classic minimum segment size: under the cap (the default) these small scenes can
    // keep pieces of 100-300 points as segments of their own (docs/segmentation.md, step 4b).
    prm.voxel_min_segment_size_under_cap = 0;
    const Segmentation seg = segment_scene(s, prm);
    check_coverage(s, seg);
    const std::int32_t top = majority_segment(s, seg, top_of);
    const std::int32_t front = majority_segment(s, seg, front_middle);
    ASSERT_NE(top, front) << step;
    if (step > 0.01f) {
      EXPECT_LT(seg.segment_size[static_cast<std::size_t>(top)], 1000) << "the sparse top";
      EXPECT_GT(front_share_in(s, seg, front, 0.725f, 0.745f), 0.9) << "kept by the front";
    } else {
      EXPECT_GT(front_share_in(s, seg, top, 0.725f, 0.745f), 0.9) << "joins the dense top";
    }
  }
}

TEST(VoxelSlabEdge, BadParameters) {
  expect_rejected(slab(), &SegmentationParams::voxel_slab_edge, {-0.01, 0.2});
  for (const Eigen::Vector3d& up :
       {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, std::nan(""), 1),
        Eigen::Vector3d(0, 0, std::numeric_limits<double>::infinity())}) {
    SegmentationParams prm = SegmentationParams::fused_scene();
    prm.up = up;
    EXPECT_THROW(segment_scene(slab(), prm), InvalidArgument);
  }
}

// Stepped bands (SegmentationParams::voxel_slab_band, session 13), on testing::sofa_front: a
// sofa-like front under a seat whose top band stands proud under the seat only.
using testing::sofa_front;

bool seat_middle(const Eigen::Vector3f& x) {
  return x.z() > 0.445f && x.y() > 0.2f && x.x() > 0.4f && x.x() < 0.8f;
}
bool frame_middle(const Eigen::Vector3f& x) {
  return x.y() > -0.004f && x.y() < 0.004f && x.z() > 0.1f && x.z() < 0.3f && x.x() > 0.4f &&
         x.x() < 0.8f;
}

/// The share of the front's points (y < 0.004) with x in [x0, x1) and z in [z0, z1) in segment id.
double front_box_share(const Scene& s, const Segmentation& seg, std::int32_t id, float x0, float x1,
                       float z0, float z1) {
  int in = 0, total = 0;
  for (std::size_t p = 0; p < s.size(); ++p) {
    const Eigen::Vector3f& x = s.xyz[p];
    if (x.y() < 0.004f && x.z() < 0.4485f && x.x() >= x0 && x.x() < x1 && x.z() >= z0 &&
        x.z() < z1) {
      ++total;
      in += seg.segment[p] == id ? 1 : 0;
    }
  }
  return total > 0 ? static_cast<double>(in) / total : 0.0;
}

/// A sofa_front scene segmented with the defaults (deterministically: 1 and 2 threads) and with
/// the stepped bands off (voxel_slab_band = 0), and in each the segments holding most of the seat's
/// and the frame's middles.
struct BandOnOff {
  Segmentation on, off;
  std::int32_t seat = kNone, front = kNone, seat_off = kNone, front_off = kNone;
};
BandOnOff band_on_and_off(const Scene& s) {
  BandOnOff r;
  SegmentationParams prm = SegmentationParams::fused_scene();
  // At the classic minimum segment size: under the cap (the default) these small scenes can keep
  // pieces of 100-300 points as segments of their own (docs/segmentation.md, step 4b).
  prm.voxel_min_segment_size_under_cap = 0;
  r.on = segment_deterministically(s, prm);
  check_coverage(s, r.on);
  prm.voxel_slab_band = 0.0;
  r.off = segment_scene(s, prm);
  r.seat = majority_segment(s, r.on, seat_middle);
  r.front = majority_segment(s, r.on, frame_middle);
  r.seat_off = majority_segment(s, r.off, seat_middle);
  r.front_off = majority_segment(s, r.off, frame_middle);
  return r;
}

TEST(VoxelSlabBand, ProudBandUnderASeatJoinsItDownToItsStep) {
  EXPECT_EQ(SegmentationParams::fused_scene().voxel_slab_band, 0.15);  // on by default (session 13)
  const Scene s = sofa_front(0.01f, 0.09f);
  const BandOnOff r = band_on_and_off(s);
  ASSERT_NE(r.seat, r.front);
  ASSERT_NE(r.seat_off, r.front_off);
  // The band (9 cm, under the seat) joins the seat, down to its step at z = 0.36.
  EXPECT_GT(front_box_share(s, r.on, r.seat, 0.35f, 0.85f, 0.37f, 0.45f), 0.9);
  // The frame below the step stays whole, and so does the flush front beside the seat.
  EXPECT_GT(front_box_share(s, r.on, r.front, 0.35f, 0.85f, 0.06f, 0.35f), 0.98);
  EXPECT_GT(front_box_share(s, r.on, r.front, 0.0f, 0.25f, 0.37f, 0.44f), 0.9);
  EXPECT_GT(front_box_share(s, r.on, r.front, 0.95f, 1.2f, 0.37f, 0.44f), 0.9);
  // Off, only the plain edge (voxel_slab_edge, 3 cm) joins the seat.
  EXPECT_GT(front_box_share(s, r.off, r.front_off, 0.35f, 0.85f, 0.37f, 0.41f), 0.9);
}

TEST(VoxelSlabBand, AlsoWhenTheBandIsMoreThanAQuarterOfTheFront) {
  // The seat over the whole width and a front 25 cm tall whose top 10 cm stand proud: the band
  // is 40% of the front, which the plain edge's quarter rule would keep in the front, but the
  // front goes on below the step, so it is no narrow face.
  const Scene s = sofa_front(0.01f, 0.10f, -1.0f, 2.0f, 50);
  const Segmentation seg = segment_scene(s, SegmentationParams::fused_scene());
  check_coverage(s, seg);
  const std::int32_t seat = majority_segment(s, seg, seat_middle);
  const std::int32_t front = majority_segment(s, seg, [](const Eigen::Vector3f& x) {
    return x.y() > -0.004f && x.y() < 0.004f && x.z() > 0.25f && x.z() < 0.32f;
  });
  ASSERT_NE(seat, front);
  EXPECT_GT(front_box_share(s, seg, seat, 0.05f, 1.15f, 0.36f, 0.45f), 0.9);
  EXPECT_GT(front_box_share(s, seg, front, 0.05f, 1.15f, 0.21f, 0.34f), 0.98);
}

TEST(VoxelSlabBand, NothingMoreUnderAFlushFront) {
  // A flush front (no step): every point keeps the segment it has with the option off.
  const BandOnOff r = band_on_and_off(sofa_front(0.0f, 0.09f));
  EXPECT_EQ(r.on.segment, r.off.segment);
  EXPECT_NE(r.seat, r.front);
}

TEST(VoxelSlabBand, NotUnderTheMinimumStep) {
  // A band only 2 mm proud is no stepped band: every point keeps its segment of the option off,
  // and the band's lower part stays with the front.
  const Scene s = sofa_front(0.002f, 0.09f);
  const BandOnOff r = band_on_and_off(s);
  EXPECT_EQ(r.on.segment, r.off.segment);
  EXPECT_GT(front_box_share(s, r.on, r.front, 0.35f, 0.85f, 0.36f, 0.415f), 0.9);
  // A band 12 cm tall joins the seat down to its step at the default depth (0.15 m).
  const Scene deep = sofa_front(0.01f, 0.12f);
  const Segmentation seg = segment_scene(deep, SegmentationParams::fused_scene());
  const std::int32_t seat = majority_segment(deep, seg, seat_middle);
  EXPECT_GT(front_box_share(deep, seg, seat, 0.35f, 0.85f, 0.34f, 0.45f), 0.9);
}

TEST(VoxelSlabBand, ABandJustTallerThanThePlainEdgeJoinsWhole) {
  // A band 1 cm proud and 4 cm tall (a desk top's edge over its drawers is 2.5-4.5 cm in sim/):
  // its step lies less than a voxel below the plain edge's 3 cm. Since session 17 such a step
  // counts and the band joins the seat down to its step; the plain edge alone (voxel_slab_band = 0)
  // leaves the band's lowest centimetre with the front. (Until session 16 a step had to lie a voxel
  // deeper than the plain edge, and this band was left to it.)
  const Scene s = sofa_front(0.01f, 0.04f);
  const BandOnOff r = band_on_and_off(s);
  ASSERT_NE(r.seat, r.front);
  ASSERT_NE(r.seat_off, r.front_off);
  EXPECT_GT(front_box_share(s, r.on, r.seat, 0.35f, 0.85f, 0.41f, 0.42f), 0.9);
  // (All of it up to the crease's own voxels: the top 1.5 cm, along the crease, are partly a small
  // segment of their own.)
  EXPECT_GT(front_box_share(s, r.on, r.seat, 0.35f, 0.85f, 0.41f, 0.435f), 0.9);
  EXPECT_GT(front_box_share(s, r.on, r.front, 0.35f, 0.85f, 0.06f, 0.40f), 0.98);
  EXPECT_GT(front_box_share(s, r.off, r.front_off, 0.35f, 0.85f, 0.41f, 0.42f), 0.9);
}

TEST(VoxelSlabBand, BadParameter) {
  expect_rejected(slab(), &SegmentationParams::voxel_slab_band, {-0.01, 0.5});
  expect_rejected(slab(), &SegmentationParams::voxel_slab_band_outlier,
                  {-0.01, std::numeric_limits<double>::infinity()});
}

// ---- the colour split (SegmentationParams::voxel_colour_split, session 14) ---------------------

const Eigen::Vector3f kGrey(120, 120, 120), kLightGrey(138, 138, 138);  // 31 apart

/// The parameters of the colour split's tests: the merges' colour jump test (session 23) off, so
/// that the merge pass joins the two greys of a sharp edge, as it did when the split was made and
/// still does for segments below that test's size.
SegmentationParams colour_split_params() {
  SegmentationParams prm = SegmentationParams::fused_scene();
  prm.voxel_merge_colour_jump = 0.0;
  return prm;
}

/// The segmentation of `s` with the colour split at `split` and its chroma test at `chroma` (0:
/// off), checked for coverage.
Segmentation colour_split(const Scene& s, double split,
                          double chroma = SegmentationParams{}.voxel_colour_split_chroma) {
  SegmentationParams prm = colour_split_params();
  prm.voxel_colour_split = split;
  prm.voxel_colour_split_chroma = chroma;
  Segmentation seg = segment_scene(s, prm);
  check_coverage(s, seg);
  return seg;
}

/// A two-tone floor with a sharp edge at y = 0.36: one segment in `off`, two in `on`, cut within
/// a voxel of the edge.
void expect_cut_at_the_edge(const Scene& s, const Segmentation& off, const Segmentation& on) {
  ASSERT_EQ(off.num_segments, 1);
  ASSERT_EQ(on.num_segments, 2);
  ASSERT_NE(on.segment[0], on.segment[s.size() - 1]);
  EXPECT_LT(off_the_cut(s, on, 0.36f), 240 * 3);
}

TEST(VoxelColourSplit, CutsTwoFlushColoursThatMeetAtASharpEdge) {
  // Two greys 31 apart meeting at a sharp edge: the growth stops there (20 per step), but the
  // merge pass joins the two (within 45, no chroma, brightness ratio 1.14): one segment. The
  // colour split cuts it again along the edge.
  const Scene s = testing::two_tone_floor(kGrey, kLightGrey, 1.0f, 0.0f);
  expect_cut_at_the_edge(s, colour_split(s, 0.0),
                         colour_split(s, SegmentationParams{}.voxel_colour_split));
  // Not when the limit is above the two colours' distance.
  EXPECT_EQ(colour_split(s, 40.0).num_segments, 1);
  // The same with the edge blended over one voxel (a row of mixed voxels, as at the edges of
  // the simulated scenes): still cut, within a voxel of the blend.
  const Scene mixed = testing::two_tone_floor(kGrey, kLightGrey, 1.0f, 0.015f);
  ASSERT_EQ(colour_split(mixed, 0.0).num_segments, 1);
  const Segmentation cut = colour_split(mixed, 16.0);
  ASSERT_EQ(cut.num_segments, 2);
  EXPECT_LT(off_the_cut(mixed, cut, 0.3675f), 240 * 6);
}

TEST(VoxelColourSplit, CutsEachSideOnceMore) {
  // Three greys with sharp edges: 150 where x < 0.6, 120 and 135 in the two quarters beyond it
  // (y below and above 0.6). The merge pass joins them into one segment (the first and the union
  // of the other two are 39 apart, within 45). The first cut takes the 150 half off, the second
  // level cuts the rest in two, and a hard cap of 1 leaves all three: the quarter that the second
  // cut gives a new rank inherits the first cut's pair, which keeps it from the half it touches.
  Scene s = testing::two_tone_floor({120, 120, 120}, {120, 120, 120}, 1.0f, 0.0f);
  for (std::size_t p = 0; p < s.size(); ++p) {
    const Eigen::Vector3f& q = s.xyz[p];
    const std::uint8_t g = q.x() < 0.6f ? 150 : (q.y() < 0.6f ? 120 : 135);
    s.rgb[p] = Rgb{g, g, g};
  }
  ASSERT_EQ(colour_split(s, 0.0).num_segments, 1);
  const Segmentation cut = colour_split(s, 16.0);
  ASSERT_EQ(cut.num_segments, 3);
  SegmentationParams prm = colour_split_params();
  prm.voxel_max_segments = 1;
  prm.voxel_max_segments_risk = std::numeric_limits<double>::infinity();
  EXPECT_EQ(segment_scene(s, prm).segment, cut.segment);
}

TEST(VoxelColourSplit, NoEffectWithoutColour) {
  Scene s = testing::two_tone_floor(kGrey, kLightGrey, 1.0f, 0.0f);
  s.rgb.clear();
  EXPECT_EQ(colour_split(s, 16.0).segment, colour_split(s, 0.0).segment);
}

TEST(VoxelColourSplit, LeavesShadingAndBlurredEdgesWhole) {
  // One grey whose shading rises by 30% across the floor: two-means finds two halves 31 apart
  // whose scatter passes the separation test (a uniform spread: 3.5 times), but neighbouring
  // voxels differ by under 1: no edge, no cut.
  EXPECT_EQ(colour_split(testing::two_tone_floor(kGrey, kGrey, 1.3f), 16.0).num_segments, 1);
  // The two greys blended over 9 cm (six voxels): the growth joins them through the blend and
  // the jump across any border is about a sixth of the distance.
  EXPECT_EQ(colour_split(testing::two_tone_floor(kGrey, kLightGrey), 16.0).num_segments, 1);
}

TEST(VoxelColourSplit, NoSideBelowTheMinimumSizeStays) {
  // A patch of 20 x 20 points (400) of the light grey, flush in the grey floor: the growth leaves
  // it as a small segment, which the floor absorbs. The colour split cuts it out again, unless
  // voxel_min_segment_size is above its size: then the labels are those without the split.
  Scene s = testing::two_tone_floor(kGrey, kGrey);
  std::size_t inside = 0;
  for (std::size_t p = 0; p < s.size(); ++p) {
    const Eigen::Vector3f& q = s.xyz[p];
    if (q.x() > 0.6f && q.x() < 0.7f && q.y() > 0.6f && q.y() < 0.7f) {
      s.rgb[p] = Rgb{138, 138, 138};
      inside = p;
    }
  }
  SegmentationParams prm = colour_split_params();
  prm.voxel_min_segment_size_under_cap = 0;  // the minimum sizes below are the only ones
  auto run = [&](double split, int min_size) {
    prm.voxel_colour_split = split;
    prm.voxel_min_segment_size = min_size;
    return segment_scene(s, prm);
  };
  ASSERT_EQ(run(0.0, 300).num_segments, 1);
  const Segmentation cut = run(16.0, 300);
  ASSERT_EQ(cut.num_segments, 2);
  EXPECT_NE(cut.segment[inside], cut.segment[0]);
  // Without the border points, whose emptied segments (below voxel_min_segment_size) give their
  // points away, only the split's own size rule can keep the patch in the floor.
  prm.voxel_border_points = false;
  EXPECT_EQ(run(16.0, 500).segment, run(0.0, 500).segment);
}

TEST(VoxelColourSplit, TheSegmentCapDoesNotJoinTheSidesAgain) {
  const Scene s = testing::two_tone_floor(kGrey, kLightGrey, 1.0f, 0.0f);
  SegmentationParams prm = colour_split_params();
  prm.voxel_max_segments = 1;
  prm.voxel_max_segments_risk = std::numeric_limits<double>::infinity();  // a hard cap
  EXPECT_EQ(segment_scene(s, prm).num_segments, 2);
}

TEST(VoxelColourSplit, BadParameter) {
  expect_rejected(testing::two_tone_floor(kGrey, kLightGrey, 1.0f, 0.0f),
                  &SegmentationParams::voxel_colour_split,
                  {-1.0, std::numeric_limits<double>::infinity()});
  expect_rejected(testing::two_tone_floor(kGrey, kLightGrey, 1.0f, 0.0f),
                  &SegmentationParams::voxel_colour_split_chroma,
                  {-1.0, std::numeric_limits<double>::infinity()});
}

// ---- the colour split in chroma (voxel_colour_split_chroma, session 15) ------------------------

// A neutral grey and a cream of about the same brightness: 9.3 apart in RGB (below the RGB test's
// 16), 7.1 apart in chroma (scaled to a mid grey: (c - b) * 138 / (b + 10)), like office 9's
// board on its wall.
const Eigen::Vector3f kBoardGrey(171, 171, 171), kCream(177, 172, 164);

TEST(VoxelColourSplitChroma, CutsTwoHuesOfOneBrightnessAtASharpEdge) {
  // The growth joins the two (9.3 per step, below its 20): one segment, which the RGB test leaves
  // whole. The chroma test cuts it along the edge.
  const Scene s = testing::two_tone_floor(kBoardGrey, kCream, 1.0f, 0.0f);
  expect_cut_at_the_edge(s, colour_split(s, 16.0, 0.0),
                         colour_split(s, 16.0, SegmentationParams{}.voxel_colour_split_chroma));
  // Not above the two hues' distance, and not when the colour split is off.
  EXPECT_EQ(colour_split(s, 16.0, 8.0).num_segments, 1);
  EXPECT_EQ(colour_split(s, 0.0, 5.0).num_segments, 1);
}

TEST(VoxelColourSplitChroma, LeavesOneHueInLightAndShadeWhole) {
  // The cream shaded by 30% across the floor: 89 apart in RGB from end to end, but its scaled
  // chroma changes by 1.3% (k (b + 10) / (k b + 10) at k = 1.3). Neither test cuts it, nor an edge
  // between the cream and its own shade 5% darker, (168, 163, 156): 15.0 apart in RGB, below the
  // RGB test's 16, and 0.35 in chroma. An RGB test at 5 would cut that edge.
  EXPECT_EQ(colour_split(testing::two_tone_floor(kCream, kCream, 1.3f), 16.0, 5.0).num_segments, 1);
  const Scene shade = testing::two_tone_floor(kCream, 0.95f * kCream, 1.0f, 0.0f);
  EXPECT_EQ(colour_split(shade, 16.0, 5.0).num_segments, 1);
  EXPECT_EQ(colour_split(shade, 5.0, 0.0).num_segments, 2);
}

}  // namespace
}  // namespace scenelab
