// Tests of build_segment_graph against brute force over all point pairs on small clouds: the same
// edge set and closest distances, symmetric, no self-loops, every edge within context_range.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "scenelab/graph/segment_graph.hpp"
#include "segmentation/synthetic_scene.hpp"

namespace scenelab {
namespace {

/// Brute-force closest distance per segment pair (infinity when a segment has no finite point).
std::vector<std::vector<float>> brute_force(const Scene& s, const std::vector<std::int32_t>& seg,
                                            int n) {
  std::vector<std::vector<float>> d(
      static_cast<std::size_t>(n),
      std::vector<float>(static_cast<std::size_t>(n), std::numeric_limits<float>::infinity()));
  for (std::size_t p = 0; p < s.size(); ++p)
    for (std::size_t q = p + 1; q < s.size(); ++q) {
      const int a = seg[p], b = seg[q];
      if (a == kNone || b == kNone || a == b) continue;
      if (!s.xyz[p].allFinite() || !s.xyz[q].allFinite()) continue;
      const float dist = std::sqrt((s.xyz[p] - s.xyz[q]).squaredNorm());
      auto& x = d[static_cast<std::size_t>(a)][static_cast<std::size_t>(b)];
      x = std::min(x, dist);
      d[static_cast<std::size_t>(b)][static_cast<std::size_t>(a)] = x;
    }
  return d;
}

void check_against_brute_force(const Scene& s, const std::vector<std::int32_t>& seg, int n,
                               double range, int threads = 2) {
  SegmentGraphParams prm;
  prm.context_range = range;
  prm.threads = threads;
  const SegmentGraph g = build_segment_graph(s, seg, n, prm);
  const auto d = brute_force(s, seg, n);
  ASSERT_EQ(g.edges.size(), g.closest_distance.size());
  std::vector<std::vector<int>> has(static_cast<std::size_t>(n),
                                    std::vector<int>(static_cast<std::size_t>(n), -1));
  for (std::size_t e = 0; e < g.edges.size(); ++e) {
    const Edge& ed = g.edges[e];
    ASSERT_NE(ed.i, ed.j) << "self-loop";
    EXPECT_LT(g.closest_distance[e], range);
    EXPECT_NEAR(g.closest_distance[e],
                d[static_cast<std::size_t>(ed.i)][static_cast<std::size_t>(ed.j)], 1e-6);
    EXPECT_EQ(seg[g.closest_point_i[e]], ed.i);
    EXPECT_EQ(seg[g.closest_point_j[e]], ed.j);
    EXPECT_NEAR((s.xyz[g.closest_point_i[e]] - s.xyz[g.closest_point_j[e]]).norm(),
                g.closest_distance[e], 1e-6);
    EXPECT_EQ(has[static_cast<std::size_t>(ed.i)][static_cast<std::size_t>(ed.j)], -1)
        << "duplicate edge";
    has[static_cast<std::size_t>(ed.i)][static_cast<std::size_t>(ed.j)] = static_cast<int>(e);
    if (e > 0) {
      const Edge& pr = g.edges[e - 1];
      EXPECT_TRUE(pr.i < ed.i || (pr.i == ed.i && pr.j < ed.j)) << "edges not sorted";
    }
  }
  int expected = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      if (i == j) continue;
      const float bd = d[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
      const int e = has[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
      // Pairs at the threshold up to float rounding may go either way.
      if (std::abs(bd - static_cast<float>(range)) < 1e-6f) continue;
      if (bd < range) {
        ++expected;
        EXPECT_GE(e, 0) << "missing edge " << i << "-" << j << " at " << bd;
        EXPECT_GE(has[static_cast<std::size_t>(j)][static_cast<std::size_t>(i)], 0) << "asymmetric";
      } else {
        EXPECT_EQ(e, -1) << "edge " << i << "-" << j << " at " << bd;
      }
    }
  EXPECT_EQ(g.num_segments, n);
  if (range > 0.2) {
    EXPECT_GT(expected, 0) << "the test should exercise some edges";
  }
}

TEST(SegmentGraph, MatchesBruteForceOnRandomClusters) {
  std::mt19937_64 rng(5);
  std::normal_distribution<float> g(0.0f, 0.08f);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int trial = 0; trial < 5; ++trial) {
    Scene s;
    std::vector<std::int32_t> seg;
    const int n = 12;
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3f c(u(rng), u(rng), 0.3f * u(rng));
      const int m = 20 + 30 * (k % 4);
      for (int p = 0; p < m; ++p) {
        s.xyz.push_back(c + Eigen::Vector3f(g(rng), g(rng), g(rng)));
        seg.push_back(k);
      }
    }
    // A few unsegmented and invalid points that must be ignored.
    const float nan = std::numeric_limits<float>::quiet_NaN();
    s.xyz.push_back({0, 0, 0});
    seg.push_back(kNone);
    s.xyz.push_back({nan, nan, nan});
    seg.push_back(3);
    for (double range : {0.05, 0.15, 0.3, 0.6})
      check_against_brute_force(s, seg, n, range, 1 + trial % 2);
  }
}

TEST(SegmentGraph, MatchesBruteForceOnASegmentedRoom) {
  const Scene s = testing::fused_room(2, 40, 30, 0.002);
  const Segmentation seg = segment_scene(s);
  ASSERT_GT(seg.num_segments, 4);
  for (double range : {0.05, 0.15, 0.3, 0.6})
    check_against_brute_force(s, seg.segment, seg.num_segments, range);
}

TEST(SegmentGraph, EmptySegmentsAndOneSegment) {
  Scene s;
  s.xyz = {{0, 0, 0}, {0.1f, 0, 0}};
  const SegmentGraph g = build_segment_graph(s, {0, 0}, 3);  // segments 1, 2 are empty
  EXPECT_EQ(g.num_segments, 3);
  EXPECT_TRUE(g.edges.empty());
}

TEST(SegmentGraph, BadInput) {
  Scene s;
  s.xyz = {{0, 0, 0}, {0.1f, 0, 0}};
  EXPECT_THROW(build_segment_graph(s, {0}, 1), InvalidArgument);
  EXPECT_THROW(build_segment_graph(s, {0, 2}, 2), InvalidArgument);
  SegmentGraphParams prm;
  prm.context_range = 0.0;
  EXPECT_THROW(build_segment_graph(s, {0, 1}, 2, prm), InvalidArgument);
}

TEST(SegmentGraph, DefaultContextRange) {
  EXPECT_DOUBLE_EQ(default_context_range("office"), 0.3);
  EXPECT_DOUBLE_EQ(default_context_range("home"), 0.6);
  EXPECT_DOUBLE_EQ(default_context_range(""), 0.3);
}

}  // namespace
}  // namespace scenelab
