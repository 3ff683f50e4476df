// Tests of the leg strips (SegmentationParams::voxel_leg_strip_drop and voxel_leg_strip_recess,
// session 25): the front edges of a table's leg panels, joined by the growth with the drawer front
// between them, are cut off at the front's two ends, when they reach lower than it or else when
// they stand back from it.
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>

#include "check_coverage.hpp"
#include "scenelab/core/error.hpp"
#include "scenelab/segmentation/segmentation.hpp"
#include "synthetic_scene.hpp"

namespace scenelab {
namespace {

const double kDrop = SegmentationParams{}.voxel_leg_strip_drop;
const double kRecess = SegmentationParams{}.voxel_leg_strip_recess;

Segmentation legs(const Scene& s, double drop, double recess) {
  SegmentationParams prm = SegmentationParams::fused_scene();
  prm.voxel_leg_strip_drop = drop;
  prm.voxel_leg_strip_recess = recess;
  return segment_scene(s, prm);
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
  EXPECT_EQ(kDrop, 0.04);  // on by default (session 25)
  // The legs go on 20 cm below the front; the recess rule off, so the drop rule alone acts.
  const Scene s = testing::legged_front(0.1f);
  const Mixed off = mixed(s, legs(s, 0.0, 0.0));
  EXPECT_GT(off.legs_in_front, 1000) << "off: the growth joins the legs' edges with the front";
  const Mixed on = mixed(s, legs(s, kDrop, 0.0));
  EXPECT_LT(on.legs_in_front, off.legs_in_front / 10);
  EXPECT_EQ(on.front_elsewhere, 0);
}

TEST(VoxelLegStrip, TheDropRuleNotWhenTheLegsEndWithTheFront) {
  const Scene s = testing::legged_front(0.3f);
  EXPECT_EQ(legs(s, kDrop, 0.0).segment, legs(s, 0.0, 0.0).segment);
}

TEST(VoxelLegStrip, LegEdgesStandingBackAreCutOffWhenTheyEndWithTheFront) {
  EXPECT_EQ(kRecess, 0.075);                    // on by default (session 25)
  const Scene s = testing::legged_front(0.3f);  // 960 points on the legs' edges
  const Mixed off = mixed(s, legs(s, kDrop, 0.0));
  EXPECT_GT(off.legs_in_front, 900) << "off: the growth joins the legs' edges with the front";
  const Mixed on = mixed(s, legs(s, kDrop, kRecess));
  EXPECT_LT(on.legs_in_front, off.legs_in_front / 10);
  EXPECT_EQ(on.front_elsewhere, 0);
}

TEST(VoxelLegStrip, NotWhenTheEndsAreWiderThan8Centimetres) {
  // 12 cm wide "legs" going on 20 cm below the front and standing 5 mm back: a face of another
  // shape, not a leg's edge. The drop rule's run is too wide and the recess rule's step lies
  // beyond its 7.5 cm (or the columns within it, beyond 8 cm).
  const Scene s = testing::legged_front(0.1f, 0.005f, 0.12f);
  EXPECT_EQ(legs(s, kDrop, kRecess).segment, legs(s, 0.0, 0.0).segment);
}

TEST(VoxelLegStrip, NothingAtTheEndsOfAFlushFace) {
  // The legs' edges and the body flush with the front: one plain face, no end cut.
  const Scene s = testing::legged_front(0.3f, 0.0f);
  EXPECT_EQ(legs(s, kDrop, kRecess).segment, legs(s, 0.0, 0.0).segment);
}

TEST(VoxelLegStrip, BadParameter) {
  const Scene s = testing::legged_front(0.1f);
  for (double v : {-0.01, 1.0, std::numeric_limits<double>::quiet_NaN()}) {
    SegmentationParams prm = SegmentationParams::fused_scene();
    prm.voxel_leg_strip_drop = v;
    EXPECT_THROW(segment_scene(s, prm), InvalidArgument) << v;
  }
  for (double v : {-0.01, 0.5, std::numeric_limits<double>::quiet_NaN()}) {
    SegmentationParams prm = SegmentationParams::fused_scene();
    prm.voxel_leg_strip_recess = v;
    EXPECT_THROW(segment_scene(s, prm), InvalidArgument) << v;
  }
}

}  // namespace
}  // namespace scenelab
