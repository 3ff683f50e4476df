// The segment graph of the paper: one node per segment and the directed edges (i, j) and (j, i)
// whenever some point of segment i and some point of segment j are less than context_range
// apart. Closest distances are exact (a bounding-volume tree per segment, pruned by boxes).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "scenelab/core/energy.hpp"
#include "scenelab/core/scene.hpp"
#include "scenelab/segmentation/segmentation.hpp"

namespace scenelab {

struct SegmentGraphParams {
  /// Metres. Segments are joined when their closest points are strictly closer than this.
  /// The paper found about 0.3 m best for offices and 0.6 m for homes (default_context_range);
  /// the authors' code used 0.15 m.
  double context_range = 0.3;
  int threads = 2;  ///< threads over candidate segment pairs
};

/// The paper's best context range for a scene kind: "office" 0.3 m, "home" 0.6 m; any other
/// kind (or empty) gets the office value 0.3 m.
double default_context_range(const std::string& kind);

struct SegmentGraph {
  int num_segments = 0;
  /// Directed, both directions of every adjacent pair, sorted by (i, j); never i == j.
  std::vector<Edge> edges;
  std::vector<float> closest_distance;  ///< per edge, metres (the same for (i,j) and (j,i))
  /// Per edge: the point indices (into the Scene) realising the closest distance, in segment i
  /// and in segment j.
  std::vector<std::uint32_t> closest_point_i;
  std::vector<std::uint32_t> closest_point_j;

  int num_edges() const { return static_cast<int>(edges.size()); }
};

/// Builds the graph of `segment` (one id per point, kNone ignored, ids in [0, num_segments)).
/// Throws InvalidArgument for a size mismatch, an id out of range or a non-positive range.
SegmentGraph build_segment_graph(const Scene& scene, const std::vector<std::int32_t>& segment,
                                 int num_segments, const SegmentGraphParams& params = {});

/// The same for a Segmentation result.
SegmentGraph build_segment_graph(const Scene& scene, const Segmentation& segmentation,
                                 const SegmentGraphParams& params = {});

}  // namespace scenelab

#include "scenelab/graph/detail/segment_graph_impl.hpp"
