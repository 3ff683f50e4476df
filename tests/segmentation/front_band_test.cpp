// Tests of the front bands (SegmentationParams::voxel_front_band, session 24): the top few
// centimetres of a vertical face that stand proud of the rest, with no top in the cloud to claim
// them (a table top's front edge over its drawers seen from a camera hardly above the table),
// become a segment of their own.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "check_coverage.hpp"
#include "scenelab/core/error.hpp"
#include "scenelab/segmentation/segmentation.hpp"
#include "synthetic_scene.hpp"

namespace scenelab {
namespace {

const double kDefault = SegmentationParams{}.voxel_front_band;

/// The segmentation of `s` with the front bands at `band` metres (0: off), checked for coverage.
Segmentation fronted(const Scene& s, double band) {
  return testing::segment_with(s, &SegmentationParams::voxel_front_band, band);
}

/// The share of the points with z in [z0, z1) that lie in segment `label`.
double share_in(const Scene& s, const Segmentation& seg, std::int32_t label, float z0, float z1) {
  int in = 0, total = 0;
  for (std::size_t p = 0; p < s.size(); ++p)
    if (s.xyz[p].z() >= z0 && s.xyz[p].z() < z1) {
      ++total;
      in += seg.segment[p] == label;
    }
  return total > 0 ? static_cast<double>(in) / total : 0.0;
}

/// The point nearest the front's middle at height z.
std::size_t at_height(const Scene& s, float z) {
  std::size_t best = 0;
  for (std::size_t p = 1; p < s.size(); ++p)
    if ((s.xyz[p] - Eigen::Vector3f(0.6f, 0.0f, z)).norm() <
        (s.xyz[best] - Eigen::Vector3f(0.6f, 0.0f, z)).norm())
      best = p;
  return best;
}

TEST(VoxelFrontBand, AProudEdgeWithoutATopBecomesItsOwnSegment) {
  EXPECT_EQ(kDefault, 0.075);  // on by default (session 24)
  // The top 4 cm of a 40 cm front stand 6 mm proud.
  const Scene s = testing::table_front(0.006f, 0.04f);
  const Segmentation off = fronted(s, 0.0);
  const std::int32_t face = off.segment[at_height(s, 0.2f)];
  EXPECT_GT(share_in(s, off, face, 0.05f, 0.45f), 0.95) << "off: the front is one segment";
  const Segmentation on = fronted(s, kDefault);
  const std::int32_t lower = on.segment[at_height(s, 0.2f)];
  const std::int32_t edge = on.segment[at_height(s, 0.43f)];
  ASSERT_NE(lower, edge);
  EXPECT_GT(share_in(s, on, edge, 0.42f, 0.45f), 0.9);
  EXPECT_LT(share_in(s, on, edge, 0.05f, 0.40f), 0.01);
  EXPECT_GT(share_in(s, on, lower, 0.05f, 0.40f), 0.95);
}

TEST(VoxelFrontBand, AFlushFrontStaysWhole) {
  const Scene s = testing::table_front(0.0f, 0.04f);
  EXPECT_EQ(fronted(s, kDefault).segment, fronted(s, 0.0).segment);
}

TEST(VoxelFrontBand, NotBelowTheDepth) {
  // The proud band is 12 cm tall: deeper than the 7.5 cm looked at (the best step found at the
  // deepest height tried, 7.5 cm, is taken for a deeper one).
  const Scene s = testing::table_front(0.006f, 0.12f);
  EXPECT_EQ(fronted(s, kDefault).segment, fronted(s, 0.0).segment);
}

TEST(VoxelFrontBand, BadParameter) {
  const Scene s = testing::table_front(0.006f, 0.04f);
  for (double v : {-0.01, 0.5, std::numeric_limits<double>::quiet_NaN()}) {
    SegmentationParams prm = SegmentationParams::fused_scene();
    prm.voxel_front_band = v;
    EXPECT_THROW(segment_scene(s, prm), InvalidArgument) << v;
  }
}

}  // namespace
}  // namespace scenelab
