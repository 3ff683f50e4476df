// Test helpers shared by the segmentation tests: every valid point of the scene lies in exactly
// one segment, invalid (non-finite) points in none, and the segmentation's own counts agree (ids
// by decreasing size, none empty); the points off their side of a cut; a segmentation with one
// parameter changed, checked so.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <vector>

#include "scenelab/segmentation/segmentation.hpp"

namespace scenelab::testing {

inline void check_coverage(const Scene& s, const Segmentation& seg) {
  ASSERT_EQ(seg.segment.size(), s.size());
  std::vector<int> count(static_cast<std::size_t>(seg.num_segments), 0);
  std::size_t valid = 0;
  for (std::size_t p = 0; p < s.size(); ++p) {
    if (!s.xyz[p].allFinite()) {
      EXPECT_EQ(seg.segment[p], kNone) << "invalid point " << p;
      continue;
    }
    ++valid;
    ASSERT_GE(seg.segment[p], 0) << "valid point " << p << " has no segment";
    ASSERT_LT(seg.segment[p], seg.num_segments);
    ++count[static_cast<std::size_t>(seg.segment[p])];
  }
  EXPECT_EQ(seg.valid_points, valid);
  EXPECT_EQ(count, seg.segment_size);
  for (int c : count) EXPECT_GT(c, 0);
  EXPECT_TRUE(std::is_sorted(count.rbegin(), count.rend())) << "ids not by decreasing size";
}

/// The points of a two-tone floor (synthetic_scene.hpp) off their side of a cut at y = edge:
/// those below it not in the first point's segment, and those above it not in the last point's.
inline int off_the_cut(const Scene& s, const Segmentation& seg, float edge) {
  int wrong = 0;
  for (std::size_t p = 0; p < s.size(); ++p)
    wrong += seg.segment[p] != seg.segment[s.xyz[p].y() < edge ? 0 : s.size() - 1];
  return wrong;
}

/// segment_scene of `s` with the fused-scene parameters and `field` at `value`, checked for
/// coverage.
inline Segmentation segment_with(const Scene& s, double SegmentationParams::*field, double value) {
  SegmentationParams prm = SegmentationParams::fused_scene();
  prm.*field = value;
  Segmentation seg = segment_scene(s, prm);
  check_coverage(s, seg);
  return seg;
}

}  // namespace scenelab::testing
