// Exact closest-point adjacency for segment_graph.hpp. Each segment gets a bounding-volume tree
// (median splits, tight boxes); candidate segment pairs are those whose boxes are within range,
// and a dual-tree branch-and-bound finds their closest points without visiting all point pairs.
#include "scenelab/graph/segment_graph.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>

#include "scenelab/core/error.hpp"

namespace scenelab {
namespace {

constexpr std::uint32_t kLeafSize = 8;

struct Node {
  Eigen::Vector3f lo, hi;
  std::uint32_t begin = 0, end = 0;
  std::int32_t left = -1, right = -1;  ///< children; -1 for a leaf
};

struct Rec {
  Eigen::Vector3f p;
  std::uint32_t original;
};

struct Forest {
  std::vector<Rec> pts;  ///< points sorted by segment, then in tree order
  std::vector<Node> nodes;
  std::vector<std::int32_t> root;  ///< per segment, -1 when it has no (finite) point

  std::int32_t build(std::uint32_t b, std::uint32_t e) {
    Node node;
    node.begin = b;
    node.end = e;
    node.lo = node.hi = pts[b].p;
    for (std::uint32_t k = b + 1; k < e; ++k) {
      node.lo = node.lo.cwiseMin(pts[k].p);
      node.hi = node.hi.cwiseMax(pts[k].p);
    }
    const auto id = static_cast<std::int32_t>(nodes.size());
    nodes.push_back(node);
    if (e - b > kLeafSize) {
      int axis = 0;
      (node.hi - node.lo).maxCoeff(&axis);
      const std::uint32_t mid = b + (e - b) / 2;
      std::nth_element(pts.begin() + b, pts.begin() + mid, pts.begin() + e,
                       [axis](const Rec& x, const Rec& y) { return x.p[axis] < y.p[axis]; });
      const std::int32_t l = build(b, mid);
      const std::int32_t r = build(mid, e);
      nodes[static_cast<std::size_t>(id)].left = l;
      nodes[static_cast<std::size_t>(id)].right = r;
    }
    return id;
  }
};

float box_distance2(const Eigen::Vector3f& alo, const Eigen::Vector3f& ahi,
                    const Eigen::Vector3f& blo, const Eigen::Vector3f& bhi) {
  float d2 = 0.0f;
  for (int k = 0; k < 3; ++k) {
    const float gap = std::max({0.0f, blo[k] - ahi[k], alo[k] - bhi[k]});
    d2 += gap * gap;
  }
  return d2;
}

struct Closest {
  float best2;
  std::uint32_t a = 0, b = 0;  ///< sorted point positions
};

void closest_pair(const Forest& f, std::int32_t ia, std::int32_t ib, Closest& q) {
  const Node& a = f.nodes[static_cast<std::size_t>(ia)];
  const Node& b = f.nodes[static_cast<std::size_t>(ib)];
  if (box_distance2(a.lo, a.hi, b.lo, b.hi) >= q.best2) return;
  const bool a_leaf = a.left < 0, b_leaf = b.left < 0;
  if (a_leaf && b_leaf) {
    for (std::uint32_t x = a.begin; x < a.end; ++x)
      for (std::uint32_t y = b.begin; y < b.end; ++y) {
        const float d2 = (f.pts[x].p - f.pts[y].p).squaredNorm();
        if (d2 < q.best2) {
          q.best2 = d2;
          q.a = x;
          q.b = y;
        }
      }
    return;
  }
  const bool split_a = !a_leaf && (b_leaf || a.end - a.begin >= b.end - b.begin);
  if (split_a) {
    const Node& l = f.nodes[static_cast<std::size_t>(a.left)];
    const Node& r = f.nodes[static_cast<std::size_t>(a.right)];
    const float dl = box_distance2(l.lo, l.hi, b.lo, b.hi);
    const float dr = box_distance2(r.lo, r.hi, b.lo, b.hi);
    if (dl <= dr) {
      closest_pair(f, a.left, ib, q);
      closest_pair(f, a.right, ib, q);
    } else {
      closest_pair(f, a.right, ib, q);
      closest_pair(f, a.left, ib, q);
    }
  } else {
    const Node& l = f.nodes[static_cast<std::size_t>(b.left)];
    const Node& r = f.nodes[static_cast<std::size_t>(b.right)];
    const float dl = box_distance2(a.lo, a.hi, l.lo, l.hi);
    const float dr = box_distance2(a.lo, a.hi, r.lo, r.hi);
    if (dl <= dr) {
      closest_pair(f, ia, b.left, q);
      closest_pair(f, ia, b.right, q);
    } else {
      closest_pair(f, ia, b.right, q);
      closest_pair(f, ia, b.left, q);
    }
  }
}

struct Found {
  int i, j;
  float distance;
  std::uint32_t pi, pj;
};

}  // namespace

SegmentGraph build_segment_graph(const Scene& scene, const std::vector<std::int32_t>& segment,
                                 int num_segments, const SegmentGraphParams& params) {
  if (segment.size() != scene.size())
    throw InvalidArgument("segment has " + std::to_string(segment.size()) + " entries for " +
                              std::to_string(scene.size()) + " points",
                          "build_segment_graph");
  if (num_segments < 0) throw InvalidArgument("negative num_segments", "build_segment_graph");
  if (!(params.context_range > 0.0) || !std::isfinite(params.context_range))
    throw InvalidArgument("must be finite and > 0", "SegmentGraphParams::context_range");
  if (params.threads < 1)
    throw InvalidArgument("must be at least 1", "SegmentGraphParams::threads");
  const auto s_count = static_cast<std::size_t>(num_segments);
  std::vector<std::uint32_t> count(s_count + 1, 0);
  for (std::size_t p = 0; p < segment.size(); ++p) {
    const std::int32_t s = segment[p];
    if (s == kNone) continue;
    if (s < 0 || s >= num_segments)
      throw InvalidArgument(
          "segment id " + std::to_string(s) + " outside [0, " + std::to_string(num_segments) + ")",
          "point " + std::to_string(p));
    if (scene.xyz[p].allFinite()) ++count[static_cast<std::size_t>(s) + 1];
  }
  std::vector<std::uint32_t> begin(s_count + 1, 0);
  for (std::size_t s = 0; s < s_count; ++s) begin[s + 1] = begin[s] + count[s + 1];
  Forest f;
  f.pts.resize(begin[s_count]);
  {
    std::vector<std::uint32_t> fill(begin.begin(), begin.end() - 1);
    for (std::size_t p = 0; p < segment.size(); ++p) {
      const std::int32_t s = segment[p];
      if (s == kNone || !scene.xyz[p].allFinite()) continue;
      const std::uint32_t at = fill[static_cast<std::size_t>(s)]++;
      f.pts[at] = {scene.xyz[p], static_cast<std::uint32_t>(p)};
    }
  }
  f.root.assign(s_count, -1);
  f.nodes.reserve(f.pts.size() / kLeafSize * 2 + s_count + 16);
  for (std::size_t s = 0; s < s_count; ++s)
    if (begin[s + 1] > begin[s]) f.root[s] = f.build(begin[s], begin[s + 1]);

  const float range2 = static_cast<float>(params.context_range * params.context_range);
  const int threads = params.threads;
  std::vector<std::vector<Found>> found(static_cast<std::size_t>(threads));
  auto work = [&](int t) {
    for (int i = t; i < num_segments; i += threads) {
      const std::int32_t ri = f.root[static_cast<std::size_t>(i)];
      if (ri < 0) continue;
      const Node& ni = f.nodes[static_cast<std::size_t>(ri)];
      for (int j = i + 1; j < num_segments; ++j) {
        const std::int32_t rj = f.root[static_cast<std::size_t>(j)];
        if (rj < 0) continue;
        const Node& nj = f.nodes[static_cast<std::size_t>(rj)];
        if (box_distance2(ni.lo, ni.hi, nj.lo, nj.hi) >= range2) continue;
        Closest q{range2};
        q.best2 = range2;
        closest_pair(f, ri, rj, q);
        if (q.best2 < range2)
          found[static_cast<std::size_t>(t)].push_back(
              {i, j, std::sqrt(q.best2), f.pts[q.a].original, f.pts[q.b].original});
      }
    }
  };
  if (threads == 1 || num_segments < 8) {
    for (int t = 0; t < threads; ++t) work(t);
  } else {
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
    work(0);
    for (auto& th : pool) th.join();
  }
  std::vector<Found> all;
  for (auto& v : found) all.insert(all.end(), v.begin(), v.end());
  std::vector<Found> directed;
  directed.reserve(2 * all.size());
  for (const Found& e : all) {
    directed.push_back(e);
    directed.push_back({e.j, e.i, e.distance, e.pj, e.pi});
  }
  std::sort(directed.begin(), directed.end(),
            [](const Found& a, const Found& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
  SegmentGraph g;
  g.num_segments = num_segments;
  g.edges.reserve(directed.size());
  for (const Found& e : directed) {
    g.edges.push_back({e.i, e.j});
    g.closest_distance.push_back(e.distance);
    g.closest_point_i.push_back(e.pi);
    g.closest_point_j.push_back(e.pj);
  }
  return g;
}

}  // namespace scenelab
