// Tests of the texture cut-out (SegmentationParams::voxel_texture_split, session 22): a patch of
// fine writing on a plain surface, whose voxels' mean colours are the surface's, is cut out of the
// surface's segment; a surface written all over, a faint texture, a texture that fades in
// gradually and a patch below the minimum size stay whole.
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

bool inside(const Scene& s, std::size_t p, float lo, float hi) {
  const Eigen::Vector3f& q = s.xyz[p];
  return q.x() >= lo && q.x() < hi && q.y() >= lo && q.y() < hi;
}

Segmentation texture_split(const Scene& s, double contrast) {
  return testing::segment_with(s, &SegmentationParams::voxel_texture_split, contrast);
}

const double kDefault = SegmentationParams{}.voxel_texture_split;

TEST(VoxelTextureSplit, CutsAWrittenPatchOutOfAPlainFloor) {
  // A 24 cm square written with a deviation of 64 (9,216 points) in the middle of the floor: one
  // segment without the cut-out (every voxel's mean is 128), two with it, cut along the square's
  // edge.
  const float lo = 0.18f, hi = 0.42f;
  const Scene s = testing::written_floor(testing::written_square(64.0f, lo, hi));
  ASSERT_EQ(texture_split(s, 0.0).num_segments, 1);
  const Segmentation cut = texture_split(s, kDefault);
  ASSERT_EQ(cut.num_segments, 2);
  std::size_t centre = 0;
  for (std::size_t p = 0; p < s.size(); ++p)
    if (inside(s, p, 0.29f, 0.31f)) centre = p;
  ASSERT_NE(cut.segment[centre], cut.segment[0]);
  int wrong = 0;
  for (std::size_t p = 0; p < s.size(); ++p)
    wrong += (cut.segment[p] == cut.segment[centre]) != inside(s, p, lo, hi);
  // The square lies on the voxel grid, and every voxel has its own texture (36 points): the cut
  // follows the square's edge to the point.
  EXPECT_EQ(wrong, 0);
  // Not when the contrast asked for is above the writing's.
  EXPECT_EQ(texture_split(s, 70.0).num_segments, 1);
}

TEST(VoxelTextureSplit, LeavesAFloorWrittenAllOverWhole) {
  EXPECT_EQ(texture_split(testing::written_floor([](float, float) { return 64.0f; }), kDefault)
                .num_segments,
            1);
}

TEST(VoxelTextureSplit, LeavesAFaintTextureWhole) {
  // A deviation of 12 is below the default contrast of 25; a contrast of 10 cuts it.
  const Scene s = testing::written_floor(testing::written_square(12.0f, 0.18f, 0.42f));
  EXPECT_EQ(texture_split(s, kDefault).num_segments, 1);
  EXPECT_EQ(texture_split(s, 10.0).num_segments, 2);
}

TEST(VoxelTextureSplit, LeavesATextureThatFadesInWhole) {
  // The deviation rises from 0 to 64 across the floor: two-means finds two halves far apart, but
  // adjacent voxels differ by about 1.6: no border, no cut. (The share rule refuses it first: the
  // textured half is as large as the rest. So this does not test the jump on its own.)
  EXPECT_EQ(texture_split(testing::written_floor([](float x, float) { return 64.0f * x / 0.6f; }),
                          kDefault)
                .num_segments,
            1);
}

TEST(VoxelTextureSplit, LeavesAPatchBelowTheMinimumSizeInItsSegment) {
  // A 7.5 cm square on the voxel grid (5 x 5 voxels, 900 points): below a patch's 30 voxels and
  // 1,000 points. A 9 cm square (6 x 6 voxels, 1,296 points) is cut out.
  EXPECT_EQ(
      texture_split(testing::written_floor(testing::written_square(64.0f, 0.27f, 0.345f)), kDefault)
          .num_segments,
      1);
  EXPECT_EQ(
      texture_split(testing::written_floor(testing::written_square(64.0f, 0.27f, 0.36f)), kDefault)
          .num_segments,
      2);
}

TEST(VoxelTextureSplit, LeavesAPatchOfOverAQuarterOfItsSegmentInIt) {
  // A 39 cm square (26 x 26 voxels on the grid, 24,336 of the 57,600 points), so the plain rest
  // holds less than 3 times the patch: texture over that much of a thing is the thing's own (a
  // screen, a keyboard). The 24 cm square above is cut out.
  EXPECT_EQ(texture_split(testing::written_floor(testing::written_square(64.0f, 0.105f, 0.495f)),
                          kDefault)
                .num_segments,
            1);
}

TEST(VoxelTextureSplit, NoEffectWithoutColour) {
  Scene s = testing::written_floor(testing::written_square(64.0f, 0.18f, 0.42f));
  s.rgb.clear();
  EXPECT_EQ(texture_split(s, kDefault).segment, texture_split(s, 0.0).segment);
}

TEST(VoxelTextureSplit, BadParameter) {
  const Scene s = testing::written_floor(testing::written_square(64.0f, 0.18f, 0.42f));
  for (double v : {-1.0, std::numeric_limits<double>::infinity(), std::nan("")}) {
    SegmentationParams prm = SegmentationParams::fused_scene();
    prm.voxel_texture_split = v;
    EXPECT_THROW(segment_scene(s, prm), InvalidArgument) << v;
  }
}

}  // namespace
}  // namespace scenelab
