// The simulated-scene criterion measured on sim/'s scenes: the share of points in segments
// whose majority ground-truth part (the simulator's part pieces, Scene::segment) covers at least
// 95% of the segment, and the segment count (target 30 to 120). The defaults do NOT meet it yet
// (docs/segmentation.md): this test prints the figures and asserts the structural invariants.
#include <gtest/gtest.h>

#include <chrono>
#include <iostream>

#include "scenelab/graph/segment_graph.hpp"
#include "scenelab/segmentation/quality.hpp"
#include "scenelab/segmentation/segmentation.hpp"
#include "scenelab/sim/simulate.hpp"

namespace scenelab {
namespace {

TEST(SlowSimulatedQuality, PureSegmentsAndSegmentCount) {
  for (const char* kind : {"office", "home"}) {
    sim::SimParams sp;
    sp.kind = kind;
    sp.seed = 1;
    const Scene s = sim::simulate_scene(sp);
    ASSERT_TRUE(s.has_segments());
    const auto t0 = std::chrono::steady_clock::now();
    const Segmentation seg = segment_scene(s);
    const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const SegmentationQuality q = evaluate_segmentation(s.segment, seg.segment);
    const SegmentGraph g = build_segment_graph(s, seg, {default_context_range(kind)});
    std::cout << kind << ": points " << s.size() << " valid " << seg.valid_points << " segments "
              << seg.num_segments << " truth parts " << q.truth_segments << " pure-point share "
              << q.pure_point_fraction << " under-seg error " << q.under_segmentation_error
              << " over-seg count " << q.over_segmentation_count << " edges " << g.num_edges()
              << " seconds " << sec << "\n";
    // Every valid point in exactly one segment, sizes consistent, the graph symmetric.
    std::vector<int> count(static_cast<std::size_t>(seg.num_segments), 0);
    for (std::size_t p = 0; p < s.size(); ++p) {
      ASSERT_EQ(seg.segment[p] == kNone, !s.xyz[p].allFinite()) << kind << " point " << p;
      if (seg.segment[p] != kNone) ++count[static_cast<std::size_t>(seg.segment[p])];
    }
    EXPECT_EQ(count, seg.segment_size) << kind;
    EXPECT_EQ(g.num_edges() % 2, 0);
    for (std::size_t e = 0; e < g.edges.size(); ++e) {
      EXPECT_NE(g.edges[e].i, g.edges[e].j);
      EXPECT_LT(g.closest_distance[e], default_context_range(kind));
    }
    EXPECT_GT(q.pure_point_fraction, 0.0);
  }
}

}  // namespace
}  // namespace scenelab
