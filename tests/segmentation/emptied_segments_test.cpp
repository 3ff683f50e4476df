// The voxel method's emptied segments (src/segmentation/emptied_segments.hpp): a segment that the
// border points left below the minimum size, and smaller than its voxels, gives its remaining
// points to the segment that took most of its points.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "../../src/segmentation/emptied_segments.hpp"

namespace scenelab {
namespace {

using detail::absorb_emptied_segments;

TEST(EmptiedSegments, RemnantGoesToTheSegmentThatTookMostOfIt) {
  // Segment 1 had four points; the moves gave two to 0 and one to 2, one stays.
  const std::vector<std::int32_t> whole{0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, -1};
  std::vector<std::int32_t> rank{0, 0, 0, 0, 0, 0, 2, 1, 2, 2, 2, 2, -1};
  EXPECT_EQ(absorb_emptied_segments(whole, 3, 3, rank), 1);
  EXPECT_EQ(rank, (std::vector<std::int32_t>{0, 0, 0, 0, 0, 0, 2, 0, 2, 2, 2, 2, -1}));
  // At a minimum size of 1 the remnant is a segment.
  std::vector<std::int32_t> kept{0, 0, 0, 0, 0, 0, 2, 1, 2, 2, 2, 2, -1};
  EXPECT_EQ(absorb_emptied_segments(whole, 3, 1, kept), 0);
  EXPECT_EQ(kept[7], 1);
}

TEST(EmptiedSegments, SmallSegmentsThatLostNothingAndShrunkButLargeOnesStay) {
  // Segment 1 is small (2 points) but lost nothing: the small-segment policy kept it. Segment 0
  // lost a point to 2 but keeps 4, the minimum.
  const std::vector<std::int32_t> whole{0, 0, 0, 0, 0, 1, 1, 2, 2, 2, 2};
  std::vector<std::int32_t> rank{0, 0, 0, 0, 2, 1, 1, 2, 2, 2, 2};
  const std::vector<std::int32_t> expected = rank;
  EXPECT_EQ(absorb_emptied_segments(whole, 3, 4, rank), 0);
  EXPECT_EQ(rank, expected);
}

TEST(EmptiedSegments, TiesGoToTheLowerIdAndChainsToTheirEnd) {
  // Segment 3 gave one point each to 1 and 2 (a tie: 1) and keeps one; segment 1 gave two points
  // to 0 and holds two (one its own, one of 3's), below 3: both remnants go to 0.
  const std::vector<std::int32_t> whole{0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3, 3};
  std::vector<std::int32_t> rank{0, 0, 0, 0, 0, 1, 2, 2, 2, 1, 2, 3};
  EXPECT_EQ(absorb_emptied_segments(whole, 4, 3, rank), 2);
  EXPECT_EQ(rank, (std::vector<std::int32_t>{0, 0, 0, 0, 0, 0, 2, 2, 2, 0, 2, 0}));
}

TEST(EmptiedSegments, ACycleEndsInItsLowestSegment) {
  // Segments 0 and 1 each gave two points to the other and one to 2, and hold three, below 4:
  // 0 keeps what it holds and 1 goes into it.
  const std::vector<std::int32_t> whole{0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2};
  std::vector<std::int32_t> rank{1, 1, 2, 0, 0, 0, 2, 1, 2, 2, 2, 2};
  EXPECT_EQ(absorb_emptied_segments(whole, 3, 4, rank), 1);
  EXPECT_EQ(rank, (std::vector<std::int32_t>{0, 0, 2, 0, 0, 0, 2, 0, 2, 2, 2, 2}));
}

TEST(EmptiedSegments, NothingToDo) {
  std::vector<std::int32_t> none;
  EXPECT_EQ(absorb_emptied_segments(none, 0, 300, none), 0);
  const std::vector<std::int32_t> whole{0, 0, 1, -1};
  std::vector<std::int32_t> rank = whole;
  EXPECT_EQ(absorb_emptied_segments(whole, 2, 300, rank), 0);
  EXPECT_EQ(rank, whole);
}

}  // namespace
}  // namespace scenelab
