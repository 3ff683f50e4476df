// Inline definitions for segment_graph.hpp (the small ones; the closest-point search is compiled
// in src/graph/segment_graph.cpp).
#pragma once

namespace scenelab {

inline double default_context_range(const std::string& kind) {
  if (kind == "home") return 0.6;
  return 0.3;
}

inline SegmentGraph build_segment_graph(const Scene& scene, const Segmentation& segmentation,
                                        const SegmentGraphParams& params) {
  return build_segment_graph(scene, segmentation.segment, segmentation.num_segments, params);
}

}  // namespace scenelab
