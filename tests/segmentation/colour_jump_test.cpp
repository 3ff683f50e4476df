// Tests of the merge passes' colour jump test (SegmentationParams::voxel_merge_colour_jump,
// session 23): two large segments whose colours step across their border (a board on a wall) are
// not merged; one surface whose colour drifts with the light is.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "check_coverage.hpp"
#include "scenelab/core/error.hpp"
#include "scenelab/segmentation/segmentation.hpp"
#include "synthetic_scene.hpp"

namespace scenelab {
namespace {

const Eigen::Vector3f kGrey(120, 120, 120), kLightGrey(138, 138, 138);  // 31 apart
const double kDefault = SegmentationParams{}.voxel_merge_colour_jump;

/// The segmentation of `s` with the colour jump test at `jump` (0: off) and the colour split off
/// (it would cut most of these floors again after the merges), checked for coverage.
Segmentation merged(const Scene& s, double jump, double merge_angle = 10.0) {
  SegmentationParams prm = SegmentationParams::fused_scene();
  prm.voxel_merge_colour_jump = jump;
  prm.voxel_colour_split = 0.0;
  prm.voxel_merge_angle_deg = merge_angle;
  Segmentation seg = segment_scene(s, prm);
  testing::check_coverage(s, seg);
  return seg;
}

/// testing::two_tone_floor(kGrey, kGrey) with a light grey square [lo, hi)^2 (sharp edges).
Scene floor_with_square(float lo, float hi) {
  Scene s = testing::two_tone_floor(kGrey, kGrey, 1.0f, 0.0f);
  for (std::size_t p = 0; p < s.size(); ++p) {
    const Eigen::Vector3f& q = s.xyz[p];
    if (q.x() >= lo && q.x() < hi && q.y() >= lo && q.y() < hi) s.rgb[p] = Rgb{138, 138, 138};
  }
  return s;
}

TEST(VoxelMergeColourJump, KeepsTwoColoursApartAtASharpEdge) {
  // Two greys 31 apart meeting at a sharp edge: the growth stops there (20 per step), and the
  // merge pass joins the two (within 45, no chroma, brightness ratio 1.14) unless the jump test
  // sees the edge: every pair across it steps by the whole distance.
  const Scene s = testing::two_tone_floor(kGrey, kLightGrey, 1.0f, 0.0f);
  ASSERT_EQ(merged(s, 0.0).num_segments, 1);
  const Segmentation kept = merged(s, kDefault);
  ASSERT_EQ(kept.num_segments, 2);
  EXPECT_LT(testing::off_the_cut(s, kept, 0.36f), 240 * 3);
  // The same with the edge blended over one voxel (a row of mixed voxels, as at the edges of the
  // simulated boards): the pairs across the border step by about half the distance.
  const Scene mixed = testing::two_tone_floor(kGrey, kLightGrey, 1.0f, 0.015f);
  ASSERT_EQ(merged(mixed, 0.0).num_segments, 1);
  const Segmentation kept_mixed = merged(mixed, kDefault);
  ASSERT_EQ(kept_mixed.num_segments, 2);
  EXPECT_LT(testing::off_the_cut(mixed, kept_mixed, 0.3675f), 240 * 6);
  // A share above what the pairs step by lets the merge through.
  EXPECT_EQ(merged(s, 1.1).num_segments, 1);
}

TEST(VoxelMergeColourJump, LeavesShadingWhole) {
  // One grey shaded from 120 to 168 across the floor: the growth parts it where the colour has
  // drifted from the region's mean (without the merge pass it is two segments), and the merge
  // pass joins the parts again, with the jump test too: neighbours across the border are alike.
  const Scene s = testing::two_tone_floor(kGrey, kGrey, 1.4f);
  ASSERT_GT(merged(s, kDefault, 0.0).num_segments, 1);
  EXPECT_EQ(merged(s, kDefault).num_segments, 1);
}

TEST(VoxelMergeColourJump, NotBetweenSmallSegments) {
  // A light square flush in the floor: one of 39 cm (26 x 26 = 676 voxels) is kept apart, one of
  // 30 cm (400 voxels, below the test's 500) is merged as without the test.
  ASSERT_EQ(merged(floor_with_square(0.3f, 0.69f), 0.0).num_segments, 1);
  EXPECT_EQ(merged(floor_with_square(0.3f, 0.69f), kDefault).num_segments, 2);
  ASSERT_EQ(merged(floor_with_square(0.3f, 0.6f), 0.0).num_segments, 1);
  EXPECT_EQ(merged(floor_with_square(0.3f, 0.6f), kDefault).num_segments, 1);
}

TEST(VoxelMergeColourJump, NoEffectWithoutColour) {
  Scene s = testing::two_tone_floor(kGrey, kLightGrey, 1.0f, 0.0f);
  s.rgb.clear();
  EXPECT_EQ(merged(s, kDefault).segment, merged(s, 0.0).segment);
}

TEST(VoxelMergeColourJump, BadParameter) {
  const Scene s = testing::two_tone_floor(kGrey, kLightGrey, 1.0f, 0.0f);
  for (double v : {-0.1, std::numeric_limits<double>::infinity(), std::nan("")}) {
    SegmentationParams prm = SegmentationParams::fused_scene();
    prm.voxel_merge_colour_jump = v;
    EXPECT_THROW(segment_scene(s, prm), InvalidArgument) << v;
  }
}

}  // namespace
}  // namespace scenelab
