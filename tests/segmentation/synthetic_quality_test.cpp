// The simulated-scene criterion, measured on the synthetic fused room of
// synthetic_scene.hpp (sim/'s simulator had not landed): the share of points in segments whose
// majority ground-truth part (box face) covers at least 95% of the segment, and the segment count.
#include <gtest/gtest.h>

#include <iostream>

#include "scenelab/graph/segment_graph.hpp"
#include "scenelab/segmentation/quality.hpp"
#include "scenelab/segmentation/segmentation.hpp"
#include "segmentation/synthetic_scene.hpp"

namespace scenelab {
namespace {

TEST(SlowSyntheticRoomQuality, PureSegmentsOnAFusedRoom) {
  // 3 views of 640x480, depth noise sigma 0.0005 z^2, about 0.9 million points, default params
  // (a fused cloud: the voxel method). (With the 4-view room of the benchmark the per-point rule
  // leaks into one big segment: see docs/segmentation.md, "Known failure of the per-point rule".)
  const Scene s = testing::fused_room(3, 640, 480, 0.0005);
  const Segmentation seg = segment_scene(s);
  const SegmentationQuality q = evaluate_segmentation(s.label, seg.segment);
  const SegmentGraph g = build_segment_graph(s, seg);
  std::cout << "points " << s.size() << " segments " << seg.num_segments << " truth parts "
            << q.truth_segments << " pure-point share " << q.pure_point_fraction
            << " under-seg error " << q.under_segmentation_error << " over-seg count "
            << q.over_segmentation_count << " edges " << g.num_edges() << "\n";
  EXPECT_GE(q.pure_point_fraction, 0.95);
  EXPECT_LT(q.under_segmentation_error, 0.05);
  std::cout << "truth parts that are no segment's majority (small faces merged into "
               "neighbours): "
            << q.missed_truth_segments << "\n";
}

}  // namespace
}  // namespace scenelab
