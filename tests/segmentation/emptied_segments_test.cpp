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

TEST(EmptiedSegments, SegmentsAtTheMinimumOrNotSmallerThanTheirVoxelsStay) {
  // Segment 1 is small (2 points) but lost nothing: the small-segment policy kept it. Segment 0
  // lost a point to 2 but keeps 4, the minimum.
  const std::vector<std::int32_t> whole{0, 0, 0, 0, 0, 1, 1, 2, 2, 2, 2};
  std::vector<std::int32_t> rank{0, 0, 0, 0, 2, 1, 1, 2, 2, 2, 2};
  const std::vector<std::int32_t> expected = rank;
  EXPECT_EQ(absorb_emptied_segments(whole, 3, 4, rank), 0);
  EXPECT_EQ(rank, expected);
  // Segment 1 (2 points, below 4) lost one point to 2 and gained two of 0's: it holds 3, more
  // than its voxels hold, and stays. Segment 0 (5 points) holds 3: it goes into 1.
  const std::vector<std::int32_t> whole2{0, 0, 0, 0, 0, 1, 1, 2, 2, 2, 2};
  std::vector<std::int32_t> rank2{0, 0, 0, 1, 1, 1, 2, 2, 2, 2, 2};
  EXPECT_EQ(absorb_emptied_segments(whole2, 3, 4, rank2), 1);
  EXPECT_EQ(rank2, (std::vector<std::int32_t>{1, 1, 1, 1, 1, 1, 2, 2, 2, 2, 2}));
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

/// Segments of ten points each, then three sinks of twenty. Segment s with receiver[s] >= 0 gives
/// three points to it and two to each sink, and keeps one (its last); with -1 it keeps all. So an
/// emptying segment (below the minimum of 10) holds 1 + 3 per segment that gives to it. Returns
/// the ranks after absorb_emptied_segments and the count it returns in `emptied`.
std::vector<std::int32_t> ten_point_segments(const std::vector<std::int32_t>& receiver,
                                             int* emptied) {
  std::vector<std::int32_t> whole, rank;
  const auto n = static_cast<std::int32_t>(receiver.size());
  for (std::int32_t s = 0; s < n; ++s)
    for (int k = 0; k < 10; ++k) {
      whole.push_back(s);
      const std::int32_t sink = n + (k - 3) / 2;
      rank.push_back(receiver[s] < 0 || k == 9 ? s : (k < 3 ? receiver[s] : sink));
    }
  for (std::int32_t sink = n; sink < n + 3; ++sink)
    for (int k = 0; k < 20; ++k) {
      whole.push_back(sink);
      rank.push_back(sink);
    }
  *emptied = absorb_emptied_segments(whole, n + 3, 10, rank);
  return rank;
}

/// The segment that holds each segment's last point (the one it kept) in `rank`.
std::vector<std::int32_t> kept_point_owner(const std::vector<std::int32_t>& rank, std::size_t n) {
  std::vector<std::int32_t> out;
  for (std::size_t s = 0; s < n; ++s) out.push_back(rank[10 * s + 9]);
  return out;
}

TEST(EmptiedSegments, LongerCyclesAndChainsIntoACycle) {
  int n = 0;
  // A cycle 0 -> 1 -> 2 -> 0: 0 keeps its points, 1 and 2 go into it.
  EXPECT_EQ(kept_point_owner(ten_point_segments({1, 2, 0}, &n), 3),
            (std::vector<std::int32_t>{0, 0, 0}));
  EXPECT_EQ(n, 2);
  // Segment 0 leads into the cycle 1 -> 2 -> 1: 1 keeps its points, 0 and 2 go into 1, whatever
  // the order of the ids (the same shape with the tail numbered 3).
  EXPECT_EQ(kept_point_owner(ten_point_segments({1, 2, 1}, &n), 3),
            (std::vector<std::int32_t>{1, 1, 1}));
  EXPECT_EQ(n, 2);
  EXPECT_EQ(kept_point_owner(ten_point_segments({-1, 2, 1, 1}, &n), 4),
            (std::vector<std::int32_t>{0, 1, 1, 1}));
  EXPECT_EQ(n, 2);
  // A chain 0 -> 1 -> 2 into segment 3, which gave nothing away.
  EXPECT_EQ(kept_point_owner(ten_point_segments({1, 2, 3, -1}, &n), 4),
            (std::vector<std::int32_t>{3, 3, 3, 3}));
  EXPECT_EQ(n, 3);
}

TEST(EmptiedSegments, NothingToDo) {
  const std::vector<std::int32_t> no_points;
  std::vector<std::int32_t> no_ranks;
  EXPECT_EQ(absorb_emptied_segments(no_points, 0, 300, no_ranks), 0);
  const std::vector<std::int32_t> whole{0, 0, 1, -1};
  std::vector<std::int32_t> rank = whole;
  EXPECT_EQ(absorb_emptied_segments(whole, 2, 300, rank), 0);
  EXPECT_EQ(rank, whole);
}

}  // namespace
}  // namespace scenelab
