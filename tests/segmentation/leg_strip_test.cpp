// Tests of the leg strips (SegmentationParams::voxel_leg_strip_drop, session 25): the front edges
// of a table's leg panels, joined by the growth with the drawer front between them and reaching
// lower than it, are cut off at the front's two ends.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>

#include "check_coverage.hpp"
#include "scenelab/core/error.hpp"
#include "scenelab/segmentation/segmentation.hpp"
#include "synthetic_scene.hpp"

namespace scenelab {
namespace {

const double kDefault = SegmentationParams{}.voxel_leg_strip_drop;

Segmentation legs(const Scene& s, double drop) {
  return testing::segment_with(s, &SegmentationParams::voxel_leg_strip_drop, drop);
}

/// The points of the legs' edges (x outside [0.03, 1.17]) that share a segment with the front's
/// middle, and the front's points that do not.
struct Mixed {
  int legs_in_front = 0, front_elsewhere = 0;
};
Mixed mixed(const Scene& s, const Segmentation& seg) {
  std::size_t middle = 0;
  for (std::size_t p = 0; p < s.size(); ++p)
    if ((s.xyz[p] - Eigen::Vector3f(0.6f, 0.0f, 0.5f)).norm() <
        (s.xyz[middle] - Eigen::Vector3f(0.6f, 0.0f, 0.5f)).norm())
      middle = p;
  Mixed m;
  for (std::size_t p = 0; p < s.size(); ++p) {
    const bool leg = s.xyz[p].x() < 0.03f || s.xyz[p].x() > 1.17f;
    const bool with_front = seg.segment[p] == seg.segment[middle];
    m.legs_in_front += leg && with_front;
    m.front_elsewhere += !leg && !with_front && s.xyz[p].x() > 0.06f && s.xyz[p].x() < 1.14f;
  }
  return m;
}

TEST(VoxelLegStrip, LegEdgesBelowAFrontAreCutOffAtItsEnds) {
  EXPECT_EQ(kDefault, 0.04);  // on by default (session 25)
  // The legs go on 20 cm below the front.
  const Scene s = testing::legged_front(0.1f);
  const Mixed off = mixed(s, legs(s, 0.0));
  EXPECT_GT(off.legs_in_front, 1000) << "off: the growth joins the legs' edges with the front";
  const Mixed on = mixed(s, legs(s, kDefault));
  EXPECT_LT(on.legs_in_front, off.legs_in_front / 10);
  EXPECT_EQ(on.front_elsewhere, 0);
}

TEST(VoxelLegStrip, NotWhenTheLegsEndWithTheFront) {
  const Scene s = testing::legged_front(0.3f);
  EXPECT_EQ(legs(s, kDefault).segment, legs(s, 0.0).segment);
}

TEST(VoxelLegStrip, BadParameter) {
  const Scene s = testing::legged_front(0.1f);
  for (double v : {-0.01, 1.0, std::numeric_limits<double>::quiet_NaN()}) {
    SegmentationParams prm = SegmentationParams::fused_scene();
    prm.voxel_leg_strip_drop = v;
    EXPECT_THROW(segment_scene(s, prm), InvalidArgument) << v;
  }
}

}  // namespace
}  // namespace scenelab
