// The voxel (fused-scene) method of segment_scene, GrowthMethod::voxels (docs/segmentation.md):
// points -> voxels (centroid, mean camera distance and direction) -> PCA normals over the voxel
// centroids in a depth-scaled ball -> region growing over 26-adjacent voxels (flattest seeds first)
// -> split of grown regions made of two parallel surfaces -> merge pass over adjacent segments ->
// small-segment policy -> leftover merge -> colour split -> texture cut-out -> front bands ->
// segment cap -> labels back to the points, where the points of voxels at a segment border may go
// to an adjacent segment (border points) -> slab edges -> segments that the border points left
// below the minimum size give their points away.
#include "voxel_growth.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <boost/graph/boykov_kolmogorov_max_flow.hpp>
#include <boost/graph/compressed_sparse_row_graph.hpp>
#include <boost/property_map/function_property_map.hpp>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <optional>
#include <queue>
#include <tuple>
#include <unordered_map>

#include "absorb_rounds.hpp"
#include "emptied_segments.hpp"
#include "parallel_for.hpp"
#include "voxel_grid.hpp"

namespace scenelab::detail {
namespace {

/// Voxels of the valid points: voxel c is cell c of the point grid.
struct Voxels {
  std::vector<Eigen::Vector3f> centroid;
  std::vector<int> count;
  std::vector<float> depth;                ///< mean distance of the voxel's points to their cameras
  std::vector<Eigen::Vector3f> to_camera;  ///< sum of the unit vectors towards the cameras
  std::vector<Eigen::Vector3f> colour;     ///< mean RGB (0..255); empty without RGB
  std::vector<float> texture_ss;           ///< sum over the points of (brightness - voxel mean)^2
  std::vector<Eigen::Vector3f> normal;
  std::vector<float> curvature;
  std::vector<std::uint32_t> nb_begin;  ///< adjacency (26-neighbourhood), CSR
  std::vector<std::uint32_t> nb;
  std::size_t size() const { return centroid.size(); }
};

void build_voxels(const Scene& scene, const std::vector<std::uint32_t>& valid,
                  const std::vector<Eigen::Vector3f>& camera, const std::vector<float>& depth,
                  const SegmentationParams& params, VoxelGrid& grid, Voxels& vx) {
  grid.build(scene.xyz, valid, static_cast<float>(params.voxel_size));
  const std::size_t nv = grid.num_cells();
  vx.centroid.resize(nv);
  vx.count.resize(nv);
  vx.depth.resize(nv);
  vx.to_camera.resize(nv);
  const bool rgb = scene.has_rgb();
  if (rgb) vx.colour.resize(nv);
  if (rgb) vx.texture_ss.resize(nv);
  constexpr int kSlots = 26;
  std::vector<std::uint32_t> slots(nv * kSlots);
  std::vector<std::uint8_t> used(nv, 0);
  parallel_for(nv, params.threads, 4096, [&](std::size_t b, std::size_t e) {
    for (std::size_t c = b; c < e; ++c) {
      const auto cell = static_cast<std::uint32_t>(c);
      const std::uint32_t kb = grid.cell_begin(cell), ke = grid.cell_end(cell);
      const Eigen::Vector3d ref = grid.position(kb).cast<double>();
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      Eigen::Vector3f dir = Eigen::Vector3f::Zero();
      double dsum = 0.0;
      Eigen::Vector3f csum = Eigen::Vector3f::Zero();
      double bsum = 0.0, bsq = 0.0;
      for (std::uint32_t k = kb; k < ke; ++k) {
        const std::uint32_t o = grid.original(k);
        if (rgb) {
          csum += Eigen::Vector3f(scene.rgb[o][0], scene.rgb[o][1], scene.rgb[o][2]);
          const double br = (scene.rgb[o][0] + scene.rgb[o][1] + scene.rgb[o][2]) / 3.0;
          bsum += br;
          bsq += br * br;
        }
        sum += grid.position(k).cast<double>() - ref;
        dsum += depth[o];
        const Eigen::Vector3f to = camera[o] - scene.xyz[o];
        const float len = to.norm();
        if (len > 0.0f) dir += to / len;
      }
      const double m = static_cast<double>(ke - kb);
      vx.centroid[c] = (ref + sum / m).cast<float>();
      vx.count[c] = static_cast<int>(ke - kb);
      vx.depth[c] = static_cast<float>(dsum / m);
      vx.to_camera[c] = dir;
      if (rgb) vx.colour[c] = csum / static_cast<float>(m);
      if (rgb) vx.texture_ss[c] = static_cast<float>(std::max(0.0, bsq - bsum * bsum / m));
      const Eigen::Vector3f& any = grid.position(kb);
      const std::int64_t ix = grid.coord(any.x()), iy = grid.coord(any.y()),
                         iz = grid.coord(any.z());
      std::uint8_t k = 0;
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            if (dx == 0 && dy == 0 && dz == 0) continue;
            const std::int64_t t = grid.find(ix + dx, iy + dy, iz + dz);
            if (t >= 0) slots[c * kSlots + k++] = static_cast<std::uint32_t>(t);
          }
      used[c] = k;
    }
  });
  vx.nb_begin.assign(nv + 1, 0);
  for (std::size_t c = 0; c < nv; ++c) vx.nb_begin[c + 1] = vx.nb_begin[c] + used[c];
  vx.nb.resize(vx.nb_begin[nv]);
  for (std::size_t c = 0; c < nv; ++c)
    std::copy_n(slots.begin() + static_cast<std::ptrdiff_t>(c * kSlots), used[c],
                vx.nb.begin() + vx.nb_begin[c]);
}

/// Smallest eigenvector (oriented along `towards`), lambda_min / sum and the eigenvalues of the
/// covariance of m points given by s1 = sum(x), s2 = sum(x x^T) (x relative to any origin).
struct PlaneFit {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double curvature = 1.0;
  double lambda_min = 0.0;
  double lambda_mid = 0.0, lambda_max = 0.0;  ///< the other two eigenvalues (clamped at 0)
  bool ok = false;
};

PlaneFit fit_plane(const Eigen::Vector3d& s1, const Eigen::Matrix3d& s2, double m,
                   const Eigen::Vector3d& towards) {
  PlaneFit f;
  if (m < 3.0) return f;
  f.mean = s1 / m;
  const Eigen::Matrix3d cov = s2 / m - f.mean * f.mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(cov);
  const Eigen::Vector3d ev = solver.eigenvalues().cwiseMax(0.0);
  Eigen::Vector3d n = solver.eigenvectors().col(0);
  if (!n.allFinite() || n.squaredNorm() < 0.5) return f;
  n.normalize();
  if (n.dot(towards) < 0.0) n = -n;
  f.normal = n;
  const double sum = ev.sum();
  f.curvature = sum > 0.0 ? ev[0] / sum : 0.0;
  f.lambda_min = ev[0];
  f.lambda_mid = ev[1];
  f.lambda_max = ev[2];
  f.ok = true;
  return f;
}

void voxel_normals(const SegmentationParams& params, Voxels& vx) {
  const std::size_t nv = vx.size();
  vx.normal.assign(nv, Eigen::Vector3f::Zero());
  vx.curvature.assign(nv, 1.0f);
  const float fac = static_cast<float>(params.voxel_normal_radius_factor);
  const float rmin = static_cast<float>(params.voxel_normal_min_radius);
  std::vector<float> radii;
  radii.reserve(nv / 7 + 1);
  for (std::size_t c = 0; c < nv; c += 7) radii.push_back(std::max(rmin, fac * vx.depth[c]));
  std::nth_element(radii.begin(), radii.begin() + static_cast<std::ptrdiff_t>(radii.size() / 2),
                   radii.end());
  std::vector<std::uint32_t> all(nv);
  std::iota(all.begin(), all.end(), 0u);
  VoxelGrid coarse;
  coarse.build(vx.centroid, all, std::max(radii[radii.size() / 2], 1e-4f));
  // At most about kWant centroids per support, taken evenly from the cells that meet the ball.
  constexpr std::size_t kWant = 64;
  parallel_for(coarse.size(), params.threads, 2048, [&](std::size_t b, std::size_t e) {
    std::vector<std::uint32_t> cells;
    cells.reserve(64);
    for (std::size_t s = b; s < e; ++s) {
      const std::uint32_t c = coarse.original(s);
      const Eigen::Vector3f p = coarse.position(s);
      const float r = std::max(rmin, fac * vx.depth[c]);
      const float r2 = r * r;
      const Eigen::Vector3f rr(r, r, r);
      cells.clear();
      std::size_t total = 0;
      coarse.for_each_cell(p - rr, p + rr, [&](std::uint32_t cell) {
        cells.push_back(cell);
        total += coarse.cell_end(cell) - coarse.cell_begin(cell);
      });
      const std::size_t step = std::max<std::size_t>(1, total / (2 * kWant));
      Eigen::Vector3d s1 = Eigen::Vector3d::Zero();
      Eigen::Matrix3d s2 = Eigen::Matrix3d::Zero();
      double m = 0.0;
      for (std::uint32_t cell : cells) {
        const std::uint32_t kb = coarse.cell_begin(cell), ke = coarse.cell_end(cell);
        for (std::uint32_t k = kb + static_cast<std::uint32_t>((s + cell) % step); k < ke;
             k += static_cast<std::uint32_t>(step)) {
          const Eigen::Vector3f d = coarse.position(k) - p;
          if (d.squaredNorm() > r2) continue;
          const Eigen::Vector3d dd = d.cast<double>();
          s1 += dd;
          s2 += dd * dd.transpose();
          m += 1.0;
        }
      }
      const Eigen::Vector3d towards = vx.to_camera[c].cast<double>();
      const PlaneFit f = fit_plane(s1, s2, m, towards);
      if (f.ok) {
        vx.normal[c] = f.normal.cast<float>();
        vx.curvature[c] = static_cast<float>(f.curvature);
      } else {
        const float len = vx.to_camera[c].norm();
        vx.normal[c] =
            len > 0.0f ? Eigen::Vector3f(vx.to_camera[c] / len) : Eigen::Vector3f(0.0f, 0.0f, 1.0f);
        vx.curvature[c] = 1.0f;
      }
    }
  });
}

/// Running sums of a set of voxel centroids (relative to a common origin) and normals.
struct PlaneSums {
  Eigen::Vector3d s1 = Eigen::Vector3d::Zero();
  Eigen::Matrix3d s2 = Eigen::Matrix3d::Zero();
  Eigen::Vector3d nsum = Eigen::Vector3d::Zero();
  double m = 0.0;
  void add(const Eigen::Vector3d& x, const Eigen::Vector3d& n) {
    s1 += x;
    s2 += x * x.transpose();
    nsum += n;
    m += 1.0;
  }
  void add(const PlaneSums& o) {
    s1 += o.s1;
    s2 += o.s2;
    nsum += o.nsum;
    m += o.m;
  }
  PlaneFit fit() const {
    PlaneFit f = fit_plane(s1, s2, m, nsum);
    if (!f.ok) {
      f.normal = nsum.norm() > 0.0 ? Eigen::Vector3d(nsum.normalized()) : nsum;
      f.mean = m > 0.0 ? Eigen::Vector3d(s1 / m) : s1;
    }
    return f;
  }
};

struct Tolerance {
  float base, per_d2;
  float operator()(float d) const { return base + per_d2 * d * d; }
};

/// The brightness ratio test (SegmentationParams::voxel_colour_ratio, voxel_merge_colour_ratio):
/// the brighter mean brightness plus kDarkOffset within `ratio` times the darker's (0: no test).
template <class V>
bool brightness_within(const V& a, const V& b, double ratio) {
  constexpr double kDarkOffset = 10.0;
  if (!(ratio > 0.0)) return true;
  const double ba = static_cast<double>(a.sum()) / 3.0 + kDarkOffset;
  const double bb = static_cast<double>(b.sum()) / 3.0 + kDarkOffset;
  return std::max(ba, bb) <= ratio * std::min(ba, bb);
}

/// Region growing over the voxel adjacency; returns the rank (segment) of every voxel.
std::vector<std::int32_t> grow(const Voxels& vx, const SegmentationParams& params,
                               const Tolerance& tau, const Eigen::Vector3f& origin,
                               int& num_ranks) {
  const std::size_t nv = vx.size();
  const float cos_local = static_cast<float>(std::cos(params.voxel_local_angle_deg * M_PI / 180));
  const float cos_region = static_cast<float>(std::cos(params.voxel_region_angle_deg * M_PI / 180));
  std::vector<std::uint32_t> order(nv);
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    return vx.curvature[a] < vx.curvature[b];
  });
  const bool colour = !vx.colour.empty();
  const float c_local = static_cast<float>(params.voxel_colour_distance);
  const float c_region = static_cast<float>(params.voxel_region_colour_distance);
  const float c_local2 = c_local > 0.0f ? c_local * c_local : std::numeric_limits<float>::max();
  const float c_region2 = c_region > 0.0f ? c_region * c_region : std::numeric_limits<float>::max();
  const double ratio = params.voxel_colour_ratio;
  std::vector<std::int32_t> label(nv, kNone);
  std::vector<std::uint32_t> queue, parent(nv);
  queue.reserve(nv);
  const int ancestors = params.voxel_step_ancestors;
  std::int32_t rank = 0;
  for (std::uint32_t seed : order) {
    if (label[seed] != kNone) continue;
    label[seed] = rank;
    parent[seed] = seed;
    PlaneSums sums;
    sums.add((vx.centroid[seed] - origin).cast<double>(), vx.normal[seed].cast<double>());
    Eigen::Vector3f region_normal = vx.normal[seed];
    double next_fit = 8.0;
    Eigen::Vector3f colour_sum = colour ? vx.colour[seed] : Eigen::Vector3f::Zero();
    queue.clear();
    queue.push_back(seed);
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const std::uint32_t p = queue[head];
      const Eigen::Vector3f& np = vx.normal[p];
      const Eigen::Vector3f& xp = vx.centroid[p];
      for (std::uint32_t k = vx.nb_begin[p]; k < vx.nb_begin[p + 1]; ++k) {
        const std::uint32_t q = vx.nb[k];
        if (label[q] != kNone) continue;
        const Eigen::Vector3f& nq = vx.normal[q];
        if (np.dot(nq) < cos_local || region_normal.dot(nq) < cos_region) continue;
        const Eigen::Vector3f dx = vx.centroid[q] - xp;
        const float t = tau(vx.depth[q]);
        if (std::abs(np.dot(dx)) > t || std::abs(nq.dot(dx)) > t) continue;
        // The same step test against the voxels p was reached through (a step spread over
        // several voxel pairs, as a 2 cm board on a wall, fails it there).
        bool step = false;
        for (std::uint32_t a = p, k = 0; k < static_cast<std::uint32_t>(ancestors); ++k) {
          if (parent[a] == a) break;
          a = parent[a];
          const Eigen::Vector3f da = vx.centroid[q] - vx.centroid[a];
          if (std::abs(vx.normal[a].dot(da)) > t) {
            step = true;
            break;
          }
          if (colour && ((vx.colour[q] - vx.colour[a]).squaredNorm() > c_local2 ||
                         !brightness_within(vx.colour[q], vx.colour[a], ratio))) {
            step = true;
            break;
          }
        }
        if (step) continue;
        if (colour) {
          const Eigen::Vector3f& cq = vx.colour[q];
          if ((cq - vx.colour[p]).squaredNorm() > c_local2) continue;
          const Eigen::Vector3f mean = colour_sum / static_cast<float>(sums.m);
          if ((cq - mean).squaredNorm() > c_region2) continue;
          if (!brightness_within(cq, vx.colour[p], ratio) || !brightness_within(cq, mean, ratio))
            continue;
          colour_sum += cq;
        }
        label[q] = rank;
        parent[q] = p;
        queue.push_back(q);
        sums.add((vx.centroid[q] - origin).cast<double>(), nq.cast<double>());
        if (sums.m >= next_fit) {
          const PlaneFit f = sums.fit();
          if (f.ok) region_normal = f.normal.cast<float>();
          next_fit = std::ceil(sums.m * 1.25);
        }
      }
    }
    ++rank;
  }
  num_ranks = rank;
  return label;
}

std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

/// One 64-bit key for the ordered pair of segments (a, b), both >= 0; unordered: (min, max).
std::uint64_t pair_key(std::int32_t a, std::int32_t b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
         static_cast<std::uint32_t>(b);
}
std::uint64_t unordered_pair_key(std::int32_t a, std::int32_t b) {
  return a < b ? pair_key(a, b) : pair_key(b, a);
}

/// Distance of two mean colours after scaling both to their mean brightness: the hue and saturation
/// difference (a grey board on a cream wall), blind to shading (one wall lit and in shadow).
double chroma_distance(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double la = a.norm(), lb = b.norm();
  if (!(la > 1e-6) || !(lb > 1e-6)) return 0.0;
  return (a / la - b / lb).norm() * 0.5 * (la + lb);
}

/// Session 15, the colour split's chroma (SegmentationParams::voxel_colour_split_chroma): a colour
/// c without its brightness b (the mean of R, G, B), c - b, scaled to the brightness of a mid grey:
/// (c - b) (128 + 10) / (b + 10). The 10 bounds the gain on dark colours (13.8 at black), whose
/// chroma is mostly noise. A shading factor k changes it by k (b + 10) / (k b + 10): 1.3% for a
/// cream (b = 171) at k = 1.3, 5% at k = 0.5, more on dark colours. Not chroma_distance's
/// measure (the angle between two colours as vectors, times their mean length), which the merges
/// use: a grey and a cream of one brightness are 7.1 apart here and 9.3 there.
Eigen::Vector3d scaled_chroma(const Eigen::Vector3d& c) {
  constexpr double kGrey = 128.0, kDarkOffset = 10.0;
  const double b = c.sum() / 3.0;
  return (c - Eigen::Vector3d::Constant(b)) * ((kGrey + kDarkOffset) / (b + kDarkOffset));
}

/// The merge pass's colour limits on two segments' mean colours (voxel_merge_colour_distance,
/// Euclidean, voxel_merge_chroma_distance and the brightness ratio voxel_merge_colour_ratio; 0
/// turns each off). The leftover merge and the segment cap use them too.
bool merge_colours_match(const SegmentationParams& params, const Eigen::Vector3d& ca,
                         const Eigen::Vector3d& cb) {
  const double c = params.voxel_merge_colour_distance, chroma = params.voxel_merge_chroma_distance;
  if (c > 0.0 && (ca - cb).squaredNorm() > c * c) return false;
  if (!brightness_within(ca, cb, params.voxel_merge_colour_ratio)) return false;
  return !(chroma > 0.0 && chroma_distance(ca, cb) > chroma);
}

/// Calls visit(label[s], t) for every voxel s whose segment passes from(label[s]) and every
/// labelled voxel t with its centroid within `gap` of s's (t may be in s's own segment).
template <class From, class Visit>
void for_each_voxel_within(const Voxels& vx, const std::vector<std::int32_t>& label, double gap,
                           From&& from, Visit&& visit) {
  std::vector<std::uint32_t> labelled;
  for (std::size_t c = 0; c < vx.size(); ++c)
    if (label[c] != kNone) labelled.push_back(static_cast<std::uint32_t>(c));
  VoxelGrid grid;
  grid.build(vx.centroid, labelled, static_cast<float>(gap));
  const auto g = static_cast<float>(gap), g2 = g * g;
  const Eigen::Vector3f rr(g, g, g);
  for (std::size_t s = 0; s < vx.size(); ++s) {
    const std::int32_t a = label[s];
    if (a == kNone || !from(a)) continue;
    const Eigen::Vector3f& p = vx.centroid[s];
    grid.for_each_cell(p - rr, p + rr, [&](std::uint32_t cell) {
      for (std::uint32_t k = grid.cell_begin(cell); k < grid.cell_end(cell); ++k)
        if ((grid.position(k) - p).squaredNorm() <= g2) visit(a, grid.original(k));
    });
  }
}

/// Two ranks that the merge passes and the segment cap must not join (the two sides of a split
/// region or of a colour split).
using RankPairs = std::vector<std::pair<std::uint32_t, std::uint32_t>>;

/// True when joining the roots ra and rb would join two sides of a split (SegmentationParams::
/// voxel_split_step, or voxel_colour_split for the segment cap): some kept-apart pair has one rank
/// under each root.
bool kept_apart(std::vector<std::uint32_t>& parent, const RankPairs& apart, std::uint32_t ra,
                std::uint32_t rb) {
  for (const auto& [x, y] : apart) {
    const std::uint32_t rx = find_root(parent, x), ry = find_root(parent, y);
    if ((rx == ra && ry == rb) || (rx == rb && ry == ra)) return true;
  }
  return false;
}

/// A new rank cut off rank `from` (a piece of a split, a side of a colour split) stays apart from
/// every rank that `from` is kept apart from.
void inherit_apart(RankPairs& apart, std::uint32_t from, std::uint32_t to) {
  const std::size_t earlier = apart.size();
  for (std::size_t q = 0; q < earlier; ++q) {
    if (apart[q].first != from && apart[q].second != from) continue;
    apart.emplace_back(to, apart[q].first == from ? apart[q].second : apart[q].first);
  }
}

/// The connected pieces of each side of a region cut in two (26-neighbourhood, within the region
/// and the side): comp[i] is the piece of the region's i-th voxel, pieces[c] the voxels of piece c
/// in the order they were reached (pieces numbered from the region's first voxel on). local maps a
/// voxel to its position in the region (-1 outside it); stack is scratch.
void side_pieces(const Voxels& vx, const std::vector<std::uint32_t>& region,
                 const std::vector<std::int32_t>& local, const std::vector<std::uint8_t>& side,
                 std::vector<std::int32_t>& comp, std::vector<std::vector<std::uint32_t>>& pieces,
                 std::vector<std::uint32_t>& stack) {
  const std::size_t n = region.size();
  comp.assign(n, -1);
  pieces.clear();
  for (std::size_t i = 0; i < n; ++i) {
    if (comp[i] >= 0) continue;
    const auto c = static_cast<std::int32_t>(pieces.size());
    pieces.emplace_back();
    comp[i] = c;
    stack.assign(1, static_cast<std::uint32_t>(i));
    while (!stack.empty()) {
      const std::uint32_t u = stack.back();
      stack.pop_back();
      pieces.back().push_back(region[u]);
      const std::uint32_t v = region[u];
      for (std::uint32_t k = vx.nb_begin[v]; k < vx.nb_begin[v + 1]; ++k) {
        const std::int32_t j = local[vx.nb[k]];
        if (j < 0 || comp[static_cast<std::size_t>(j)] >= 0 ||
            side[static_cast<std::size_t>(j)] != side[u])
          continue;
        comp[static_cast<std::size_t>(j)] = c;
        stack.push_back(static_cast<std::uint32_t>(j));
      }
    }
  }
}

/// Session 6 (s6-cut; SegmentationParams::voxel_split_cut_smoothness): relabels the two sides
/// of a region (side, from the two-means partition) by alternating a plane fit per side (to the
/// smoothed centroids xs) with an s-t minimum cut of a data term (squared distance to each side's
/// plane in units of `scale`, capped) plus `smoothness` per adjacent pair of different sides.
/// local maps a voxel to its position in the region (-1 outside). False when a side runs empty.
bool cut_partition(const Voxels& vx, const std::vector<std::uint32_t>& region,
                   const std::vector<std::int32_t>& local, const std::vector<Eigen::Vector3d>& xs,
                   double scale, double smoothness, std::size_t min_side,
                   std::vector<std::uint8_t>& side) {
  using Graph =
      boost::compressed_sparse_row_graph<boost::directedS, boost::no_property, boost::no_property,
                                         boost::no_property, std::uint32_t, std::uint32_t>;
  using Edge = boost::graph_traits<Graph>::edge_descriptor;
  constexpr int kRounds = 5;
  constexpr double kCap = 9.0;
  const std::size_t n = region.size();
  const auto src = static_cast<std::uint32_t>(n), snk = static_cast<std::uint32_t>(n + 1);
  const double inv2 = 1.0 / (scale * scale);
  // Arcs in pairs (2k and 2k + 1 are each other's reverse), then put in CSR (source) order.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> arcs, sorted;
  std::vector<double> cap, residual;
  std::vector<std::uint32_t> order, pos, rev, target;
  std::vector<Edge> pred;
  std::vector<boost::default_color_type> colour;
  std::vector<long> distance;
  for (int round = 0; round < kRounds; ++round) {
    PlaneSums sums[2];
    for (std::size_t i = 0; i < n; ++i)
      sums[side[i]].add(xs[i], vx.normal[region[i]].cast<double>());
    if (sums[0].m < static_cast<double>(min_side) || sums[1].m < static_cast<double>(min_side))
      return false;
    const PlaneFit pf[2] = {sums[0].fit(), sums[1].fit()};
    arcs.clear();
    cap.clear();
    const auto add_pair = [&](std::uint32_t a, std::uint32_t b, double ab, double ba) {
      arcs.emplace_back(a, b);
      arcs.emplace_back(b, a);
      cap.push_back(ab);
      cap.push_back(ba);
    };
    for (std::size_t i = 0; i < n; ++i) {
      double cost[2];
      for (int l = 0; l < 2; ++l) {
        const double d = pf[l].normal.dot(xs[i] - pf[l].mean);
        cost[l] = std::min(d * d * inv2, kCap);
      }
      // Side 0 is the source's: cutting source -> i puts i on side 1 (pays cost[1]).
      const double lo = std::min(cost[0], cost[1]);
      const auto v = static_cast<std::uint32_t>(i);
      if (cost[1] > lo) add_pair(src, v, cost[1] - lo, 0.0);
      if (cost[0] > lo) add_pair(v, snk, cost[0] - lo, 0.0);
      const std::uint32_t u = region[i];
      for (std::uint32_t k = vx.nb_begin[u]; k < vx.nb_begin[u + 1]; ++k) {
        const std::int32_t j = local[vx.nb[k]];
        if (j <= static_cast<std::int32_t>(i)) continue;
        add_pair(v, static_cast<std::uint32_t>(j), smoothness, smoothness);
      }
    }
    const std::size_t na = arcs.size();
    order.resize(na);
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
      return arcs[a].first < arcs[b].first;
    });
    pos.resize(na);
    for (std::size_t k = 0; k < na; ++k) pos[order[k]] = static_cast<std::uint32_t>(k);
    sorted.resize(na);
    residual.resize(na);
    rev.resize(na);
    target.resize(na);
    for (std::size_t a = 0; a < na; ++a) {
      sorted[pos[a]] = arcs[a];
      residual[pos[a]] = cap[a];
      rev[pos[a]] = pos[a ^ 1u];
      target[pos[a]] = arcs[a].second;
    }
    const Graph g(boost::edges_are_sorted, sorted.begin(), sorted.end(), n + 2);
    const auto edge_index = boost::get(boost::edge_index, g);
    const auto vertex_index = boost::get(boost::vertex_index, g);
    auto res = boost::make_iterator_property_map(residual.begin(), edge_index);
    const std::uint32_t* tp = target.data();
    const std::uint32_t* rp = rev.data();
    auto reverse = boost::make_function_property_map<Edge>(
        [tp, rp](const Edge& e) { return Edge(tp[e.idx], rp[e.idx]); });
    pred.assign(n + 2, Edge());
    colour.assign(n + 2, boost::white_color);
    distance.assign(n + 2, 0);
    // (Boost reads the capacities only to start the residuals: both maps may be one array.)
    boost::boykov_kolmogorov_max_flow(
        g, res, res, reverse, boost::make_iterator_property_map(pred.begin(), vertex_index),
        boost::make_iterator_property_map(colour.begin(), vertex_index),
        boost::make_iterator_property_map(distance.begin(), vertex_index), vertex_index, src, snk);
    bool changed = false;
    for (std::size_t i = 0; i < n; ++i) {
      // Black: in the source's tree, reachable from it in the residual graph (side 0).
      const std::uint8_t s_new = colour[i] == boost::black_color ? 0 : 1;
      changed |= s_new != side[i];
      side[i] = s_new;
    }
    if (!changed) break;
  }
  std::size_t ones = 0;
  for (std::uint8_t v : side) ones += v;
  return ones >= min_side && n - ones >= min_side;
}

/// The voxels of each label (0 to nr - 1; kNone left out), in voxel order: those of label r are
/// voxels[begin[r]] to voxels[begin[r + 1] - 1].
struct VoxelsByLabel {
  std::vector<std::uint32_t> begin, voxels;
};
VoxelsByLabel voxels_by_label(const std::vector<std::int32_t>& label, std::size_t nr) {
  VoxelsByLabel out;
  out.begin.assign(nr + 1, 0);
  for (const std::int32_t l : label)
    if (l != kNone) ++out.begin[static_cast<std::size_t>(l) + 1];
  for (std::size_t r = 0; r < nr; ++r) out.begin[r + 1] += out.begin[r];
  out.voxels.resize(out.begin[nr]);
  std::vector<std::uint32_t> fill(out.begin.begin(), out.begin.end() - 1);
  for (std::size_t c = 0; c < label.size(); ++c)
    if (label[c] != kNone)
      out.voxels[fill[static_cast<std::size_t>(label[c])]++] = static_cast<std::uint32_t>(c);
  return out;
}

/// Session 6: splits grown regions made of two parallel surfaces (SegmentationParams::
/// voxel_split_step; docs/segmentation.md, "The voxel method", step 2b), and (session 7,
/// voxel_split_tilt_deg) a narrow band of crease-tilted normals off a flat region, and (session
/// 16, voxel_split_crease_deg) two faces that meet at a shallow crease. Relabels the
/// voxels of every split region by connected components of its two sides (new ranks after
/// num_ranks) and returns the pairs of adjacent components from opposite sides, which the merge
/// passes keep apart.
RankPairs split_regions(const Voxels& vx, const SegmentationParams& params, const Tolerance& tau,
                        const Eigen::Vector3f& origin, std::vector<std::int32_t>& label,
                        int& num_ranks) {
  RankPairs apart;
  const double min_gap = params.voxel_split_step;
  if (!(min_gap > 0.0)) return apart;
  const std::size_t nv = vx.size();
  // Each side of a split: at least kMinSideVoxels voxels and voxel_min_segment_size points; the
  // border between them at least kMinBorderPairs voxel pairs; the sides' planes within
  // kParallelDeg; at most kMaxDepth levels of splits.
  constexpr std::size_t kMinSideVoxels = 30;
  constexpr int kMinBorderPairs = 20;
  constexpr double kParallelDeg = 10.0;
  constexpr int kMaxDepth = 2;
  constexpr int kBandMin = 2, kBandMax = 5;
  constexpr int kPlaneRounds = 10;
  // A split leaves one piece per side (one component of at least kMinSideVoxels voxels on each
  // side; the crease partition up to kMaxCreasePieces) and at most kMaxFragmentShare of the
  // region's voxels in smaller ones; the gap is at most kMaxGapPerTau tau(d); at most
  // kMaxTouchingShare of the smaller side's voxels touch the other.
  constexpr double kMaxFragmentShare = 0.05;
  constexpr double kMaxGapPerTau = 0.7;
  constexpr double kMaxTouchingShare = 0.35;
  // The tilt partition's band is narrow: at least kMinBandTouchingShare of its voxels touch the
  // rest of the region (a band about 3 voxels wide or less).
  constexpr double kMinBandTouchingShare = 0.33;
  constexpr double kTile = 0.15, kMinTileVoxels = 8.0;
  // The crease partition: at most kMaxCreasePieces pieces per side (one face may show in several
  // places: a sofa's frame above a back cushion and beside it); each side's tilt does not change
  // away from the crease (a curved surface's does) by more than kMaxCreaseTrend of the two sides'
  // difference, on the sides wide enough to tell, of which there must be one; the cut is one of
  // the two of the three-class two-means over kCreaseGrid - 1 quantiles, that whose sides differ
  // most in normal.
  constexpr int kMaxCreasePieces = 3;
  constexpr double kMaxCreaseTrend = 0.3;
  constexpr std::size_t kCreaseGrid = 64;
  // ... and the smaller side is a face of its own, off the larger side's plane: its voxels lie on
  // average at least kMinCreaseOffsetPerTau tau(d) from it (a band of normals blurred by a crease
  // next to the region lies on it: 0.03-0.13 tau on the tests' slabs).
  constexpr double kMinCreaseOffsetPerTau = 0.5;
  const double cos_parallel = std::cos(kParallelDeg * M_PI / 180);
  const std::int64_t min_side_points = params.voxel_min_segment_size;
  // Voxels of each rank, in voxel order.
  const auto nr = static_cast<std::size_t>(num_ranks);
  const VoxelsByLabel by_rank = voxels_by_label(label, nr);
  const std::vector<std::uint32_t>& begin = by_rank.begin;
  struct Work {
    std::vector<std::uint32_t> voxels;
    std::int32_t rank;
    int depth;
  };
  std::vector<Work> work;
  for (std::size_t r = 0; r < nr; ++r)
    if (begin[r + 1] - begin[r] >= 2 * kMinSideVoxels)
      work.push_back({std::vector<std::uint32_t>(by_rank.voxels.begin() + begin[r],
                                                 by_rank.voxels.begin() + begin[r + 1]),
                      static_cast<std::int32_t>(r), 0});
  // Scratch of one thread, indexed by voxel (local: position in the current region, or -1) or by
  // position in the region.
  struct Scratch {
    std::vector<std::int32_t> local;
    std::vector<Eigen::Vector3d> xs, xn;
    std::vector<double> smooth;
    std::vector<Eigen::Vector3d> ns, nn;
    std::vector<std::uint32_t> order, stack;
    std::vector<std::int32_t> hop;
    std::vector<std::uint64_t> tile;
    std::unordered_map<std::uint64_t, std::array<PlaneSums, 2>> tiles;
    std::vector<double> prefix_t;
    std::vector<Eigen::Vector3d> prefix_n;
    std::vector<std::size_t> grid;
  };
  /// The test of one region: whether to split it, each voxel's side and the components.
  struct Decision {
    bool split = false;
    std::vector<std::uint8_t> side;
    std::vector<std::int32_t> comp;
    std::vector<std::vector<std::uint32_t>> comp_voxels;
  };
  // step: the two-means partition of the offsets along the region's normal; cut: the
  // step-following partition (voxel_split_cut_smoothness), tried on regions whose two-means
  // partition the guards refuse (test_region); tilt: the normal-tilt band (voxel_split_tilt_deg);
  // crease: two faces at a shallow crease (voxel_split_crease_deg), tried last.
  enum class Partition { step, cut, tilt, crease };
  auto analyse = [&](const std::vector<std::uint32_t>& region, Scratch& sc, Partition mode) {
    const bool use_cut = mode == Partition::cut;
    const bool crease = mode == Partition::crease;
    const bool tilt = mode == Partition::tilt;
    Decision out;
    auto& local = sc.local;
    auto& xs = sc.xs;
    auto& xn = sc.xn;
    auto& smooth = sc.smooth;
    auto& order = sc.order;
    auto& stack = sc.stack;
    auto& hop = sc.hop;
    auto& tile = sc.tile;
    auto& tiles = sc.tiles;
    auto& side = out.side;
    auto& comp = out.comp;
    const std::size_t n = region.size();
    for (std::size_t i = 0; i < n; ++i) local[region[i]] = static_cast<std::int32_t>(i);
    // Voxel centroids smoothed over the region's 26-neighbourhood, twice (the noise of one
    // centroid is several millimetres at 2-3 m, of a mean over about 9-25 voxels 1-2 mm; on a
    // plane the means stay on it).
    xs.resize(n);
    for (std::size_t i = 0; i < n; ++i) xs[i] = (vx.centroid[region[i]] - origin).cast<double>();
    for (int pass = 0; pass < 2; ++pass) {
      xn.resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t v = region[i];
        Eigen::Vector3d sum = xs[i];
        int m = 1;
        for (std::uint32_t k = vx.nb_begin[v]; k < vx.nb_begin[v + 1]; ++k) {
          const std::int32_t j = local[vx.nb[k]];
          if (j < 0) continue;
          sum += xs[static_cast<std::size_t>(j)];
          ++m;
        }
        xn[i] = sum / m;
      }
      xs.swap(xn);
    }
    // Offsets along the mean of the voxel normals (a plane fit to the whole region would tilt to
    // absorb part of a step; the voxel normals of two parallel surfaces agree).
    PlaneFit f;
    for (std::size_t i = 0; i < n; ++i) {
      f.normal += vx.normal[region[i]].cast<double>();
      f.mean += xs[i];
    }
    if (!(f.normal.norm() > 0.0)) {
      for (std::uint32_t v : region) local[v] = -1;
      return out;
    }
    f.normal.normalize();
    f.mean /= static_cast<double>(n);
    smooth.resize(n);
    for (std::size_t i = 0; i < n; ++i) smooth[i] = f.normal.dot(xs[i] - f.mean);
    if (tilt || crease) {
      // The voxel normals smoothed like the centroids (two passes over the region's
      // 26-neighbourhood), their components in the region's tangent plane, and each voxel's tilt
      // along the principal direction of these components.
      auto& ns = sc.ns;
      auto& nn = sc.nn;
      ns.resize(n);
      for (std::size_t i = 0; i < n; ++i) ns[i] = vx.normal[region[i]].cast<double>();
      for (int pass = 0; pass < 2; ++pass) {
        nn.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
          const std::uint32_t v = region[i];
          Eigen::Vector3d sum = ns[i];
          for (std::uint32_t k = vx.nb_begin[v]; k < vx.nb_begin[v + 1]; ++k) {
            const std::int32_t j = local[vx.nb[k]];
            if (j >= 0) sum += ns[static_cast<std::size_t>(j)];
          }
          nn[i] = sum;
        }
        ns.swap(nn);
      }
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (std::size_t i = 0; i < n; ++i) {
        const double len = ns[i].norm();
        ns[i] = len > 0.0 ? Eigen::Vector3d(ns[i] / len) : f.normal;
        ns[i] -= f.normal.dot(ns[i]) * f.normal;
        cov += ns[i] * ns[i].transpose();
      }
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
      solver.computeDirect(cov);
      const Eigen::Vector3d e = solver.eigenvectors().col(2);
      for (std::size_t i = 0; i < n; ++i) smooth[i] = e.dot(ns[i]);
    }
    // 1-D two-means (Otsu) on the smoothed offsets: the cut maximising nA nB (meanA - meanB)^2.
    order.resize(n);
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return smooth[a] < smooth[b]; });
    double total = 0.0;
    for (std::size_t i = 0; i < n; ++i) total += smooth[i];
    double prefix = 0.0, best = -1.0;
    std::size_t cut = 0;
    for (std::size_t k = 1; k < n; ++k) {
      prefix += smooth[order[k - 1]];
      if (k < kMinSideVoxels || n - k < kMinSideVoxels) continue;
      const double na = static_cast<double>(k), nb = static_cast<double>(n - k);
      const double diff = prefix / na - (total - prefix) / nb;
      const double score = na * nb * diff * diff;
      if (score > best) {
        best = score;
        cut = k;
      }
    }
    if (crease && n >= 3 * kMinSideVoxels) {
      // Two creases' worth of levels: a sofa's back cushions recline by different angles, so the
      // two-means of the tilt may part one cushion from the other and the frame. The three-class
      // two-means (the cuts k1 < k2, on a grid of quantiles, maximising the sum of n_c mean_c^2),
      // then the one of its two cuts whose sides' mean voxel normals are further apart.
      // (Regions of fewer than 3 kMinSideVoxels voxels keep the two-class cut.)
      auto& prefix_t = sc.prefix_t;
      auto& prefix_n = sc.prefix_n;
      auto& grid = sc.grid;
      prefix_t.assign(n + 1, 0.0);
      prefix_n.assign(n + 1, Eigen::Vector3d::Zero());
      for (std::size_t k = 0; k < n; ++k) {
        prefix_t[k + 1] = prefix_t[k] + smooth[order[k]];
        prefix_n[k + 1] = prefix_n[k] + vx.normal[region[order[k]]].cast<double>();
      }
      grid.clear();
      for (std::size_t g = 1; g < kCreaseGrid; ++g) {
        const std::size_t k = n * g / kCreaseGrid;
        if (k >= kMinSideVoxels && n - k >= kMinSideVoxels) grid.push_back(k);
      }
      double best3 = -1.0;
      std::size_t k1 = 0, k2 = 0;
      for (std::size_t a = 0; a < grid.size(); ++a)
        for (std::size_t b = a + 1; b < grid.size(); ++b) {
          if (grid[b] - grid[a] < kMinSideVoxels) continue;
          const double s1 = prefix_t[grid[a]], s2 = prefix_t[grid[b]] - prefix_t[grid[a]],
                       s3 = prefix_t[n] - prefix_t[grid[b]];
          const double score = s1 * s1 / static_cast<double>(grid[a]) +
                               s2 * s2 / static_cast<double>(grid[b] - grid[a]) +
                               s3 * s3 / static_cast<double>(n - grid[b]);
          if (score > best3) {
            best3 = score;
            k1 = grid[a];
            k2 = grid[b];
          }
        }
      if (best3 > 0.0) {
        const auto cos_at = [&](std::size_t k) {
          const Eigen::Vector3d na = prefix_n[k], nb = prefix_n[n] - prefix_n[k];
          return na.norm() > 0.0 && nb.norm() > 0.0 ? na.normalized().dot(nb.normalized()) : 1.0;
        };
        cut = cos_at(k1) < cos_at(k2) ? k1 : k2;
      }
    }
    bool split = cut > 0;
    side.assign(n, 0);
    for (std::size_t k = cut; k < n; ++k) side[order[k]] = 1;
    // Two parallel planes (one normal, two offsets) fit to the smoothed centroids, from the
    // two-means cut: the normal is the smallest eigenvector of the pooled within-side scatter,
    // each voxel goes to the nearer plane; at most kPlaneRounds rounds (a tilt of the region, from
    // the sensor's distortion, would otherwise move the cut away from the step).
    for (int round = 0; split && !tilt && !crease && round < kPlaneRounds; ++round) {
      Eigen::Vector3d mean[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
      double m[2] = {0.0, 0.0};
      for (std::size_t i = 0; i < n; ++i) {
        mean[side[i]] += xs[i];
        m[side[i]] += 1.0;
      }
      if (m[0] < static_cast<double>(kMinSideVoxels) || m[1] < static_cast<double>(kMinSideVoxels))
        break;
      mean[0] /= m[0];
      mean[1] /= m[1];
      Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
      for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d d = xs[i] - mean[side[i]];
        scatter += d * d.transpose();
      }
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
      solver.computeDirect(scatter);
      Eigen::Vector3d pn = solver.eigenvectors().col(0);
      if (!pn.allFinite() || pn.squaredNorm() < 0.5) break;
      if (pn.dot(f.normal) < 0.0) pn = -pn;
      pn.normalize();
      const double d0 = pn.dot(mean[0]), d1 = pn.dot(mean[1]);
      if (!(d1 > d0)) break;
      const double mid = 0.5 * (d0 + d1);
      bool changed = false;
      for (std::size_t i = 0; i < n; ++i) {
        const std::uint8_t s_new = pn.dot(xs[i]) >= mid ? 1 : 0;
        changed |= s_new != side[i];
        side[i] = s_new;
      }
      if (!changed) break;
    }
    if (split && use_cut)
      split = cut_partition(vx, region, local, xs, 0.5 * min_gap, params.voxel_split_cut_smoothness,
                            kMinSideVoxels, side);
    PlaneSums sides[2];
    std::int64_t points[2] = {0, 0};
    for (std::size_t i = 0; i < n && split; ++i) {
      sides[side[i]].add(xs[i], vx.normal[region[i]].cast<double>());
      points[side[i]] += vx.count[region[i]];
    }
    double gap = 0.0, bandm = 0.0;
    int pairs = 0;
    split = split && points[0] >= min_side_points && points[1] >= min_side_points;
    // The crease's sides: mean voxel normals at least voxel_split_crease_deg apart (tested first:
    // it refuses most regions).
    if (split && crease)
      split = sides[0].nsum.norm() > 0.0 && sides[1].nsum.norm() > 0.0 &&
              sides[0].nsum.normalized().dot(sides[1].nsum.normalized()) <=
                  std::cos(params.voxel_split_crease_deg * M_PI / 180);
    // Connected components of each side within the region. A split that leaves several pieces
    // per side or many small fragments cuts noise (terraces of the disparity quantization,
    // interleaved layers), not two surfaces: exactly one component of at least kMinSideVoxels
    // voxels per side (1 to kMaxCreasePieces for the crease partition) and at most
    // kMaxFragmentShare of the voxels in smaller ones.
    auto& comp_voxels = out.comp_voxels;
    int pieces[2] = {0, 0};
    double fragments = 0.0;
    if (split) {
      side_pieces(vx, region, local, side, comp, comp_voxels, stack);
      for (const auto& cv : comp_voxels) {
        if (cv.size() >= kMinSideVoxels)
          ++pieces[side[static_cast<std::size_t>(local[cv.front()])]];
        else
          fragments += static_cast<double>(cv.size());
      }
      fragments /= static_cast<double>(n);
      const int max_pieces = crease ? kMaxCreasePieces : 1;
      split = pieces[0] >= 1 && pieces[1] >= 1 && pieces[0] <= max_pieces &&
              pieces[1] <= max_pieces && fragments <= kMaxFragmentShare;
    }
    // Hops from the border within each side, breadth first: hop 0 for the voxels with a
    // neighbour on the other side (on_border(i, that neighbour's voxel), in region order), one
    // more per step within the side from the voxels below max_hop (on_step(u, j)); `stack` holds
    // the voxels reached, in the order reached.
    const auto border_hops = [&](int max_hop, auto&& on_border, auto&& on_step) {
      hop.assign(n, -1);
      stack.clear();
      for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t v = region[i];
        for (std::uint32_t k = vx.nb_begin[v]; k < vx.nb_begin[v + 1]; ++k) {
          const std::int32_t j = local[vx.nb[k]];
          if (j >= 0 && side[static_cast<std::size_t>(j)] != side[i]) {
            hop[i] = 0;
            on_border(i, vx.nb[k]);
            stack.push_back(static_cast<std::uint32_t>(i));
            break;
          }
        }
      }
      for (std::size_t head = 0; head < stack.size(); ++head) {
        const std::uint32_t u = stack[head];
        if (hop[u] >= max_hop) continue;
        const std::uint32_t v = region[u];
        for (std::uint32_t k = vx.nb_begin[v]; k < vx.nb_begin[v + 1]; ++k) {
          const std::int32_t j = local[vx.nb[k]];
          if (j < 0 || hop[static_cast<std::size_t>(j)] >= 0 ||
              side[static_cast<std::size_t>(j)] != side[u])
            continue;
          hop[static_cast<std::size_t>(j)] = hop[u] + 1;
          on_step(u, static_cast<std::uint32_t>(j));
          stack.push_back(static_cast<std::uint32_t>(j));
        }
      }
    };
    if (split && crease) {
      // Hops from the border within each side, and each side's voxels touching the other.
      double touching[2] = {0.0, 0.0};
      border_hops(
          std::numeric_limits<int>::max(),
          [&](std::size_t i, std::uint32_t) { touching[side[i]] += 1.0; },
          [](std::uint32_t, std::uint32_t) {});
      // A crease, not a curve: beyond the normals' support from the border (blur hops), each
      // side's tilt stays at its level. On a curved surface it keeps changing: the mean tilt of
      // the side's voxels more than 2 blur hops out differs from that of those in (blur, 2 blur]
      // hops by more than kMaxCreaseTrend of the two sides' mean tilts' difference (on cylinders
      // of radius 0.7-2 m the larger side's change is 0.42-0.54 of it; on the simulated scenes'
      // creases between parts at most 0.23). Sides too narrow to have kMinSideVoxels voxels in
      // both bands are not tested; one side at least must be.
      double dsum = 0.0, level[2] = {0.0, 0.0};
      for (std::size_t i = 0; i < n; ++i) {
        dsum += vx.depth[region[i]];
        level[side[i]] += smooth[i];
      }
      level[0] /= sides[0].m;
      level[1] /= sides[1].m;
      const double support =
          std::max(params.voxel_normal_min_radius,
                   params.voxel_normal_radius_factor * dsum / static_cast<double>(n));
      const int blur = static_cast<int>(std::ceil(support / params.voxel_size)) + 1;
      bool measured = false, flat = true;
      for (int sd = 0; sd < 2; ++sd) {
        double near_sum = 0.0, near_m = 0.0, far_sum = 0.0, far_m = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
          if (side[i] != sd || hop[i] <= blur) continue;
          if (hop[i] <= 2 * blur) {
            near_sum += smooth[i];
            near_m += 1.0;
          } else {
            far_sum += smooth[i];
            far_m += 1.0;
          }
        }
        if (near_m < static_cast<double>(kMinSideVoxels) ||
            far_m < static_cast<double>(kMinSideVoxels))
          continue;
        measured = true;
        const double levels = level[sd] - level[1 - sd];
        flat = flat && std::abs(levels) > 1e-9 &&
               std::abs(far_sum / far_m - near_sum / near_m) <= kMaxCreaseTrend * std::abs(levels);
      }
      split = measured && flat && std::min(touching[0], touching[1]) >= kMinBorderPairs;
      if (split) {
        const int small_side = sides[0].m <= sides[1].m ? 0 : 1;
        const PlaneFit big = sides[1 - small_side].fit();
        double off = 0.0;
        for (std::size_t i = 0; i < n; ++i)
          if (side[i] == small_side) off += std::abs(big.normal.dot(xs[i] - big.mean));
        split = off / sides[small_side].m >=
                kMinCreaseOffsetPerTau * tau(static_cast<float>(dsum / static_cast<double>(n)));
      }
    } else if (split) {
      // Each side's surface next to the border, locally: the border voxels are grouped in tiles
      // of kTile metres; every voxel kBandMin to kBandMax hops (within its side) from the border
      // belongs to the tile of the border voxel it was reached from, and each tile gets a plane
      // fit per side from the raw centroids of these band voxels. So the mixed voxels at the
      // border play no part, a curved surface is fit by its tangent planes at the border (which
      // meet there: no gap) and two parallel surfaces by themselves.
      tile.assign(n, 0);
      const double inv_tile = 1.0 / kTile;
      // A border voxel's tile: that of its own centroid on side 0, that of its first side-0
      // neighbour's on side 1 (so both sides' bands along one stretch of border share tiles).
      const auto tile_of = [&](const Eigen::Vector3f& x) {
        const auto cell = [&](float c) {
          return static_cast<std::uint64_t>(static_cast<std::int64_t>(std::floor(c * inv_tile)) +
                                            (1 << 20)) &
                 0x1fffffu;
        };
        return (cell(x.x()) << 42) | (cell(x.y()) << 21) | cell(x.z());
      };
      // (The tilt partition needs only the border.)
      border_hops(
          tilt ? 0 : kBandMax,
          [&](std::size_t i, std::uint32_t other) {
            tile[i] = tile_of(side[i] == 0 ? vx.centroid[region[i]] : vx.centroid[other]);
          },
          [&](std::uint32_t u, std::uint32_t j) { tile[j] = tile[u]; });
      tiles.clear();
      for (const std::uint32_t u : stack)
        if (hop[u] >= kBandMin)
          tiles[tile[u]][side[u]].add((vx.centroid[region[u]] - origin).cast<double>(),
                                      vx.normal[region[u]].cast<double>());
      struct TileFit {
        PlaneFit f[2];
        bool ok = false;
      };
      std::unordered_map<std::uint64_t, TileFit> fits;
      for (const auto& [key, t] : tiles) {
        TileFit& tf = fits[key];
        tf.ok = std::min(t[0].m, t[1].m) >= kMinTileVoxels;
        if (!tf.ok) continue;
        tf.f[0] = t[0].fit();
        tf.f[1] = t[1].fit();
        bandm += std::min(t[0].m, t[1].m);
      }
      const PlaneFit ws[2] = {sides[0].fit(), sides[1].fit()};
      const double whole_cos = std::abs(ws[0].normal.dot(ws[1].normal));
      // The gap between the two sides' planes at the border: at the midpoint x of every border
      // pair whose tile has both fits, the height of side 1's plane over side 0's along the
      // region's normal (about 0 for a bend or a curved surface; the step for two parallel
      // surfaces). sa n0 . (x - m0) is x's height above side 0's plane, -sb n1 . (x - m1) side 1's
      // plane's height above x.
      double sum = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        if (side[i] != 0) continue;
        const auto it = fits.find(tile[i]);
        if (it == fits.end() || !it->second.ok) continue;
        const PlaneFit* fs = it->second.f;
        const double sa = fs[0].normal.dot(f.normal) < 0.0 ? -1.0 : 1.0;
        const double sb = fs[1].normal.dot(f.normal) < 0.0 ? -1.0 : 1.0;
        const std::uint32_t v = region[i];
        const Eigen::Vector3d xa = (vx.centroid[v] - origin).cast<double>();
        for (std::uint32_t k = vx.nb_begin[v]; k < vx.nb_begin[v + 1]; ++k) {
          const std::int32_t j = local[vx.nb[k]];
          if (j < 0 || side[static_cast<std::size_t>(j)] != 1) continue;
          const Eigen::Vector3d x = 0.5 * (xa + (vx.centroid[vx.nb[k]] - origin).cast<double>());
          sum += sa * fs[0].normal.dot(x - fs[0].mean) - sb * fs[1].normal.dot(x - fs[1].mean);
          ++pairs;
        }
      }
      if (pairs > 0) {
        gap = sum / pairs;
      }
      // Layers of one surface (registration error) interleave: most voxels of the smaller side
      // touch the other side. Two surfaces side by side meet along a border line.
      double touching[2] = {0.0, 0.0};
      for (std::size_t i = 0; i < n; ++i)
        if (hop[i] == 0) touching[side[i]] += 1.0;
      const int small_side = sides[0].m <= sides[1].m ? 0 : 1;
      const double share = touching[small_side] / sides[small_side].m;
      // A gap above kMaxGapPerTau tau(d) at the region's mean depth is the sensor's (terraces of
      // the disparity quantization and registration layers of far walls), not a 1-2 cm step
      // between two faces.
      double dsum = 0.0;
      for (std::uint32_t v : region) dsum += vx.depth[v];
      const double dm = dsum / static_cast<double>(n);
      const double max_gap = kMaxGapPerTau * tau(static_cast<float>(dm));
      if (tilt) {
        // A band of normals blurred by a crease next to the region: the two sides' mean voxel
        // normals at least voxel_split_tilt_deg apart, while the smaller side's centroids lie on
        // the larger side's plane (within tau(d) on average: only a strong bend fails this; the
        // narrowness guard does most of the work). The border: the voxels of each side touching
        // the other, at least kMinBorderPairs on the side with fewer.
        const int big = 1 - small_side;
        const bool normals = sides[0].nsum.norm() > 0.0 && sides[1].nsum.norm() > 0.0;
        const double cos_tilt =
            normals ? sides[0].nsum.normalized().dot(sides[1].nsum.normalized()) : 1.0;
        double off = 0.0;
        for (std::size_t i = 0; i < n; ++i)
          if (side[i] == small_side) off += ws[big].normal.dot(xs[i] - ws[big].mean);
        off /= sides[small_side].m;
        const double border = std::min(touching[0], touching[1]);
        split = cos_tilt <= std::cos(params.voxel_split_tilt_deg * M_PI / 180) &&
                std::abs(off) <= tau(static_cast<float>(dm)) && border >= kMinBorderPairs &&
                share >= kMinBandTouchingShare;
      } else {
        split = gap <= max_gap && share <= kMaxTouchingShare && whole_cos >= cos_parallel &&
                pairs >= kMinBorderPairs && bandm >= static_cast<double>(kMinSideVoxels) &&
                gap >= min_gap;
      }
    } else {
      split = false;
    }
    for (std::uint32_t v : region) local[v] = -1;
    out.split = split;
    if (!split) out = Decision{};
    return out;
  };
  const auto test_region = [&](const std::vector<std::uint32_t>& region, Scratch& sc) {
    Decision d = analyse(region, sc, Partition::step);
    if (!d.split && params.voxel_split_cut_smoothness > 0.0)
      d = analyse(region, sc, Partition::cut);
    if (!d.split && params.voxel_split_tilt_deg > 0.0) d = analyse(region, sc, Partition::tilt);
    if (!d.split && params.voxel_split_crease_deg > 0.0) d = analyse(region, sc, Partition::crease);
    return d;
  };
  // The regions grown are tested in parallel (the test reads only the voxels and the region), in
  // `threads` parts of about equal voxel counts; the splits are applied in the regions' order, so
  // the output does not depend on the number of threads. Sides are tested again afterwards.
  const std::size_t first = work.size();
  std::vector<Decision> decided(first);
  {
    std::size_t total = 0;
    for (const Work& wk : work) total += wk.voxels.size();
    const auto parts = static_cast<std::size_t>(std::max(1, params.threads));
    std::vector<std::size_t> bound(parts + 1, first);
    bound[0] = 0;
    std::size_t acc = 0, part = 1;
    for (std::size_t w = 0; w < first && part < parts; ++w) {
      acc += work[w].voxels.size();
      if (acc * parts >= total * part) bound[part++] = w + 1;
    }
    parallel_for(parts, params.threads, 1, [&](std::size_t pb, std::size_t pe) {
      Scratch sc;
      sc.local.assign(nv, -1);
      for (std::size_t pt = pb; pt < pe; ++pt)
        for (std::size_t w = bound[pt]; w < bound[pt + 1]; ++w)
          decided[w] = test_region(work[w].voxels, sc);
    });
  }
  Scratch seq;
  seq.local.assign(nv, -1);
  std::vector<std::int32_t>& local = seq.local;
  for (std::size_t w = 0; w < work.size(); ++w) {
    // (work grows while it is walked: copy what is needed.)
    Decision d = w < first ? std::move(decided[w]) : test_region(work[w].voxels, seq);
    if (!d.split) continue;
    const std::vector<std::uint32_t> region = work[w].voxels;
    const std::int32_t rank = work[w].rank;
    const int depth = work[w].depth;
    const std::size_t n = region.size();
    for (std::size_t i = 0; i < n; ++i) local[region[i]] = static_cast<std::int32_t>(i);
    const std::vector<std::uint8_t>& side = d.side;
    const std::vector<std::int32_t>& comp = d.comp;
    std::vector<std::vector<std::uint32_t>>& comp_voxels = d.comp_voxels;
    std::vector<std::int32_t> comp_rank(comp_voxels.size(), kNone);
    {
      // The first component (holding the region's first voxel) keeps the rank, the others get
      // new ranks in order of their first voxel.
      for (std::size_t c = 0; c < comp_rank.size(); ++c) comp_rank[c] = c == 0 ? rank : num_ranks++;
      // A region that is itself a side of an earlier split: each new piece stays apart from
      // whatever that side was kept apart from (the first piece keeps the rank, and its pairs).
      for (std::size_t c = 1; c < comp_voxels.size(); ++c)
        if (comp_voxels[c].size() >= kMinSideVoxels)
          inherit_apart(apart, static_cast<std::uint32_t>(rank),
                        static_cast<std::uint32_t>(comp_rank[c]));
      // Adjacent components of opposite sides, both of at least kMinSideVoxels voxels, are kept
      // apart.
      std::vector<std::uint64_t> seen;
      for (std::size_t i = 0; i < n; ++i) {
        if (side[i] != 0) continue;
        const auto ci = static_cast<std::size_t>(comp[i]);
        if (comp_voxels[ci].size() < kMinSideVoxels) continue;
        const std::uint32_t v = region[i];
        for (std::uint32_t k = vx.nb_begin[v]; k < vx.nb_begin[v + 1]; ++k) {
          const std::int32_t j = local[vx.nb[k]];
          if (j < 0 || side[static_cast<std::size_t>(j)] != 1) continue;
          const auto cj = static_cast<std::size_t>(comp[static_cast<std::size_t>(j)]);
          if (comp_voxels[cj].size() < kMinSideVoxels) continue;
          seen.push_back((static_cast<std::uint64_t>(ci) << 32) | cj);
        }
      }
      std::sort(seen.begin(), seen.end());
      seen.erase(std::unique(seen.begin(), seen.end()), seen.end());
      for (std::uint64_t key : seen)
        apart.emplace_back(static_cast<std::uint32_t>(comp_rank[key >> 32]),
                           static_cast<std::uint32_t>(comp_rank[key & 0xffffffffu]));
      for (std::size_t c = 0; c < comp_voxels.size(); ++c) {
        for (std::uint32_t v : comp_voxels[c]) label[v] = comp_rank[c];
        if (depth + 1 < kMaxDepth && comp_voxels[c].size() >= 2 * kMinSideVoxels)
          work.push_back({std::move(comp_voxels[c]), comp_rank[c], depth + 1});
      }
    }
    for (std::uint32_t v : region) local[v] = -1;
  }
  return apart;
}

/// Merges adjacent segments whose plane fits agree, whose shared border is smooth and step-free
/// and whose colours match and do not jump across it (voxel_merge_colour_jump); returns the
/// union-find parent array over ranks (roots are the earliest rank).
std::vector<std::uint32_t> merge_segments(const Voxels& vx, const std::vector<std::int32_t>& label,
                                          int num_ranks, const SegmentationParams& params,
                                          const Tolerance& tau, const Eigen::Vector3f& origin,
                                          const RankPairs& apart = {}) {
  const auto nr = static_cast<std::size_t>(num_ranks);
  std::vector<std::uint32_t> parent(nr);
  std::iota(parent.begin(), parent.end(), 0u);
  if (!(params.voxel_merge_angle_deg > 0.0)) return parent;
  std::vector<PlaneSums> sums(nr);
  const double jump = params.voxel_merge_colour_jump;
  const bool colour = !vx.colour.empty() && (params.voxel_merge_colour_distance > 0.0 ||
                                             params.voxel_merge_chroma_distance > 0.0 ||
                                             params.voxel_merge_colour_ratio > 0.0 || jump > 0.0);
  std::vector<Eigen::Vector3d> colour_sum(colour ? nr : 0, Eigen::Vector3d::Zero());
  for (std::size_t c = 0; c < vx.size(); ++c) {
    if (label[c] == kNone) continue;
    const auto l = static_cast<std::size_t>(label[c]);
    sums[l].add((vx.centroid[c] - origin).cast<double>(), vx.normal[c].cast<double>());
    if (colour) colour_sum[l] += vx.colour[c].cast<double>();
  }
  struct Contact {
    int pairs = 0;
    int touch[2] = {0, 0};  ///< voxels of the lower / higher rank that touch the other segment
    double step = 0.0, dot = 0.0, tol = 0.0;
    /// Sums over the pairs of (lower-rank voxel - higher-rank voxel) and of both normals (the
    /// region step test, voxel_merge_region_step).
    Eigen::Vector3d diff = Eigen::Vector3d::Zero(), nsum = Eigen::Vector3d::Zero();
    /// Sum over the pairs of (lower-rank voxel's colour - higher-rank voxel's colour): the colour
    /// jump test (voxel_merge_colour_jump).
    Eigen::Vector3d colour_step = Eigen::Vector3d::Zero();
  };
  std::unordered_map<std::uint64_t, Contact> contacts;
  for (std::size_t s = 0; s < vx.size(); ++s) {
    const std::int32_t a = label[s];
    for (std::uint32_t k = vx.nb_begin[s]; k < vx.nb_begin[s + 1]; ++k) {
      const std::uint32_t t = vx.nb[k];
      const std::int32_t b = label[t];
      if (t <= s || a == b || a == kNone || b == kNone) continue;
      const std::uint64_t key = unordered_pair_key(a, b);
      const Eigen::Vector3f dx = vx.centroid[t] - vx.centroid[s];
      Contact& c = contacts[key];
      ++c.pairs;
      c.step += 0.5 * (std::abs(vx.normal[s].dot(dx)) + std::abs(vx.normal[t].dot(dx)));
      c.dot += vx.normal[s].dot(vx.normal[t]);
      c.tol += 0.5 * (tau(vx.depth[s]) + tau(vx.depth[t]));
      const Eigen::Vector3d d = a < b ? dx.cast<double>() : Eigen::Vector3d(-dx.cast<double>());
      c.diff -= d;
      c.nsum += (vx.normal[s] + vx.normal[t]).cast<double>();
      if (colour) {
        const Eigen::Vector3d dc = (vx.colour[s] - vx.colour[t]).cast<double>();
        c.colour_step += a < b ? dc : Eigen::Vector3d(-dc);
      }
    }
  }
  // Layers of one surface (voxel_layer_overlap): the voxels of each segment that touch the other.
  const double layer_overlap = params.voxel_layer_overlap;
  if (layer_overlap > 0.0) {
    std::int32_t seen[26];
    for (std::size_t s = 0; s < vx.size(); ++s) {
      const std::int32_t a = label[s];
      if (a == kNone) continue;
      int ns = 0;
      for (std::uint32_t k = vx.nb_begin[s]; k < vx.nb_begin[s + 1]; ++k) {
        const std::int32_t b = label[vx.nb[k]];
        if (b == kNone || b == a || std::find(seen, seen + ns, b) != seen + ns) continue;
        seen[ns++] = b;
        const std::uint64_t key = unordered_pair_key(a, b);
        const auto it = contacts.find(key);
        if (it != contacts.end()) ++it->second.touch[a < b ? 0 : 1];
      }
    }
  }
  // Overlapping layers: the smaller segment (at least kLayerMinVoxels voxels) touches the other
  // with at least layer_overlap of its voxels, kLayerPairsPerVoxel voxel pairs per touching voxel
  // (a border line has 1-3), and the mean step is below kLayerStep tau (the layers' offset).
  constexpr double kLayerMinVoxels = 100.0, kLayerPairsPerVoxel = 3.0, kLayerStep = 2.5;
  auto layered = [&](std::uint64_t key, const Contact& c) {
    if (!(layer_overlap > 0.0) || c.step > kLayerStep * c.tol) return false;
    const PlaneSums& lo = sums[key >> 32];
    const PlaneSums& hi = sums[key & 0xffffffffu];
    if (std::min(lo.m, hi.m) < kLayerMinVoxels) return false;
    if (c.pairs < kLayerPairsPerVoxel * (c.touch[0] + c.touch[1])) return false;
    const double share = lo.m < hi.m ? c.touch[0] / lo.m : c.touch[1] / hi.m;
    return share >= layer_overlap;
  };
  // Candidate borders: at least kMinPairs voxel pairs, smooth on average and step-free (or the
  // overlap of two layers).
  constexpr int kMinPairs = 3;
  // A merge needs the mean step across the border below half of tau (growth's own test is
  // per pair, at tau): fragments of one surface meet without a step, a board on a wall does not.
  constexpr double kMergeStep = 0.5;
  const double cos_local = std::cos(params.voxel_local_angle_deg * M_PI / 180);
  const double cos_merge = std::cos(params.voxel_merge_angle_deg * M_PI / 180);
  // The region step test: the mean offset of the two sides along the border's mean normal, over
  // borders of at least kRegionMinPairs pairs (shorter ones are too noisy to judge).
  const double region_step = params.voxel_merge_region_step;
  constexpr int kRegionMinPairs = 20;
  auto region_stepped = [&](const Contact& c) {
    if (!(region_step > 0.0) || c.pairs < kRegionMinPairs || !(c.nsum.norm() > 0.0)) return false;
    return std::abs(c.nsum.normalized().dot(c.diff)) / c.pairs > region_step;
  };
  // The colour jump test (voxel_merge_colour_jump): two segments of at least kJumpMinVoxels
  // voxels whose mean colours are at least kJumpMinDistance apart, along a border of at least
  // kJumpMinPairs pairs across which the colour steps, on average along the line between the two
  // means, by at least `jump` of their distance: an edge between two things, not light changing
  // over one surface (where the growth stopped because the colour had drifted from the region's
  // mean, and neighbours across the border are alike).
  constexpr double kJumpMinVoxels = 500.0, kJumpMinDistance = 16.0;
  constexpr int kJumpMinPairs = 50;
  auto colour_edge = [&](std::uint64_t key, const Contact& c) {
    if (!colour || !(jump > 0.0) || c.pairs < kJumpMinPairs) return false;
    const PlaneSums& lo = sums[key >> 32];
    const PlaneSums& hi = sums[key & 0xffffffffu];
    if (std::min(lo.m, hi.m) < kJumpMinVoxels) return false;
    const Eigen::Vector3d d = colour_sum[key >> 32] / lo.m - colour_sum[key & 0xffffffffu] / hi.m;
    const double distance = d.norm();
    return distance >= kJumpMinDistance &&
           c.colour_step.dot(d) / (distance * c.pairs) >= jump * distance;
  };
  std::vector<std::pair<std::uint64_t, int>> candidates;
  for (const auto& [key, c] : contacts) {
    if (c.pairs < kMinPairs || c.dot < cos_local * c.pairs) continue;
    if (c.step > kMergeStep * c.tol) {
      if (!layered(key, c)) continue;
    } else if (region_stepped(c)) {
      continue;
    }
    if (colour_edge(key, c)) continue;
    candidates.emplace_back(key, c.pairs);
  }
  // Longest borders first; ties by the key so that the order is fixed.
  std::sort(candidates.begin(), candidates.end(), [](const auto& x, const auto& y) {
    return x.second != y.second ? x.second > y.second : x.first < y.first;
  });
  for (bool changed = true; changed;) {
    changed = false;
    for (const auto& [key, pairs] : candidates) {
      std::uint32_t ra = find_root(parent, static_cast<std::uint32_t>(key >> 32));
      std::uint32_t rb = find_root(parent, static_cast<std::uint32_t>(key & 0xffffffffu));
      if (ra == rb) continue;
      const PlaneFit fa = sums[ra].fit(), fb = sums[rb].fit();
      if (fa.normal.dot(fb.normal) < cos_merge) continue;
      if (colour) {
        if (!merge_colours_match(params, colour_sum[ra] / sums[ra].m, colour_sum[rb] / sums[rb].m))
          continue;
      }
      if (!apart.empty() && kept_apart(parent, apart, ra, rb)) continue;  // voxel_split_step
      if (rb < ra) std::swap(ra, rb);
      parent[rb] = ra;
      sums[ra].add(sums[rb]);
      if (colour) colour_sum[ra] += colour_sum[rb];
      changed = true;
    }
  }
  return parent;
}

/// The leftover merge (SegmentationParams::voxel_leftover_size, voxel_leftover_ratio), smallest
/// segments first: a segment with fewer than voxel_leftover_size points joins the adjacent
/// segment (at least kMinPairs voxel pairs of border) with which it shares the longest border,
/// among those whose mean colour is within the merge pass's colour, chroma and brightness ratio
/// limits (merge_colours_match) and that are either large with all the leftovers that join them
/// together at most 1 / voxel_leftover_ratio of their own size (so a wrong merge cannot spoil
/// them) or small themselves with a union still below voxel_leftover_size (so fragments of one
/// small thing gather without growing past the limit). Sizes, colours and borders are updated
/// as segments join. With voxel_leftover_gap, a leftover that joins no adjacent segment may join,
/// under the same colour tests and caps, a segment whose voxels lie within the gap and whose
/// surface it continues (the surface test below): a piece of one surface cut off by an occlusion
/// shadow. With voxel_leftover_flush_size, a leftover may also join an adjacent segment whose
/// surface it continues whatever their colours and the caps, as long as their union stays below
/// that size. Returns the union-find parent array over ranks.
std::vector<std::uint32_t> merge_leftovers(const Voxels& vx, const std::vector<std::int32_t>& label,
                                           int num_ranks, const SegmentationParams& params,
                                           const Tolerance& tau, const RankPairs& apart = {}) {
  const auto nr = static_cast<std::size_t>(num_ranks);
  std::vector<std::uint32_t> parent(nr);
  std::iota(parent.begin(), parent.end(), 0u);
  const std::int64_t limit = params.voxel_leftover_size;
  if (limit <= 0) return parent;
  const double ratio = params.voxel_leftover_ratio;
  const double surface_ratio = params.voxel_leftover_surface_ratio;
  const double gap = params.voxel_leftover_gap;
  const std::int64_t flush_size = params.voxel_leftover_flush_size;
  // The surface test (voxel_leftover_surface_ratio, _gap, _flush_size) needs the plane sums.
  const bool planes = surface_ratio > 0.0 || gap > 0.0 || flush_size > 0;
  std::vector<std::int64_t> points(nr, 0);
  std::vector<double> voxels(nr, 0.0);
  const bool colour = !vx.colour.empty();
  std::vector<Eigen::Vector3d> colour_sum(colour ? nr : 0, Eigen::Vector3d::Zero());
  // Sums of the voxel normals, centroids (relative to vx.centroid[0]) and depths (the surface
  // test).
  std::vector<Eigen::Vector3d> normal_sum(planes ? nr : 0, Eigen::Vector3d::Zero()),
      centroid_sum(planes ? nr : 0, Eigen::Vector3d::Zero());
  std::vector<double> depth_sum(planes ? nr : 0, 0.0);
  const Eigen::Vector3f origin = vx.centroid[0];
  for (std::size_t c = 0; c < vx.size(); ++c) {
    if (label[c] == kNone) continue;
    const auto l = static_cast<std::size_t>(label[c]);
    points[l] += vx.count[c];
    voxels[l] += 1.0;
    if (colour) colour_sum[l] += vx.colour[c].cast<double>();
    if (planes) {
      normal_sum[l] += vx.normal[c].cast<double>();
      centroid_sum[l] += (vx.centroid[c] - origin).cast<double>();
      depth_sum[l] += vx.depth[c];
    }
  }
  // Borders from each small segment to its neighbours, sorted by neighbour: voxel pairs and (for
  // the surface test) the sums of the neighbour's voxel centroids and normals over them.
  struct Border {
    std::uint32_t to = 0;
    int pairs = 0;
    Eigen::Vector3d xsum = Eigen::Vector3d::Zero(), nsum = Eigen::Vector3d::Zero();
    bool operator<(const Border& o) const { return to < o.to; }
  };
  auto collect = [&](std::unordered_map<std::uint64_t, Border>& pairs, std::int32_t a,
                     std::uint32_t t) {
    const std::int32_t b = label[t];
    if (b == kNone || a == b) return;
    Border& bd = pairs[pair_key(a, b)];
    bd.to = static_cast<std::uint32_t>(b);
    ++bd.pairs;
    if (planes) {
      bd.xsum += (vx.centroid[t] - origin).cast<double>();
      bd.nsum += vx.normal[t].cast<double>();
    }
  };
  auto gather = [&](std::unordered_map<std::uint64_t, Border>& pairs) {
    std::vector<std::vector<Border>> out(nr);
    for (const auto& [key, bd] : pairs) out[key >> 32].push_back(bd);
    for (auto& b : out) std::sort(b.begin(), b.end());
    return out;
  };
  std::vector<std::vector<Border>> border, near;
  {
    std::unordered_map<std::uint64_t, Border> pairs;
    for (std::size_t s = 0; s < vx.size(); ++s) {
      const std::int32_t a = label[s];
      if (a == kNone || points[static_cast<std::size_t>(a)] >= limit) continue;
      for (std::uint32_t k = vx.nb_begin[s]; k < vx.nb_begin[s + 1]; ++k)
        collect(pairs, a, vx.nb[k]);
    }
    border = gather(pairs);
  }
  if (gap > 0.0) {
    // Voxel pairs within the gap (centroid distance), from each small segment to the others.
    std::unordered_map<std::uint64_t, Border> pairs;
    for_each_voxel_within(
        vx, label, gap, [&](std::int32_t a) { return points[static_cast<std::size_t>(a)] < limit; },
        [&](std::int32_t a, std::uint32_t t) { collect(pairs, a, t); });
    near = gather(pairs);
  }
  const double cos_surface = std::cos(params.voxel_local_angle_deg * M_PI / 180);
  std::vector<std::uint32_t> order;
  for (std::size_t r = 0; r < nr; ++r)
    if (points[r] > 0 && points[r] < limit) order.push_back(static_cast<std::uint32_t>(r));
  std::stable_sort(order.begin(), order.end(),
                   [&](std::uint32_t a, std::uint32_t b) { return points[a] < points[b]; });
  // What each large segment had before the merge and what has joined it since: all leftovers
  // that join one segment together stay below 1 / ratio of it.
  const std::vector<std::int64_t> own = points;
  std::vector<std::int64_t> joined(nr, 0);
  // Members of each small root (for its border); a root that reaches the limit stops merging.
  std::vector<std::vector<std::uint32_t>> members(nr);
  for (std::uint32_t r : order) members[r].push_back(r);
  constexpr int kMinPairs = 3;
  auto colours_match = [&](std::uint32_t ra, std::uint32_t rb) {
    return !colour ||
           merge_colours_match(params, colour_sum[ra] / voxels[ra], colour_sum[rb] / voxels[rb]);
  };
  // The borders of root ra's members, by neighbour root.
  auto borders_of = [&](std::uint32_t ra, const std::vector<std::vector<Border>>& from,
                        std::vector<Border>& to) {
    to.clear();
    for (std::uint32_t m : members[ra])
      for (const Border& bd : from[m]) {
        Border b = bd;
        b.to = find_root(parent, bd.to);
        if (b.to != ra) to.push_back(b);
      }
    std::sort(to.begin(), to.end());
  };
  std::vector<Border> to;
  for (std::uint32_t r : order) {
    const std::uint32_t ra = find_root(parent, r);
    if (ra != r || points[ra] >= limit) continue;
    std::uint32_t best = ra;
    Eigen::Vector3d na = Eigen::Vector3d::Zero(), xa = Eigen::Vector3d::Zero();
    double tau_a = 0.0;
    if (planes) {
      na = normal_sum[ra].normalized();
      xa = centroid_sum[ra] / voxels[ra];
      tau_a = tau(static_cast<float>(depth_sum[ra] / voxels[ra]));
    }
    // The leftover continues rb's surface where they meet: its normal agrees with rb's border
    // voxels' and its centroid lies on their plane (and they on its own).
    auto continues = [&](Eigen::Vector3d xb, Eigen::Vector3d nb, int n) {
      xb /= n;
      nb.normalize();
      return na.dot(nb) > cos_surface && std::abs(nb.dot(xa - xb)) < tau_a &&
             std::abs(na.dot(xa - xb)) < tau_a;
    };
    // Pass 0: adjacent segments; pass 1 (voxel_leftover_gap, when pass 0 found none): segments
    // within the gap whose surface the leftover continues.
    for (int pass = 0; pass < (gap > 0.0 ? 2 : 1) && best == ra; ++pass) {
      borders_of(ra, pass == 0 ? border : near, to);
      int best_pairs = kMinPairs - 1;
      for (std::size_t i = 0; i < to.size();) {
        const std::uint32_t rb = to[i].to;
        int n = 0;
        Eigen::Vector3d xb = Eigen::Vector3d::Zero(), nb = Eigen::Vector3d::Zero();
        for (; i < to.size() && to[i].to == rb; ++i) {
          n += to[i].pairs;
          if (planes) {
            xb += to[i].xsum;
            nb += to[i].nsum;
          }
        }
        if (n <= best_pairs || points[rb] < points[ra]) continue;
        if (!apart.empty() && kept_apart(parent, apart, ra, rb)) continue;  // voxel_split_step
        const bool large = points[rb] >= limit;
        const bool cm = colours_match(ra, rb);
        const bool surface = cm && surface_ratio > 0.0 && continues(xb, nb, n);
        if (pass == 1 && (!cm || !continues(xb, nb, n))) continue;
        const double cap = surface ? surface_ratio : ratio;
        bool ok = cm;
        if (large &&
            static_cast<double>(own[rb]) < cap * static_cast<double>(joined[rb] + points[ra]))
          ok = false;
        if (!large && !surface && points[ra] + points[rb] >= limit) ok = false;
        // A flush fragment (voxel_leftover_flush_size): it continues rb's surface, whatever the
        // colours (books of one row, the pieces of one board), and the union stays small.
        if (!ok && flush_size > 0 && pass == 0 && points[ra] + points[rb] < flush_size &&
            continues(xb, nb, n))
          ok = true;
        if (!ok) continue;
        best = rb;
        best_pairs = n;
      }
    }
    if (best == ra) continue;
    parent[ra] = best;
    if (points[best] >= limit) joined[best] += points[ra];
    points[best] += points[ra];
    voxels[best] += voxels[ra];
    if (colour) colour_sum[best] += colour_sum[ra];
    if (planes) {
      normal_sum[best] += normal_sum[ra];
      centroid_sum[best] += centroid_sum[ra];
      depth_sum[best] += depth_sum[ra];
    }
    if (points[best] < limit)
      members[best].insert(members[best].end(), members[ra].begin(), members[ra].end());
  }
  return parent;
}

/// Session 14, the colour split (SegmentationParams::voxel_colour_split): a segment made of two
/// things of two colours that no geometry separates (a rail flush under a leg panel, a chair's
/// frame around its back, a board on a wall of a nearby colour) is cut in two. Each segment of at
/// least 2 x kMinSideVoxels voxels: two-means of its voxels' mean colours (RGB, weighted by
/// points), started from the sign along the principal axis of their scatter (at most kRounds
/// rounds). The two-means sides' means must be at least voxel_colour_split apart and at least
/// kMinSeparation times the RMS scatter of the voxels about their side's mean (two colours, not
/// one colour's texture). Then the voxels off their side's largest connected piece
/// (26-neighbourhood within the segment) go to the other side, at most kMaxFragmentShare of the
/// segment's voxels in all; each side must then have at least kMinSideVoxels voxels and
/// voxel_min_segment_size points, and the colour must jump across the border (the mean
/// difference of adjacent voxels of the two sides, along the line between the two-means means,
/// at least kMinJump of their distance: an edge, not a gradient of light). The sides are tested
/// again (kMaxDepth levels). Each side stays apart (`apart`, for the segment cap) from the other
/// and from whatever the segment was kept apart from. No merge pass runs after it.
/// Session 15 (voxel_colour_split_chroma): when the RGB two-means fails its distance or scatter
/// test, the same two-means and tests are made on the voxels' scaled_chroma, with
/// voxel_colour_split_chroma for the distance and kMaxChromaFragmentShare for the fragments. (A
/// segment whose RGB sides pass those two tests but fail a later one is not tried in chroma.)
void split_colours(const Voxels& vx, const SegmentationParams& params,
                   std::vector<std::int32_t>& label, int& num_ranks, RankPairs& apart) {
  const double min_distance = params.voxel_colour_split;
  if (!(min_distance > 0.0) || vx.colour.empty()) return;
  const double min_chroma = params.voxel_colour_split_chroma;
  constexpr double kMinSeparation = 3.0;      // the means' distance / the within-side RMS scatter
  constexpr double kMinJump = 0.4;            // the border's mean jump / the means' distance
  constexpr double kMaxFragmentShare = 0.05;  // voxels off their side's largest piece
  constexpr double kMaxChromaFragmentShare = 0.10;  // the same in chroma (noisier)
  constexpr std::size_t kMinSideVoxels = 30;
  constexpr int kRounds = 10;  // two-means rounds
  constexpr int kMaxDepth = 2;
  const std::size_t nv = vx.size();
  const auto nr = static_cast<std::size_t>(num_ranks);
  struct Work {
    std::vector<std::uint32_t> voxels;
    std::int32_t rank = 0;
    int depth = 0;
  };
  std::vector<Work> work(nr);
  for (std::size_t c = 0; c < nv; ++c)
    if (label[c] != kNone)
      work[static_cast<std::size_t>(label[c])].voxels.push_back(static_cast<std::uint32_t>(c));
  for (std::size_t r = 0; r < nr; ++r) work[r].rank = static_cast<std::int32_t>(r);
  std::vector<std::int32_t> local(nv, -1);
  std::vector<std::uint8_t> side;
  std::vector<std::int32_t> comp;
  std::vector<std::vector<std::uint32_t>> pieces;
  std::vector<std::uint32_t> stack;
  std::vector<Eigen::Vector3d> colours;  // of the region's voxels, in the two-means' space
  for (std::size_t w = 0; w < work.size(); ++w) {
    if (work[w].voxels.size() < 2 * kMinSideVoxels) continue;
    // (work grows while it is walked: take what is needed.)
    const std::vector<std::uint32_t> region = std::move(work[w].voxels);
    const std::int32_t rank = work[w].rank;
    const int depth = work[w].depth;
    const std::size_t n = region.size();
    bool in_chroma = false;  // the space of the two-means: RGB, or scaled_chroma
    const auto take_colours = [&] {
      colours.resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d c = vx.colour[region[i]].cast<double>();
        colours[i] = in_chroma ? scaled_chroma(c) : c;
      }
    };
    const auto colour_of = [&](std::size_t i) -> const Eigen::Vector3d& { return colours[i]; };
    const auto weight_of = [&](std::size_t i) { return static_cast<double>(vx.count[region[i]]); };
    Eigen::Vector3d mu[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    double mass[2] = {0.0, 0.0};
    const auto side_means = [&] {
      mu[0] = mu[1] = Eigen::Vector3d::Zero();
      mass[0] = mass[1] = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        mu[side[i]] += weight_of(i) * colour_of(i);
        mass[side[i]] += weight_of(i);
      }
      if (!(mass[0] > 0.0) || !(mass[1] > 0.0)) return false;
      mu[0] /= mass[0];
      mu[1] /= mass[1];
      return true;
    };
    // Two-means in the current space, and whether its two sides are two colours at least
    // `at_least` apart.
    double distance = 0.0;
    const auto two_colours = [&](double at_least) {
      // The start: the sign along the principal axis of the weighted scatter.
      double m = 0.0;
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (std::size_t i = 0; i < n; ++i) {
        m += weight_of(i);
        mean += weight_of(i) * colour_of(i);
      }
      mean /= m;
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d d = colour_of(i) - mean;
        cov += weight_of(i) * d * d.transpose();
      }
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov / m);
      const Eigen::Vector3d axis = solver.eigenvectors().col(2);
      side.assign(n, 0);
      for (std::size_t i = 0; i < n; ++i) side[i] = (colour_of(i) - mean).dot(axis) > 0.0 ? 1 : 0;
      bool split = true;
      for (int round = 0; round < kRounds && split; ++round) {
        split = side_means();
        if (!split) break;
        bool changed = false;
        for (std::size_t i = 0; i < n; ++i) {
          const Eigen::Vector3d c = colour_of(i);
          const std::uint8_t s = (c - mu[1]).squaredNorm() < (c - mu[0]).squaredNorm() ? 1 : 0;
          changed |= s != side[i];
          side[i] = s;
        }
        if (!changed) break;
      }
      // Two colours: the two-means sides' means (taken again for the last assignment) far enough
      // apart, and far apart against the voxels' scatter about them.
      if (split) split = side_means();
      if (split) {
        distance = (mu[1] - mu[0]).norm();
        double scatter = 0.0;
        for (std::size_t i = 0; i < n; ++i)
          scatter += weight_of(i) * (colour_of(i) - mu[side[i]]).squaredNorm();
        scatter = std::sqrt(scatter / m);
        split = distance >= at_least && distance >= kMinSeparation * scatter;
      }
      return split;
    };
    take_colours();
    bool split = two_colours(min_distance);
    if (!split && min_chroma > 0.0) {
      in_chroma = true;
      take_colours();
      split = two_colours(min_chroma);
    }
    for (std::size_t i = 0; i < n; ++i) local[region[i]] = static_cast<std::int32_t>(i);
    if (split) {
      // Pieces of each side; the voxels off their side's largest piece go to the other side.
      side_pieces(vx, region, local, side, comp, pieces, stack);
      std::int32_t largest[2] = {-1, -1};
      for (std::size_t c = 0; c < pieces.size(); ++c) {
        const std::uint8_t sc = side[static_cast<std::size_t>(local[pieces[c].front()])];
        if (largest[sc] < 0 ||
            pieces[c].size() > pieces[static_cast<std::size_t>(largest[sc])].size())
          largest[sc] = static_cast<std::int32_t>(c);
      }
      std::size_t fragments = 0;
      for (std::size_t i = 0; i < n; ++i)
        if (comp[i] != largest[side[i]]) {
          ++fragments;
          side[i] = static_cast<std::uint8_t>(1 - side[i]);
        }
      // Both sides large.
      std::size_t side_voxels[2] = {0, 0};
      double side_points[2] = {0.0, 0.0};
      for (std::size_t i = 0; i < n; ++i) {
        ++side_voxels[side[i]];
        side_points[side[i]] += weight_of(i);
      }
      const auto min_points = static_cast<double>(params.voxel_min_segment_size);
      const double max_fragments = in_chroma ? kMaxChromaFragmentShare : kMaxFragmentShare;
      split = static_cast<double>(fragments) <= max_fragments * static_cast<double>(n) &&
              side_voxels[0] >= kMinSideVoxels && side_voxels[1] >= kMinSideVoxels &&
              side_points[0] >= min_points && side_points[1] >= min_points;
    }
    if (split) {
      // An edge, not a gradient: the colour jumps across the border.
      const Eigen::Vector3d u = (mu[1] - mu[0]) / distance;
      double jump = 0.0;
      std::size_t pairs = 0;
      for (std::size_t i = 0; i < n; ++i) {
        if (side[i] != 0) continue;
        const std::uint32_t v = region[i];
        for (std::uint32_t k = vx.nb_begin[v]; k < vx.nb_begin[v + 1]; ++k) {
          const std::int32_t j = local[vx.nb[k]];
          if (j < 0 || side[static_cast<std::size_t>(j)] != 1) continue;
          jump += (colour_of(static_cast<std::size_t>(j)) - colour_of(i)).dot(u);
          ++pairs;
        }
      }
      split = pairs > 0 && jump / static_cast<double>(pairs) >= kMinJump * distance;
    }
    for (std::uint32_t v : region) local[v] = -1;
    if (!split) continue;
    const std::int32_t other = num_ranks++;
    inherit_apart(apart, static_cast<std::uint32_t>(rank), static_cast<std::uint32_t>(other));
    apart.emplace_back(static_cast<std::uint32_t>(rank), static_cast<std::uint32_t>(other));
    Work sides[2];
    sides[0].rank = rank;
    sides[1].rank = other;
    for (std::size_t i = 0; i < n; ++i) {
      if (side[i] == 1) label[region[i]] = other;
      sides[side[i]].voxels.push_back(region[i]);
    }
    for (Work& sd : sides) {
      sd.depth = depth + 1;
      if (sd.depth < kMaxDepth) work.push_back(std::move(sd));
    }
  }
}

/// Session 22, the texture cut-out (SegmentationParams::voxel_texture_split): a patch of fine
/// texture on a plain surface (a board's writing on a wall, whose voxels' mean colours match the
/// wall's) is cut out of the surface's segment. A voxel's texture is the deviation of its points'
/// brightness (the mean of R, G, B) from the voxel's mean brightness: its own when it has kMinDof
/// degrees of freedom (count - 1), else pooled over it and its neighbours in the segment (the sum
/// of squares over the sum of count - 1; none below kMinDof). Pooling every voxel would spread a
/// patch's texture one voxel out into the plain surface. Each segment of at least 2 x
/// kMinSideVoxels voxels: two-means of the textures (1-D, weighted by points); the two means at
/// least voxel_texture_split apart and kMinSeparation times the RMS scatter about them. The patch
/// is the largest connected piece (26-neighbourhood within the segment) of the textured side with
/// at least kMinSideVoxels voxels and kMinPatchPoints (and voxel_min_segment_size) points. The
/// rest's pieces of at least kMinSideVoxels voxels and voxel_min_segment_size points stay (the
/// piece of most voxels keeps the segment's rank, the others get ranks of their own; if that piece
/// is itself below the size, the segment's rank can end empty); its smaller pieces (at most
/// kMaxRestFragments of the segment's voxels in all) join the patch when they touch it. The rest
/// must hold at least kMinRestRatio times the patch's points (texture on a large plain surface;
/// over more of a thing it is the thing's own: a screen, a keyboard), and the texture must jump
/// across the patch's border (the mean difference of adjacent voxels, at least kMinJump of the
/// means' distance: not a texture that fades in). The patch stays apart from the segment's rank for
/// the segment cap
/// (`apart`, and inherits what the segment was kept apart from); a second large piece of the rest
/// is kept apart from the patch only when the walk over the pieces met the patch first (not
/// fixed). No merge pass follows.
void cut_textured_patches(const Voxels& vx, const SegmentationParams& params,
                          std::vector<std::int32_t>& label, int& num_ranks, RankPairs& apart) {
  const double min_contrast = params.voxel_texture_split;
  if (!(min_contrast > 0.0) || vx.texture_ss.empty()) return;
  constexpr double kMinDof = 6.0;
  constexpr double kMinSeparation = 3.0;
  constexpr double kMinJump = 0.3;
  constexpr double kMinPatchPoints = 1000.0;
  constexpr double kMaxRestFragments = 0.05;
  constexpr double kMinRestRatio = 3.0;
  constexpr std::size_t kMinSideVoxels = 30;
  constexpr int kRounds = 20;
  const auto min_points = static_cast<double>(params.voxel_min_segment_size);
  const std::size_t nv = vx.size();
  const auto nr = static_cast<std::size_t>(num_ranks);
  std::vector<std::vector<std::uint32_t>> members(nr);
  for (std::size_t c = 0; c < nv; ++c)
    if (label[c] != kNone)
      members[static_cast<std::size_t>(label[c])].push_back(static_cast<std::uint32_t>(c));
  std::vector<std::int32_t> local(nv, -1);
  std::vector<std::uint8_t> side;
  std::vector<std::int32_t> comp;
  std::vector<std::vector<std::uint32_t>> pieces;
  std::vector<std::uint32_t> stack;
  std::vector<double> t;
  const auto points_of = [&](const std::vector<std::uint32_t>& piece) {
    double pts = 0.0;
    for (std::uint32_t v : piece) pts += vx.count[v];
    return pts;
  };
  for (std::size_t r = 0; r < nr; ++r) {
    const std::vector<std::uint32_t>& region = members[r];
    const std::size_t n = region.size();
    if (n < 2 * kMinSideVoxels) continue;
    // A pooled texture is at most the largest of its voxels' own (an RMS), so the textured side's
    // mean can reach min_contrast only if some voxel's own texture does: most segments stop here.
    double most = 0.0;
    for (std::uint32_t v : region)
      if (vx.count[v] >= 2) most = std::max(most, vx.texture_ss[v] / (vx.count[v] - 1.0));
    if (most < min_contrast * min_contrast) continue;
    for (std::size_t i = 0; i < n; ++i) local[region[i]] = static_cast<std::int32_t>(i);
    const auto weight_of = [&](std::size_t i) { return static_cast<double>(vx.count[region[i]]); };
    t.assign(n, std::numeric_limits<double>::quiet_NaN());
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint32_t v = region[i];
      const double own_dof = vx.count[v] - 1.0;
      if (own_dof >= kMinDof) {
        t[i] = std::sqrt(vx.texture_ss[v] / own_dof);
        continue;
      }
      double ss = vx.texture_ss[v], dof = own_dof;
      for (std::uint32_t k = vx.nb_begin[v]; k < vx.nb_begin[v + 1]; ++k) {
        if (local[vx.nb[k]] < 0) continue;
        ss += vx.texture_ss[vx.nb[k]];
        dof += vx.count[vx.nb[k]] - 1.0;
      }
      if (dof >= kMinDof) t[i] = std::sqrt(ss / dof);
    }
    // Two-means of the textures (voxels without one take no part).
    double lo = 0.0, hi = 0.0, at = 0.0, m = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isnan(t[i])) {
        at += weight_of(i) * t[i];
        m += weight_of(i);
      }
    bool ok = m > 0.0;
    if (ok) at /= m;
    for (int round = 0; round < kRounds && ok; ++round) {
      double s0 = 0.0, w0 = 0.0, s1 = 0.0, w1 = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        if (std::isnan(t[i])) continue;
        (t[i] > at ? s1 : s0) += weight_of(i) * t[i];
        (t[i] > at ? w1 : w0) += weight_of(i);
      }
      ok = w0 > 0.0 && w1 > 0.0;
      if (!ok) break;
      lo = s0 / w0;
      hi = s1 / w1;
      const double next = 0.5 * (lo + hi);
      if (next == at) break;
      at = next;
    }
    if (ok) {
      double scatter = 0.0;
      for (std::size_t i = 0; i < n; ++i)
        if (!std::isnan(t[i])) {
          const double d = t[i] - (t[i] > at ? hi : lo);
          scatter += weight_of(i) * d * d;
        }
      scatter = std::sqrt(scatter / m);
      ok = hi - lo >= min_contrast && hi - lo >= kMinSeparation * scatter;
    }
    side.assign(n, 0);
    for (std::size_t i = 0; ok && i < n; ++i) side[i] = !std::isnan(t[i]) && t[i] > at ? 1 : 0;
    // The patch: the largest piece of the textured side with at least kMinSideVoxels voxels and
    // kMinPatchPoints points.
    if (ok) {
      side_pieces(vx, region, local, side, comp, pieces, stack);
      std::size_t best = pieces.size();
      for (std::size_t c = 0; c < pieces.size(); ++c)
        if (side[static_cast<std::size_t>(local[pieces[c].front()])] == 1 &&
            pieces[c].size() >= kMinSideVoxels &&
            points_of(pieces[c]) >= std::max(min_points, kMinPatchPoints) &&
            (best == pieces.size() || pieces[c].size() > pieces[best].size()))
          best = c;
      ok = best < pieces.size();
      for (std::size_t i = 0; ok && i < n; ++i)
        side[i] = comp[i] == static_cast<std::int32_t>(best) ? 1 : 0;
    }
    if (ok) {
      // The rest's pieces.
      side_pieces(vx, region, local, side, comp, pieces, stack);
      std::size_t small = 0, large = 0;
      double rest_points = 0.0, patch_points = 0.0;
      for (const std::vector<std::uint32_t>& piece : pieces) {
        const double pts = points_of(piece);
        if (side[static_cast<std::size_t>(local[piece.front()])] == 1) {
          patch_points += pts;
          continue;
        }
        rest_points += pts;
        if (piece.size() >= kMinSideVoxels && pts >= min_points)
          ++large;
        else
          small += piece.size();
      }
      ok = large >= 1 && static_cast<double>(small) <= kMaxRestFragments * static_cast<double>(n) &&
           rest_points >= kMinRestRatio * patch_points;
    }
    if (ok) {
      // The texture jumps across the patches' border.
      double jump = 0.0;
      std::size_t pairs = 0;
      for (std::size_t i = 0; i < n; ++i) {
        if (side[i] != 0 || std::isnan(t[i])) continue;
        const std::uint32_t v = region[i];
        for (std::uint32_t k = vx.nb_begin[v]; k < vx.nb_begin[v + 1]; ++k) {
          const std::int32_t j = local[vx.nb[k]];
          if (j < 0 || side[static_cast<std::size_t>(j)] != 1 ||
              std::isnan(t[static_cast<std::size_t>(j)]))
            continue;
          jump += t[static_cast<std::size_t>(j)] - t[i];
          ++pairs;
        }
      }
      ok = pairs > 0 && jump / static_cast<double>(pairs) >= kMinJump * (hi - lo);
    }
    if (ok) {
      // The patch's rank (taken when the walk over the pieces first meets it).
      std::int32_t patch = -1;
      const auto patch_rank = [&] {
        if (patch < 0) {
          patch = num_ranks++;
          inherit_apart(apart, static_cast<std::uint32_t>(r), static_cast<std::uint32_t>(patch));
          apart.emplace_back(static_cast<std::uint32_t>(r), static_cast<std::uint32_t>(patch));
        }
        return patch;
      };
      std::size_t largest_rest = pieces.size();
      for (std::size_t c = 0; c < pieces.size(); ++c)
        if (side[static_cast<std::size_t>(local[pieces[c].front()])] == 0 &&
            (largest_rest == pieces.size() || pieces[c].size() > pieces[largest_rest].size()))
          largest_rest = c;
      for (std::size_t c = 0; c < pieces.size(); ++c) {
        std::int32_t to = static_cast<std::int32_t>(r);
        if (side[static_cast<std::size_t>(local[pieces[c].front()])] == 1) {
          for (std::uint32_t v : pieces[c]) label[v] = patch_rank();
          continue;
        }
        if (pieces[c].size() < kMinSideVoxels || points_of(pieces[c]) < min_points) {
          // A small piece of the rest: to the patch if it touches it (else it stays).
          for (std::size_t q = 0; q < pieces[c].size() && to == static_cast<std::int32_t>(r); ++q) {
            const std::uint32_t v = pieces[c][q];
            for (std::uint32_t k = vx.nb_begin[v]; k < vx.nb_begin[v + 1]; ++k) {
              const std::int32_t j = local[vx.nb[k]];
              if (j >= 0 && side[static_cast<std::size_t>(j)] == 1) {
                to = patch_rank();
                break;
              }
            }
          }
        } else if (c != largest_rest) {
          to = num_ranks++;
          inherit_apart(apart, static_cast<std::uint32_t>(r), static_cast<std::uint32_t>(to));
        }
        for (std::uint32_t v : pieces[c]) label[v] = to;
      }
    }
    for (std::uint32_t v : region) local[v] = -1;
  }
}

/// The points of each rank's voxels (dropped voxels, kNone, count for none).
std::vector<std::int64_t> rank_points(const Voxels& vx, const std::vector<std::int32_t>& label,
                                      int num_ranks) {
  std::vector<std::int64_t> points(static_cast<std::size_t>(num_ranks), 0);
  for (std::size_t c = 0; c < vx.size(); ++c)
    if (label[c] != kNone) points[static_cast<std::size_t>(label[c])] += vx.count[c];
  return points;
}

/// The segment cap (SegmentationParams::voxel_max_segments): while more than `cap` segments hold
/// voxels, the join of least risk is made. The risk of segment a joining segment b is the share
/// of b's own points (before the cap's joins) that all of b's joined points would make, a's
/// included: a join can spoil b's purity by at most that much, and pieces of small things are
/// best hidden in big ones. b is a segment that a touches (one voxel pair of the 26-neighbourhood
/// is enough; no plane or colour test), or one within kCapGap of it (voxel centroids; searched
/// from the segments of fewer than kNearSize points before the cap) whose mean colour passes the
/// merge pass's limits and whose surface a continues there: a's mean normal within
/// voxel_local_angle_deg of the mean normal of b's voxels in those pairs, a's centroid within
/// tau(d) (d: a's mean depth) of their plane and their mean within tau(d) of a's. A piece of a wall
/// or a shelf board cut off by an occlusion. Never two sides of a split (`apart`). The queue holds
/// a lower bound of every segment's risk: a popped key is checked against the current risk and
/// queued again when stale, and after each join every segment linked to either side is queued
/// again (its candidates changed). No join of risk above voxel_max_segments_risk is made; then,
/// unless voxel_max_segments_last_resort is false, the queue is rebuilt by cost (the last resort,
/// below) and joins go on until the cap holds. A segment with no candidate stays (the cap can then
/// be missed). Returns the union-find parent array over ranks.
std::vector<std::uint32_t> cap_segments(const Voxels& vx, const std::vector<std::int32_t>& label,
                                        int num_ranks, const SegmentationParams& params,
                                        const Tolerance& tau, const RankPairs& apart) {
  const auto nr = static_cast<std::size_t>(num_ranks);
  std::vector<std::uint32_t> parent(nr);
  std::iota(parent.begin(), parent.end(), 0u);
  const int cap = params.voxel_max_segments;
  if (cap <= 0) return parent;
  std::vector<std::int64_t> points = rank_points(vx, label, num_ranks);
  int live = 0;
  for (std::size_t r = 0; r < nr; ++r) live += points[r] > 0 ? 1 : 0;
  if (live <= cap) return parent;
  constexpr std::int64_t kNearSize = 5000;
  constexpr double kCapGap = 0.06;
  const Eigen::Vector3f origin = vx.centroid[0];
  const bool colour = !vx.colour.empty();
  std::vector<double> voxels(nr, 0.0), depth_sum(nr, 0.0);
  std::vector<Eigen::Vector3d> colour_sum(colour ? nr : 0, Eigen::Vector3d::Zero()),
      normal_sum(nr, Eigen::Vector3d::Zero()), centroid_sum(nr, Eigen::Vector3d::Zero());
  for (std::size_t c = 0; c < vx.size(); ++c) {
    if (label[c] == kNone) continue;
    const auto l = static_cast<std::size_t>(label[c]);
    voxels[l] += 1.0;
    if (colour) colour_sum[l] += vx.colour[c].cast<double>();
    normal_sum[l] += vx.normal[c].cast<double>();
    centroid_sum[l] += (vx.centroid[c] - origin).cast<double>();
    depth_sum[l] += vx.depth[c];
  }
  // Links from each segment to the others: adjacent (voxel pairs of the 26-neighbourhood) or near
  // (voxel pairs within the gap, with the sums of the other segment's voxel centroids and normals
  // over them for the surface test). Each list is kept sorted by (target, near) so that sums do
  // not depend on the hash map's order.
  struct Link {
    std::uint32_t to = 0;
    bool near = false;
    std::int64_t pairs = 0;
    Eigen::Vector3d xsum = Eigen::Vector3d::Zero(), nsum = Eigen::Vector3d::Zero();
  };
  auto by_target = [](const Link& x, const Link& y) {
    return std::tie(x.to, x.near) < std::tie(y.to, y.near);
  };
  std::vector<std::vector<Link>> links(nr);
  auto collect = [&](std::unordered_map<std::uint64_t, Link>& pairs, std::int32_t a,
                     std::uint32_t t, bool near) {
    const std::int32_t b = label[t];
    if (b == kNone || a == b) return;
    Link& lk = pairs[pair_key(a, b)];
    lk.to = static_cast<std::uint32_t>(b);
    lk.near = near;
    ++lk.pairs;
    if (near) {
      lk.xsum += (vx.centroid[t] - origin).cast<double>();
      lk.nsum += vx.normal[t].cast<double>();
    }
  };
  auto add_links = [&](const std::unordered_map<std::uint64_t, Link>& pairs) {
    for (const auto& [key, lk] : pairs) links[key >> 32].push_back(lk);
  };
  {
    std::unordered_map<std::uint64_t, Link> pairs;
    for (std::size_t s = 0; s < vx.size(); ++s) {
      const std::int32_t a = label[s];
      if (a == kNone) continue;
      for (std::uint32_t k = vx.nb_begin[s]; k < vx.nb_begin[s + 1]; ++k)
        collect(pairs, a, vx.nb[k], false);
    }
    add_links(pairs);
  }
  {
    std::unordered_map<std::uint64_t, Link> pairs;
    for_each_voxel_within(
        vx, label, kCapGap,
        [&](std::int32_t a) { return points[static_cast<std::size_t>(a)] < kNearSize; },
        [&](std::int32_t a, std::uint32_t t) { collect(pairs, a, t, true); });
    add_links(pairs);
  }
  // Who links to whom (both directions, by rank; merged as segments join).
  std::vector<std::vector<std::uint32_t>> linked_by(nr);
  for (std::size_t r = 0; r < nr; ++r) {
    std::sort(links[r].begin(), links[r].end(), by_target);
    for (const Link& lk : links[r]) linked_by[lk.to].push_back(static_cast<std::uint32_t>(r));
  }
  auto colours_match = [&](std::uint32_t ra, std::uint32_t rb) {
    return !colour ||
           merge_colours_match(params, colour_sum[ra] / voxels[ra], colour_sum[rb] / voxels[rb]);
  };
  const double cos_surface = std::cos(params.voxel_local_angle_deg * M_PI / 180);
  const std::vector<std::int64_t> own = points;
  std::vector<std::int64_t> joined(nr, 0);
  // ra's links with their targets' roots, merged per (root, near) and sorted (ra's list is
  // replaced by them: it stays short as ra takes joins).
  auto compact = [&](std::uint32_t ra) {
    std::vector<Link>& ls = links[ra];
    for (Link& lk : ls) lk.to = find_root(parent, lk.to);
    std::erase_if(ls, [&](const Link& lk) { return lk.to == ra; });
    std::stable_sort(ls.begin(), ls.end(), by_target);
    std::size_t w = 0;
    for (std::size_t i = 0; i < ls.size(); ++i) {
      if (w > 0 && ls[w - 1].to == ls[i].to && ls[w - 1].near == ls[i].near) {
        ls[w - 1].pairs += ls[i].pairs;
        ls[w - 1].xsum += ls[i].xsum;
        ls[w - 1].nsum += ls[i].nsum;
      } else {
        ls[w++] = ls[i];
      }
    }
    ls.resize(w);
  };
  // The last resort (voxel_max_segments_last_resort) ranks the joins by their cost instead of
  // their risk: the union's points times a weight of 1, plus kLastResortMismatch for mean colours
  // that fail the merge pass's limits, plus kLastResortMismatch for mean normals more than
  // voxel_local_angle_deg apart.
  constexpr double kLastResortMismatch = 3.0;
  bool last_resort = false;
  // ra's host of least risk, or of least cost (ra itself when it has none), and that value.
  auto best_host = [&](std::uint32_t ra, double& risk) {
    compact(ra);
    const std::vector<Link>& ls = links[ra];
    const Eigen::Vector3d na = normal_sum[ra].normalized(), xa = centroid_sum[ra] / voxels[ra];
    const double tau_a = tau(static_cast<float>(depth_sum[ra] / voxels[ra]));
    std::uint32_t best = ra;
    risk = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < ls.size();) {
      const std::uint32_t rb = ls[i].to;
      bool adjacent = false;
      std::int64_t n = 0;
      Eigen::Vector3d xb = Eigen::Vector3d::Zero(), nb = Eigen::Vector3d::Zero();
      for (; i < ls.size() && ls[i].to == rb; ++i) {
        if (!ls[i].near) adjacent = true;
        n += ls[i].near ? ls[i].pairs : 0;
        xb += ls[i].xsum;
        nb += ls[i].nsum;
      }
      double r;
      if (!last_resort) {
        r = static_cast<double>(joined[rb] + points[ra]) / static_cast<double>(own[rb]);
      } else {  // the union's points, weighted by the signs that the two are different things
        double weight = 1.0;
        if (!colours_match(ra, rb)) weight += kLastResortMismatch;
        if (!(na.dot(normal_sum[rb].normalized()) > cos_surface)) weight += kLastResortMismatch;
        r = weight * static_cast<double>(points[ra] + points[rb]);
      }
      if (!(r < risk)) continue;
      if (!adjacent) {
        xb /= static_cast<double>(n);
        nb.normalize();
        if (!(na.dot(nb) > cos_surface && std::abs(nb.dot(xa - xb)) < tau_a &&
              std::abs(na.dot(xa - xb)) < tau_a && colours_match(ra, rb)))
          continue;
      }
      if (!apart.empty() && kept_apart(parent, apart, ra, rb)) continue;  // voxel_split_step
      risk = r;
      best = rb;
    }
    return best;
  };
  using Entry = std::pair<double, std::uint32_t>;  // (risk, rank), least on top
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
  auto enqueue = [&](std::uint32_t r) {
    double risk = 0.0;
    if (best_host(r, risk) != r) queue.emplace(risk, r);
  };
  for (std::size_t r = 0; r < nr; ++r)
    if (points[r] > 0) enqueue(static_cast<std::uint32_t>(r));
  std::vector<std::uint32_t> touched;
  double limit = params.voxel_max_segments_risk;
  while (live > cap) {
    if (queue.empty() || queue.top().first > limit) {  // no key above a segment's value
      if (last_resort || !params.voxel_max_segments_last_resort) break;
      // The joins within the risk limit are made and the count is still over: the last resort.
      last_resort = true;
      limit = std::numeric_limits<double>::infinity();
      queue = {};
      for (std::size_t r = 0; r < nr; ++r)
        if (parent[r] == r && points[r] > 0) enqueue(static_cast<std::uint32_t>(r));
      continue;
    }
    const auto [popped, ra] = queue.top();
    queue.pop();
    if (parent[ra] != ra) continue;
    double risk = 0.0;
    const std::uint32_t best = best_host(ra, risk);
    if (best == ra) continue;
    if (risk > popped) {  // its host took others since (or its own links changed)
      queue.emplace(risk, ra);
      continue;
    }
    parent[ra] = best;
    joined[best] += points[ra];
    points[best] += points[ra];
    voxels[best] += voxels[ra];
    if (colour) colour_sum[best] += colour_sum[ra];
    normal_sum[best] += normal_sum[ra];
    centroid_sum[best] += centroid_sum[ra];
    depth_sum[best] += depth_sum[ra];
    links[best].insert(links[best].end(), links[ra].begin(), links[ra].end());
    links[ra].clear();
    linked_by[best].insert(linked_by[best].end(), linked_by[ra].begin(), linked_by[ra].end());
    linked_by[ra].clear();
    --live;
    // The joined segment and every segment linked to it: their candidates or risks changed.
    touched.assign(1, best);
    for (std::uint32_t t : linked_by[best]) touched.push_back(find_root(parent, t));
    std::sort(touched.begin(), touched.end());
    touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
    linked_by[best] = touched;  // roots only, without repeats
    std::erase(linked_by[best], best);
    for (std::uint32_t t : touched) enqueue(t);
  }
  return parent;
}

/// Absorption of unsettled voxels (absorb_rounds.hpp) scored by |n_S . (x - a_t)| / tau(d) +
/// max(|colour - colour_t|, |colour - colour_a_t|) / voxel_colour_distance for a settled
/// neighbour t of segment S: the distance to S's plane (normal n_S) through t's anchor a_t, the
/// grown voxel of S that t's chain of absorptions started from (t itself when t was grown), so a
/// chain of absorptions cannot creep round a crease one voxel at a time (each step being close to
/// the plane through the previous one), plus the colour difference to t or to a_t, whichever is
/// larger (session 15): nor can the chain drift in colour a little at each step, from a shelf
/// board into the books on it. Only scores below max_score count. Blurred normals near creases
/// play no part: the centroids decide.
struct Absorber {
  const Voxels& vx;
  const Tolerance& tau;
  float inv_colour;  ///< 1 / voxel_colour_distance, or 0 without colour
  std::vector<Eigen::Vector3f> seg_normal;
  std::vector<std::int32_t>& label;
  std::vector<int> settled_round;
  std::vector<std::uint32_t> anchor;
  int round = 0;
  std::size_t merged_points = 0;

  bool settled(std::uint32_t c) const { return settled_round[c] != kUnsettled; }
  void settle(std::uint32_t c, std::int32_t l) {
    label[c] = l;
    settled_round[c] = round;
    merged_points += static_cast<std::size_t>(vx.count[c]);
  }
  void run(const std::vector<std::uint32_t>& candidates, float max_score) {
    auto adjacent = [&](std::uint32_t c, auto&& visit) {
      for (std::uint32_t k = vx.nb_begin[c]; k < vx.nb_begin[c + 1]; ++k) visit(vx.nb[k]);
    };
    auto score = [&](std::uint32_t c, std::uint32_t t) {
      const Eigen::Vector3f& n = seg_normal[static_cast<std::size_t>(label[t])];
      float s = std::abs(n.dot(vx.centroid[c] - vx.centroid[anchor[t]])) / tau(vx.depth[c]);
      if (inv_colour > 0.0f)
        s += std::max((vx.colour[c] - vx.colour[t]).norm(),
                      (vx.colour[c] - vx.colour[anchor[t]]).norm()) *
             inv_colour;
      return s;
    };
    auto on_settle = [&](std::uint32_t c, std::uint32_t t) {
      anchor[c] = anchor[t];
      merged_points += static_cast<std::size_t>(vx.count[c]);
    };
    absorb_in_rounds(candidates, label, settled_round, round, max_score, adjacent, score,
                     on_settle);
  }
};

/// The small-segment policy at voxel level (see SegmentationParams::voxel_min_segment_size):
/// 1. voxels of small segments are absorbed by adjacent large segments whose plane and colour
///    they fit (score below voxel_absorb_score); 2. the rest forms connected clusters: clusters of
///    at least voxel_min_segment_size points become segments (small objects that no neighbour
///    explains); 3. what is left is absorbed whatever the score, and clusters that touch nothing
///    settled take the segment of the nearest settled voxel within voxel_merge_radius; 4. what is
///    still left is kept (merge_then_keep) or dropped (merge_then_drop). drop: small segments
///    are dropped at once.
void settle_small_segments(const Voxels& vx, const SegmentationParams& params, const Tolerance& tau,
                           const Eigen::Vector3f& origin, std::vector<std::int32_t>& label,
                           int& num_ranks, VoxelGrowth& out,
                           const std::vector<char>* chosen = nullptr) {
  const std::size_t nv = vx.size();
  std::vector<std::int64_t> points = rank_points(vx, label, num_ranks);
  const std::int64_t min_size = params.voxel_min_segment_size;
  const float inv_colour = !vx.colour.empty() && params.voxel_colour_distance > 0.0
                               ? 1.0f / static_cast<float>(params.voxel_colour_distance)
                               : 0.0f;
  Absorber ab{vx, tau, inv_colour, {}, label, std::vector<int>(nv, 0), {}, 0, 0};
  ab.anchor.resize(nv);
  std::iota(ab.anchor.begin(), ab.anchor.end(), 0u);
  std::vector<std::uint32_t> small;
  for (std::size_t c = 0; c < nv; ++c)
    if (label[c] != kNone &&
        (chosen != nullptr ? (*chosen)[static_cast<std::size_t>(label[c])] != 0
                           : points[static_cast<std::size_t>(label[c])] < min_size)) {
      ab.settled_round[c] = kUnsettled;
      small.push_back(static_cast<std::uint32_t>(c));
    }
  const bool merge = params.small_segment_policy != SmallSegmentPolicy::drop;
  if (merge && !small.empty()) {
    std::vector<PlaneSums> sums(static_cast<std::size_t>(num_ranks));
    for (std::size_t c = 0; c < nv; ++c)
      if (ab.settled(static_cast<std::uint32_t>(c)))
        sums[static_cast<std::size_t>(label[c])].add((vx.centroid[c] - origin).cast<double>(),
                                                     vx.normal[c].cast<double>());
    ab.seg_normal.assign(static_cast<std::size_t>(num_ranks), Eigen::Vector3f::Zero());
    for (std::size_t r = 0; r < sums.size(); ++r)
      if (sums[r].m > 0.0) ab.seg_normal[r] = sums[r].fit().normal.cast<float>();
    // 1. Absorption where plane and colour fit.
    ab.run(small, static_cast<float>(params.voxel_absorb_score));
    // 2. Clusters of what is left.
    std::vector<std::int32_t> cluster(nv, kNone);
    std::vector<std::uint32_t> members, stack;
    std::int32_t clusters = 0;
    for (std::uint32_t c : small) {
      if (ab.settled(c) || cluster[c] != kNone) continue;
      members.clear();
      stack.assign(1, c);
      cluster[c] = clusters;
      std::int64_t size = 0;
      while (!stack.empty()) {
        const std::uint32_t v = stack.back();
        stack.pop_back();
        members.push_back(v);
        size += vx.count[v];
        for (std::uint32_t k = vx.nb_begin[v]; k < vx.nb_begin[v + 1]; ++k) {
          const std::uint32_t t = vx.nb[k];
          if (ab.settled(t) || cluster[t] != kNone) continue;
          cluster[t] = clusters;
          stack.push_back(t);
        }
      }
      ++clusters;
      if (size < min_size) continue;
      // A new segment, ranked after every grown one (its voxels are their own anchors).
      const std::int32_t r = num_ranks++;
      PlaneSums cs;
      for (std::uint32_t v : members) {
        label[v] = r;
        ab.settled_round[v] = ab.round;
        cs.add((vx.centroid[v] - origin).cast<double>(), vx.normal[v].cast<double>());
      }
      ab.seg_normal.push_back(cs.fit().normal.cast<float>());
    }
    // 3. Absorption of the rest, whatever the score.
    ab.run(small, std::numeric_limits<float>::max());
    // 3b. Clusters that touch no settled voxel (specks, flying pixels): the segment of the
    // nearest settled voxel within voxel_merge_radius.
    std::vector<std::uint32_t> left, anchors;
    for (std::uint32_t c : small)
      if (!ab.settled(c)) left.push_back(c);
    const float radius = static_cast<float>(params.voxel_merge_radius);
    if (!left.empty() && radius > 0.0f) {
      for (std::size_t c = 0; c < nv; ++c)
        if (ab.settled(static_cast<std::uint32_t>(c)))
          anchors.push_back(static_cast<std::uint32_t>(c));
      if (!anchors.empty()) {
        VoxelGrid near;
        near.build(vx.centroid, anchors, std::max(radius, 1e-4f));
        const Eigen::Vector3f rr(radius, radius, radius);
        std::vector<std::pair<std::uint32_t, std::int32_t>> found;
        for (std::uint32_t c : left) {
          const Eigen::Vector3f& p = vx.centroid[c];
          float best = radius * radius;
          std::int32_t best_label = kNone;
          near.for_each_cell(p - rr, p + rr, [&](std::uint32_t cell) {
            for (std::uint32_t k = near.cell_begin(cell); k < near.cell_end(cell); ++k) {
              const float d2 = (near.position(k) - p).squaredNorm();
              if (d2 < best) {
                best = d2;
                best_label = label[near.original(k)];
              }
            }
          });
          if (best_label != kNone) found.emplace_back(c, best_label);
        }
        ++ab.round;
        for (const auto& [c, l] : found) ab.settle(c, l);
        // Their unsettled neighbours follow by adjacency.
        ab.run(left, std::numeric_limits<float>::max());
      }
    }
  }
  out.merged_points += ab.merged_points;
  // 4. Unreachable small clusters.
  const bool keep = params.small_segment_policy == SmallSegmentPolicy::merge_then_keep;
  for (std::uint32_t c : small) {
    if (ab.settled(c)) continue;
    if (!keep) {
      label[c] = kNone;
      out.dropped_points += static_cast<std::size_t>(vx.count[c]);
    }
  }
}

/// A stepped band below a slab's crease (voxel_slab_band): the face below the crease in two
/// levels, the upper one standing proud of the lower one by a step (a sofa's seat cushion fronts
/// over its frame, a desk top's edge over its drawers).
struct StepBand {
  double height = 0.0;              ///< where the step lies (below the top's plane: negative)
  double step = 0.0;                ///< the upper level's offset over the lower one's
  double level = 0.0, slope = 0.0;  ///< the lower level's offset: level + slope * height
};

constexpr double kBandBelow = 0.06;     // metres of the face below the step that must be seen
constexpr double kBandMinStep = 0.004;  // metres
constexpr double kBandMaxStep = 0.02;   // metres: deeper is another face, not a proud band
constexpr double kBandMinT = 5.0;       // the step's t statistic
constexpr int kBandMinSide = 8;         // voxels above and below the step

/// The step of a band at least `w` and at most `band` below the crease in `profile`, (height below
/// the top's plane, offset along the face's normal) per voxel: the height (from -w down to -band,
/// in half-voxel steps, with kBandBelow of the face below it and kBandMinSide voxels on each side)
/// whose model offset = level + slope * height + step * [height above it] fits best (least
/// squares); taken when the step is kBandMinStep to kBandMaxStep proud and its t statistic at least
/// kBandMinT. The slope takes a face's tilt (a plane fit over both levels tilts towards the step).
std::optional<StepBand> find_step_band(const std::vector<Eigen::Vector2d>& profile, double w,
                                       double band, double vs) {
  if (profile.empty()) return std::nullopt;
  double lowest = 0.0;
  for (const Eigen::Vector2d& x : profile) lowest = std::min(lowest, x.x());
  std::optional<StepBand> best;
  double best_rss = std::numeric_limits<double>::infinity(), best_t = 0.0;
  for (double at = -w; at >= -band - 1e-9; at -= 0.5 * vs) {
    if (at - lowest < kBandBelow) break;
    Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    double oo = 0.0;
    int above = 0, below = 0;
    for (const Eigen::Vector2d& x : profile) {
      const Eigen::Vector3d f(1.0, x.x(), x.x() > at ? 1.0 : 0.0);
      ++(x.x() > at ? above : below);
      a += f * f.transpose();
      b += f * x.y();
      oo += x.y() * x.y();
    }
    if (above < kBandMinSide || below < kBandMinSide) continue;
    const Eigen::LDLT<Eigen::Matrix3d> ldlt(a);
    if (ldlt.info() != Eigen::Success) continue;
    const Eigen::Vector3d beta = ldlt.solve(b);
    const double rss = std::max(0.0, oo - beta.dot(b));
    if (!(rss < best_rss)) continue;
    const double sigma2 = rss / (above + below - 3);
    const double var_step = ldlt.solve(Eigen::Vector3d::UnitZ()).z();
    best_rss = rss;
    best_t = beta.z() / std::sqrt(std::max(1e-18, sigma2 * var_step));
    best = StepBand{at, beta.z(), beta.x(), beta.y()};
  }
  // (Session 17: a step at the plain band's depth w counts too; until then it had to lie a voxel
  // deeper, which left the lower part of a 3-4.5 cm desk top's edge over its drawers in R.)
  if (!best || best->step < kBandMinStep || best->step > kBandMaxStep || best_t < kBandMinT)
    return std::nullopt;
  return best;
}

/// Slab edges (voxel_slab_edge): along a convex crease under a face that looks up (a table top,
/// a seat, a shelf board), the top's own edge face (a few centimetres tall, flush with or a few
/// millimetres proud of the face below) is grown into the segment below it, whose normals it
/// shares. For each pair of adjacent segments R (its plane at least 60 degrees from up) and T
/// with at least kMinPairs voxel pairs of border, both are looked at near the border only: R's
/// voxels in the kLocalHops layers from it (the border voxels and 3 more), T's in enough layers
/// to reach kTopDepth. R's local plane must be at least 60 degrees from up, T's local plane must
/// face up (within 25 degrees) and T must reach at least kTopDepth behind R's local plane (a
/// narrow face, such as a backrest's top, is no slab's top); the crease must be convex (the mean
/// of R's local voxels below T's local plane, the mean of T's behind R's). Then R's voxels within
/// w = voxel_slab_edge below T's local plane (and at most half a voxel above it), reached from the
/// border through such voxels (the border voxels and ceil(w / voxel_size) more layers), are
/// claimed by T. Claims are made on the labels as they are; a voxel claimed by two tops goes to
/// the nearer plane; then, in one pass each and in this order, an R whose claimed voxels hold more
/// than kMaxOfSide of its points keeps them all (it is a narrow face itself), and a top whose
/// remaining claims exceed kMaxShare times its own points takes none (its voxels stay in R, also
/// those that a second top claimed less closely). Then they are applied; returns the voxels moved.
/// Stepped bands (voxel_slab_band): before the band of depth w is claimed, R's voxels in the
/// columns of the border (within a voxel of a border voxel along the crease) down to
/// voxel_slab_band + kBandBelow + a voxel below T's plane give a profile of offset against height;
/// when find_step_band finds a step in it, R's voxels above the step (within a voxel of it: those
/// whose offset lies nearer the upper level) in those columns are claimed instead, reached from the
/// border through such voxels within ceil(depth / voxel_size + 1.5) + 1 layers, and such claims
/// are exempt from the kMaxOfSide rule (R goes on below the step: it is no narrow face). The
/// profile leaves out R's voxels more than voxel_slab_band_outlier off R's local plane (session 15:
/// they are on no two-level face). A top shorter than kMinTopLength along the crease (the extent
/// of all its voxels along the crease's direction: a sofa arm's top, a post's) claims no plain
/// band, only a stepped one (session 17): the face under such a top is as likely the block's own
/// side (an arm's front, which is no part of the arm's top) as the edge of a slab.
std::vector<std::uint32_t> move_slab_edges(const Voxels& vx, const SegmentationParams& params,
                                           const Eigen::Vector3f& origin,
                                           std::vector<std::int32_t>& label, int num_ranks) {
  constexpr double kUpCos = 0.9063;       // T's local plane within 25 degrees of up
  constexpr double kSideCos = 0.5;        // R's plane at least 60 degrees from up
  constexpr std::uint32_t kMinPairs = 5;  // border voxel pairs of a crease
  constexpr int kLocalHops = 4;
  constexpr double kTopDepth = 0.075;  // metres: T reaches this far behind R's plane
  constexpr double kMinLocalVoxels = 10.0;
  constexpr double kMaxShare = 3.0;      // a top claiming more than 3 times its points takes none
  constexpr double kMaxOfSide = 0.25;    // R losing more than a quarter of its points loses none
  constexpr double kMinTopLength = 0.3;  // metres along the crease, or a stepped band only
  const std::size_t nv = vx.size();
  const std::size_t nr = static_cast<std::size_t>(num_ranks);
  const double w = params.voxel_slab_edge;
  const double band = params.voxel_slab_band;
  const double vs = params.voxel_size;
  const double above = 0.5 * vs;
  const Eigen::Vector3d up = params.up.stableNormalized();
  auto pos = [&](std::uint32_t c) {
    return Eigen::Vector3d((vx.centroid[c] - origin).cast<double>());
  };
  std::vector<PlaneSums> sums(nr);
  std::vector<std::int64_t> points(nr, 0);
  for (std::size_t c = 0; c < nv; ++c) {
    if (label[c] == kNone) continue;
    const auto r = static_cast<std::size_t>(label[c]);
    sums[r].add(pos(static_cast<std::uint32_t>(c)), vx.normal[c].cast<double>());
    points[r] += vx.count[c];
  }
  // Each segment's voxels (a top's length along its crease).
  const VoxelsByLabel by_segment = voxels_by_label(label, nr);
  std::vector<char> side(nr, 0);
  for (std::size_t r = 0; r < nr; ++r)
    side[r] = sums[r].m >= 3.0 && std::abs(sums[r].fit().normal.dot(up)) <= kSideCos;
  // Borders from a side segment R to any other segment T: voxel pairs and the voxels on each side.
  struct Border {
    std::int32_t r = kNone, t = kNone;
    std::uint32_t pairs = 0;
    std::vector<std::uint32_t> r_side, t_side;
  };
  std::vector<Border> borders;
  std::unordered_map<std::uint64_t, std::uint32_t> index;
  for (std::size_t c = 0; c < nv; ++c) {
    const std::int32_t a = label[c];
    if (a == kNone || !side[static_cast<std::size_t>(a)]) continue;
    for (std::uint32_t k = vx.nb_begin[c]; k < vx.nb_begin[c + 1]; ++k) {
      const std::uint32_t e = vx.nb[k];
      const std::int32_t b = label[e];
      if (b == kNone || b == a) continue;
      const auto [it, fresh] =
          index.try_emplace(pair_key(a, b), static_cast<std::uint32_t>(borders.size()));
      if (fresh) borders.push_back(Border{a, b, 0, {}, {}});
      Border& br = borders[it->second];
      ++br.pairs;
      if (br.r_side.empty() || br.r_side.back() != c)
        br.r_side.push_back(static_cast<std::uint32_t>(c));
      br.t_side.push_back(e);
    }
  }
  index.clear();
  // In (R, T) order, so that the claims do not depend on the order borders were met in.
  std::erase_if(borders, [&](const Border& br) { return br.pairs < kMinPairs; });
  std::sort(borders.begin(), borders.end(), [](const Border& x, const Border& y) {
    return std::tie(x.r, x.t) < std::tie(y.r, y.t);
  });
  std::vector<int> depth(nv, -1);
  // Breadth-first search within segment `own` from `seeds` (layer 1) out to layer `hops`, through
  // voxels that pass `keep`; returns the voxels reached (depth is reset afterwards).
  auto search = [&](std::vector<std::uint32_t> queue, std::int32_t own, int hops, auto&& keep) {
    for (std::uint32_t c : queue) depth[c] = 1;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const std::uint32_t c = queue[q];
      if (depth[c] >= hops) continue;
      for (std::uint32_t k = vx.nb_begin[c]; k < vx.nb_begin[c + 1]; ++k) {
        const std::uint32_t e = vx.nb[k];
        if (label[e] != own || depth[e] >= 0 || !keep(e)) continue;
        depth[e] = depth[c] + 1;
        queue.push_back(e);
      }
    }
    for (std::uint32_t c : queue) depth[c] = -1;
    return queue;
  };
  auto all = [](std::uint32_t) { return true; };
  const int hops = static_cast<int>(std::ceil(w / vs - 1e-9)) + 1;
  const int top_hops = static_cast<int>(std::ceil(kTopDepth / vs - 1e-9)) + 1;
  std::vector<std::int32_t> claim(nv, kNone);
  std::vector<float> claim_h(nv, 0.0f);
  std::vector<char> claim_step(nv, 0);  // claimed as part of a stepped band
  for (Border& br : borders) {
    const std::int32_t r = br.r, t = br.t;
    std::vector<std::uint32_t>& seeds_r = br.r_side;
    std::vector<std::uint32_t>& seeds_t = br.t_side;
    std::sort(seeds_t.begin(), seeds_t.end());
    seeds_t.erase(std::unique(seeds_t.begin(), seeds_t.end()), seeds_t.end());
    PlaneSums lr;
    for (std::uint32_t c : search(seeds_r, r, kLocalHops, all))
      lr.add(pos(c), vx.normal[c].cast<double>());
    if (lr.m < kMinLocalVoxels) continue;
    const PlaneFit pr = lr.fit();
    if (std::abs(pr.normal.dot(up)) > kSideCos) continue;
    PlaneSums lt;
    double reach = 0.0;  // how far T's local voxels go behind R's plane
    for (std::uint32_t c : search(seeds_t, t, top_hops, all)) {
      lt.add(pos(c), vx.normal[c].cast<double>());
      reach = std::max(reach, pr.normal.dot(pr.mean - pos(c)));
    }
    if (lt.m < kMinLocalVoxels || reach < kTopDepth) continue;
    const PlaneFit pt = lt.fit();
    if (pt.normal.dot(up) < kUpCos) continue;
    // Convex: the mean of R's local voxels below T's plane, the mean of T's behind R's.
    if (pt.normal.dot(pr.mean - pt.mean) >= 0.0 || pr.normal.dot(pt.mean - pr.mean) >= 0.0)
      continue;
    auto height = [&](std::uint32_t c) { return pt.normal.dot(pos(c) - pt.mean); };
    auto offset = [&](std::uint32_t c) { return pr.normal.dot(pos(c) - pr.mean); };
    // Stepped band (voxel_slab_band): R's voxels below the crease, in the columns of its border.
    const Eigen::Vector3d along = pr.normal.cross(pt.normal);  // the crease's direction
    const double along_norm = along.norm();
    std::vector<char> column;  // columns (one voxel wide, along the crease) next to the border
    std::int64_t column0 = 0;
    auto column_of = [&](std::uint32_t c) {
      return static_cast<std::int64_t>(std::floor(along.dot(pos(c)) / (along_norm * vs)));
    };
    auto in_columns = [&](std::uint32_t c) {
      const std::int64_t k = column_of(c) - column0;
      return k >= 0 && k < static_cast<std::int64_t>(column.size()) &&
             column[static_cast<std::size_t>(k)] != 0;
    };
    std::optional<StepBand> step;
    // (along_norm is at least sin 35 degrees after the tests above: only a guard.)
    if (band > w && along_norm > 0.5) {
      std::vector<std::int64_t> seed_columns;
      for (std::uint32_t c : seeds_r) seed_columns.push_back(column_of(c));
      const auto [lo, hi] = std::minmax_element(seed_columns.begin(), seed_columns.end());
      column0 = *lo - 1;
      column.assign(static_cast<std::size_t>(*hi - *lo + 3), 0);
      for (const std::int64_t k : seed_columns) {
        const auto i = static_cast<std::size_t>(k - column0);
        column[i - 1] = column[i] = column[i + 1] = 1;
      }
      // Deep enough for the deepest step (band) to have kBandBelow of the face below it.
      const double profile_depth = band + kBandBelow + vs;
      auto in_profile = [&](std::uint32_t c) {
        const double h = height(c);
        return h > -profile_depth && h < above && in_columns(c);
      };
      std::vector<std::uint32_t> start;
      for (std::uint32_t c : seeds_r)
        if (in_profile(c)) start.push_back(c);
      const int profile_hops = static_cast<int>(std::ceil(profile_depth / vs - 1e-9)) + 3;
      std::vector<Eigen::Vector2d> profile;  // (height, offset), the crease's voxels left out
      // (Voxels further than voxel_slab_band_outlier off R's plane near the crease are on no
      // two-level face: left out.)
      const double outlier = params.voxel_slab_band_outlier;
      for (std::uint32_t c : search(start, r, profile_hops, in_profile))
        if (height(c) <= -vs && !(outlier > 0.0 && std::abs(offset(c)) > outlier))
          profile.emplace_back(height(c), offset(c));
      step = find_step_band(profile, w, band, vs);
    }
    // No step under a top shorter than kMinTopLength along the crease: no claim. (along_norm >
    // 0.5: only a guard, as above.)
    if (!step && along_norm > 0.5) {
      const Eigen::Vector3d dir = along / along_norm;
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      bool long_top = false;
      for (std::uint32_t k = by_segment.begin[static_cast<std::size_t>(t)];
           k < by_segment.begin[static_cast<std::size_t>(t) + 1] && !long_top; ++k) {
        const double a = dir.dot(pos(by_segment.voxels[k]));
        lo = std::min(lo, a);
        hi = std::max(hi, a);
        long_top = hi - lo + vs >= kMinTopLength;
      }
      if (!long_top) continue;
    }
    // With a step, R's voxels above it join T, and those within a voxel of it when their offset
    // lies nearer the band's level than the face's below; else the band of depth w.
    auto in_band = [&](std::uint32_t c) {
      const double h = height(c);
      if (!(h < above)) return false;
      if (!step) return h > -w;
      if (!in_columns(c) || h < step->height - vs) return false;
      if (h > step->height + vs) return true;
      return offset(c) - (step->level + step->slope * h) > 0.5 * step->step;
    };
    std::vector<std::uint32_t> start;
    for (std::uint32_t c : seeds_r)
      if (in_band(c)) start.push_back(c);
    const int band_hops =
        step ? static_cast<int>(std::ceil(-step->height / vs + 1.5 - 1e-9)) + 1 : hops;
    for (std::uint32_t c : search(start, r, band_hops, in_band)) {
      const auto h = static_cast<float>(std::abs(height(c)));
      if (claim[c] == kNone || h < claim_h[c]) {
        claim[c] = t;
        claim_h[c] = h;
        claim_step[c] = step ? 1 : 0;
      }
    }
  }
  // An R that would lose more than kMaxOfSide of its points is a narrow face itself.
  // (A stepped band is not: R goes on at least kBandBelow below its step.)
  std::vector<std::int64_t> lost(nr, 0);
  for (std::size_t c = 0; c < nv; ++c)
    if (claim[c] != kNone && claim_step[c] == 0)
      lost[static_cast<std::size_t>(label[c])] += vx.count[c];
  for (std::size_t c = 0; c < nv; ++c) {
    const auto r = static_cast<std::size_t>(label[c]);
    if (claim[c] != kNone && claim_step[c] == 0 &&
        static_cast<double>(lost[r]) > kMaxOfSide * static_cast<double>(points[r]))
      claim[c] = kNone;
  }
  std::vector<std::int64_t> taken(nr, 0);
  for (std::size_t c = 0; c < nv; ++c)
    if (claim[c] != kNone) taken[static_cast<std::size_t>(claim[c])] += vx.count[c];
  std::vector<std::uint32_t> moved;
  for (std::size_t c = 0; c < nv; ++c) {
    if (claim[c] == kNone) continue;
    const auto t = static_cast<std::size_t>(claim[c]);
    if (static_cast<double>(taken[t]) <= kMaxShare * static_cast<double>(points[t])) {
      label[c] = claim[c];
      moved.push_back(static_cast<std::uint32_t>(c));
    }
  }
  return moved;
}

/// The deepest height find_step_band(profile, vs, band, vs) would try: from -vs down to -band in
/// half-voxel steps (split_front_bands, recessed_end_columns refuse a best step there).
double deepest_step_height(double band, double vs) {
  return -vs - std::floor((band - vs) / (0.5 * vs) + 1e-9) * 0.5 * vs;
}

/// A side segment's plane and its columns one voxel wide along its horizontal direction
/// (split_front_bands, split_leg_strips): `along` is up x the plane's normal, a voxel's column its
/// centroid's offset along it in voxels, counted from the segment's lowest (`lo`); `count`
/// columns. Empty when the segment's voxels give no plane or its plane is more than
/// kSideVertical off vertical.
struct SideColumns {
  static constexpr double kSideVertical = 0.26;  // |n . up| at most this: within 15 degrees
  PlaneFit fit;
  Eigen::Vector3d along = Eigen::Vector3d::Zero();
  std::int64_t lo = 0;
  std::size_t count = 0;
  double vs = 0.0;
  std::size_t operator()(const Eigen::Vector3d& p) const {
    return static_cast<std::size_t>(static_cast<std::int64_t>(std::floor(along.dot(p) / vs)) - lo);
  }
};
std::optional<SideColumns> side_columns(const Voxels& vx, const std::uint32_t* first,
                                        const std::uint32_t* last, const Eigen::Vector3f& origin,
                                        const Eigen::Vector3d& up, double vs) {
  auto pos = [&](std::uint32_t c) {
    return Eigen::Vector3d((vx.centroid[c] - origin).cast<double>());
  };
  PlaneSums sums;
  for (const std::uint32_t* v = first; v != last; ++v)
    sums.add(pos(*v), vx.normal[*v].cast<double>());
  if (sums.m < 3.0) return std::nullopt;
  SideColumns sc;
  sc.fit = sums.fit();
  if (std::abs(sc.fit.normal.dot(up)) > SideColumns::kSideVertical) return std::nullopt;
  sc.along = up.cross(sc.fit.normal).normalized();
  sc.vs = vs;
  std::int64_t lo = std::numeric_limits<std::int64_t>::max(), hi = -lo;
  for (const std::uint32_t* v = first; v != last; ++v) {
    const auto k = static_cast<std::int64_t>(std::floor(sc.along.dot(pos(*v)) / vs));
    lo = std::min(lo, k);
    hi = std::max(hi, k);
  }
  sc.lo = lo;
  sc.count = static_cast<std::size_t>(hi - lo + 1);
  return sc;
}

/// Front bands (voxel_front_band, session 24): a table's or desk's top seen from a camera little
/// above it shows its front edge face (2.5-5 cm tall in sim/, 5 mm to 2 cm proud of the drawer
/// fronts below) but hardly its upper face, so no top segment claims the edge (move_slab_edges:
/// the top is missing, too shallow or too small for the band) and the growth joins it with the
/// face below. For each side segment R (its plane within 15 degrees of vertical, at least
/// twice voxel_min_segment_size points), R's voxels are put in columns one voxel wide along its
/// horizontal direction; R's upper edge is the median of the columns' highest voxel centroids,
/// and the columns whose highest voxel lies within a voxel of it, at least kMinEdgeLength of
/// them, give a profile of (height below the edge, offset along R's plane near the edge), the top
/// row (within half a voxel of the edge, mixed with whatever lies behind it) and the voxels more
/// than voxel_slab_band_outlier off that plane left out. When find_step_band, looking from a voxel
/// down to voxel_front_band, finds a step above the deepest height it would try there (a best
/// step at that height is most likely a deeper one, such as a sofa's seat cushion fronts, which the
/// stepped bands join to the seat), R's voxels in those columns above the step, reached from the
/// top row through such voxels, become a new segment, kept apart from R (the segment cap does not
/// join them again), when they hold at least voxel_min_segment_size points and at most
/// kFrontMaxOfSide of R's. Made before the segment cap, which counts them.
void split_front_bands(const Voxels& vx, const SegmentationParams& params,
                       const Eigen::Vector3f& origin, std::vector<std::int32_t>& label,
                       int& num_ranks, RankPairs& apart) {
  constexpr double kMinEdgeLength = 0.3;  // metres of columns at R's upper edge
  constexpr double kFrontMaxOfSide = 0.35;
  const std::size_t nv = vx.size();
  const std::size_t nr = static_cast<std::size_t>(num_ranks);
  const double band = params.voxel_front_band;
  const double vs = params.voxel_size;
  if (!(band > vs)) return;
  const Eigen::Vector3d up = params.up.stableNormalized();
  auto pos = [&](std::uint32_t c) {
    return Eigen::Vector3d((vx.centroid[c] - origin).cast<double>());
  };
  const VoxelsByLabel by_segment = voxels_by_label(label, nr);
  const std::vector<std::int64_t> points = rank_points(vx, label, num_ranks);
  struct Band {
    std::int64_t points = 0;
    std::int32_t r = kNone;
    std::vector<std::uint32_t> voxels;
  };
  std::vector<Band> bands;
  std::vector<char> in(nv, 0);
  for (std::size_t r = 0; r < nr; ++r) {
    if (points[r] < 2 * static_cast<std::int64_t>(params.voxel_min_segment_size)) continue;
    const std::uint32_t* first = by_segment.voxels.data() + by_segment.begin[r];
    const std::uint32_t* last = by_segment.voxels.data() + by_segment.begin[r + 1];
    const std::optional<SideColumns> sc = side_columns(vx, first, last, origin, up, vs);
    if (!sc) continue;
    std::vector<double> top(sc->count, -std::numeric_limits<double>::infinity());
    for (const std::uint32_t* v = first; v != last; ++v) {
      double& t = top[(*sc)(pos(*v))];
      t = std::max(t, up.dot(pos(*v)));
    }
    std::vector<double> tops;
    for (const double t : top)
      if (std::isfinite(t)) tops.push_back(t);
    std::nth_element(tops.begin(), tops.begin() + static_cast<std::ptrdiff_t>(tops.size() / 2),
                     tops.end());
    const double edge = tops[tops.size() / 2];
    int columns = 0;
    std::vector<char> column(top.size(), 0);
    for (std::size_t k = 0; k < top.size(); ++k)
      if (std::abs(top[k] - edge) <= vs) {
        column[k] = 1;
        ++columns;
      }
    if (columns * vs < kMinEdgeLength) continue;
    auto height = [&](std::uint32_t c) { return up.dot(pos(c)) - edge; };
    auto in_columns = [&](std::uint32_t c) { return column[(*sc)(pos(c))] != 0; };
    // R's plane near its edge: its voxels in the columns down to the profile's depth.
    const double profile_depth = band + kBandBelow + vs;
    PlaneSums near;
    for (const std::uint32_t* v = first; v != last; ++v)
      if (in_columns(*v) && height(*v) > -profile_depth)
        near.add(pos(*v), vx.normal[*v].cast<double>());
    if (near.m < 3.0) continue;
    PlaneFit pr = near.fit();
    if (pr.normal.dot(sc->fit.normal) < 0.0) pr.normal = -pr.normal;
    auto offset = [&](std::uint32_t c) { return pr.normal.dot(pos(c) - pr.mean); };
    const double outlier = params.voxel_slab_band_outlier;
    std::vector<Eigen::Vector2d> profile;
    for (const std::uint32_t* v = first; v != last; ++v) {
      const double h = height(*v);
      if (!in_columns(*v) || h <= -profile_depth || h > -0.5 * vs) continue;
      if (outlier > 0.0 && std::abs(offset(*v)) > outlier) continue;
      profile.emplace_back(h, offset(*v));
    }
    // A best step at the deepest height tried is taken for a deeper one. (When R's profile ends
    // less than kBandBelow below it, find_step_band stops higher, and a best step at that last
    // height is kept.)
    const std::optional<StepBand> step = find_step_band(profile, vs, band, vs);
    if (!step || step->height < deepest_step_height(band, vs) + 0.25 * vs) continue;
    auto in_band = [&](std::uint32_t c) {
      return label[c] == static_cast<std::int32_t>(r) && in_columns(c) && height(c) > step->height;
    };
    std::vector<std::uint32_t> voxels;
    for (const std::uint32_t* v = first; v != last; ++v)
      if (height(*v) > -0.5 * vs && in_band(*v)) {
        in[*v] = 1;
        voxels.push_back(*v);
      }
    std::int64_t n = 0;
    for (std::size_t q = 0; q < voxels.size(); ++q) {
      const std::uint32_t c = voxels[q];
      n += vx.count[c];
      for (std::uint32_t k = vx.nb_begin[c]; k < vx.nb_begin[c + 1]; ++k) {
        const std::uint32_t e = vx.nb[k];
        if (in[e] || !in_band(e)) continue;
        in[e] = 1;
        voxels.push_back(e);
      }
    }
    for (const std::uint32_t c : voxels) in[c] = 0;
    if (n < params.voxel_min_segment_size ||
        static_cast<double>(n) > kFrontMaxOfSide * static_cast<double>(points[r]))
      continue;
    bands.push_back(Band{n, static_cast<std::int32_t>(r), std::move(voxels)});
  }
  // New ranks for the largest bands first (ties by R).
  std::sort(bands.begin(), bands.end(), [](const Band& x, const Band& y) {
    return std::tie(y.points, x.r) < std::tie(x.points, y.r);
  });
  for (const Band& b : bands) {
    const std::int32_t fresh = num_ranks++;
    apart.emplace_back(static_cast<std::uint32_t>(b.r), static_cast<std::uint32_t>(fresh));
    for (const std::uint32_t c : b.voxels) label[c] = fresh;
  }
}

/// The columns at one end of a side segment (`end` 0: its low end along sc.along, 1: its high
/// end) that stand back from the rest of its face (split_leg_strips, voxel_leg_strip_recess): the
/// profile of (minus the distance from the end, offset behind the segment's plane fitted within
/// `band` + kBandBelow + a voxel of the end) over those voxels, the outermost half voxel and the
/// voxels more than voxel_slab_band_outlier off that plane left out, fitted by find_step_band
/// from a voxel to `band` from the end: a step 4 mm to 2 cm behind, t at least 5, with 6 cm of the
/// face beyond it. A best step at the farthest distance the fit would try is refused, as in
/// split_front_bands. Returns how many end columns lie within the step (0: none).
std::size_t recessed_end_columns(const Voxels& vx, const std::uint32_t* first,
                                 const std::uint32_t* last, const SideColumns& sc,
                                 const Eigen::Vector3f& origin, std::size_t end,
                                 const SegmentationParams& params) {
  const double band = params.voxel_leg_strip_recess;
  const double vs = params.voxel_size;
  const double depth = band + kBandBelow + vs;
  if (static_cast<double>(sc.count) * vs <= 2.0 * depth) return 0;
  auto pos = [&](std::uint32_t c) {
    return Eigen::Vector3d((vx.centroid[c] - origin).cast<double>());
  };
  auto distance = [&](std::uint32_t c) {
    const double a = sc.along.dot(pos(c));
    return end == 0 ? a - static_cast<double>(sc.lo) * vs
                    : static_cast<double>(sc.lo + static_cast<std::int64_t>(sc.count)) * vs - a;
  };
  PlaneSums near;
  for (const std::uint32_t* v = first; v != last; ++v)
    if (distance(*v) < depth) near.add(pos(*v), vx.normal[*v].cast<double>());
  if (near.m < 3.0) return 0;
  PlaneFit pr = near.fit();
  if (pr.normal.dot(sc.fit.normal) < 0.0) pr.normal = -pr.normal;
  const double outlier = params.voxel_slab_band_outlier;
  std::vector<Eigen::Vector2d> profile;
  for (const std::uint32_t* v = first; v != last; ++v) {
    const double d = distance(*v);
    if (d >= depth || d < 0.5 * vs) continue;
    const double offset = pr.normal.dot(pos(*v) - pr.mean);
    if (outlier > 0.0 && std::abs(offset) > outlier) continue;
    profile.emplace_back(-d, -offset);  // standing back: "proud" for find_step_band
  }
  const std::optional<StepBand> step = find_step_band(profile, vs, band, vs);
  if (!step || step->height < deepest_step_height(band, vs) + 0.25 * vs) return 0;
  return static_cast<std::size_t>(std::ceil(-step->height / vs - 0.5));
}

/// Leg strips (voxel_leg_strip_drop, voxel_leg_strip_recess; session 25): a table's leg panels
/// stand at the two ends of its drawers, their front edges (2-3.5 cm wide in sim/) 5 mm behind
/// the drawer fronts with the table's body 2 cm behind between them, and the growth joins them
/// with the drawers. For each side segment R (see SideColumns; at least kLegMinOfMinimum times
/// voxel_min_segment_size points, at least kMinLength of columns), the columns at each end are
/// cut off whole, over R's height, when (a) after at most kLegSparseColumns end columns of fewer
/// than kLegSparsePoints points (the strip's thin outer edge), the run of columns whose lowest
/// voxel lies more than voxel_leg_strip_drop below the median of the columns' lowest (the legs
/// go on below the drawers) is at most kLegMaxWidth and together with the sparse ones less than
/// half of R's columns, or else (b) recessed_end_columns finds them standing back, as many as (a)
/// allows. A new segment per end when it holds at least voxel_min_segment_size points, kept apart
/// from R by the segment cap, all of them together at most kLegMaxOfSide of R's points. Made
/// after the front bands (which take a top's edge from R first) and before the cap.
void split_leg_strips(const Voxels& vx, const SegmentationParams& params,
                      const Eigen::Vector3f& origin, std::vector<std::int32_t>& label,
                      int& num_ranks, RankPairs& apart) {
  constexpr double kMinLength = 0.3;     // metres of columns in R
  constexpr double kLegMaxWidth = 0.08;  // metres of columns at an end
  constexpr std::int64_t kLegMinOfMinimum = 4;
  constexpr std::int64_t kLegSparsePoints = 200;
  constexpr std::size_t kLegSparseColumns = 2;
  constexpr double kLegMaxOfSide = 1.0 / 3.0;
  const double drop = params.voxel_leg_strip_drop;
  const bool recess = params.voxel_leg_strip_recess > params.voxel_size;
  if (!(drop > 0.0) && !recess) return;
  const std::size_t nr = static_cast<std::size_t>(num_ranks);
  const double vs = params.voxel_size;
  const Eigen::Vector3d up = params.up.stableNormalized();
  auto pos = [&](std::uint32_t c) {
    return Eigen::Vector3d((vx.centroid[c] - origin).cast<double>());
  };
  const VoxelsByLabel by_segment = voxels_by_label(label, nr);
  const std::vector<std::int64_t> points = rank_points(vx, label, num_ranks);
  const auto max_columns = static_cast<std::size_t>(std::floor(kLegMaxWidth / vs + 1e-9));
  std::vector<std::pair<std::int32_t, std::vector<std::uint32_t>>> strips;  // (R, a strip)
  for (std::size_t r = 0; r < nr; ++r) {
    if (points[r] < kLegMinOfMinimum * params.voxel_min_segment_size) continue;
    const std::uint32_t* first = by_segment.voxels.data() + by_segment.begin[r];
    const std::uint32_t* last = by_segment.voxels.data() + by_segment.begin[r + 1];
    const std::optional<SideColumns> sc = side_columns(vx, first, last, origin, up, vs);
    if (!sc) continue;
    const std::size_t nc = sc->count;
    std::vector<double> bottom(nc, std::numeric_limits<double>::infinity());
    std::vector<std::int64_t> column_points(nc, 0);
    for (const std::uint32_t* v = first; v != last; ++v) {
      const std::size_t k = (*sc)(pos(*v));
      bottom[k] = std::min(bottom[k], up.dot(pos(*v)));
      column_points[k] += vx.count[*v];
    }
    std::vector<double> bottoms;
    for (const double b : bottom)
      if (std::isfinite(b)) bottoms.push_back(b);
    if (static_cast<double>(bottoms.size()) * vs < kMinLength) continue;
    std::nth_element(bottoms.begin(),
                     bottoms.begin() + static_cast<std::ptrdiff_t>(bottoms.size() / 2),
                     bottoms.end());
    const double median = bottoms[bottoms.size() / 2];
    // The columns cut at each end (0: the low end along sc->along, 1: the high end).
    std::array<std::size_t, 2> cut{0, 0};
    std::int64_t taken = 0;
    for (std::size_t end = 0; end < 2; ++end) {
      auto at = [&](std::size_t i) { return end == 0 ? i : nc - 1 - i; };
      std::size_t skip = 0, run = 0;
      while (skip < kLegSparseColumns && skip < nc && column_points[at(skip)] < kLegSparsePoints)
        ++skip;
      if (drop > 0.0) {
        // Columns without voxels (the binning along a tilted direction leaves some) go on a run.
        while (skip + run < nc &&
               (bottom[at(skip + run)] < median - drop || column_points[at(skip + run)] == 0))
          ++run;
        while (run > 0 && column_points[at(skip + run - 1)] == 0) --run;
      }
      if ((run == 0 || run > max_columns || 2 * (skip + run) >= nc) && recess) {
        skip = 0;
        run = recessed_end_columns(vx, first, last, *sc, origin, end, params);
      }
      if (run == 0 || run > max_columns || 2 * (skip + run) >= nc) continue;
      cut[end] = skip + run;
      for (std::size_t i = 0; i < skip + run; ++i) taken += column_points[at(i)];
    }
    if (taken < params.voxel_min_segment_size ||
        static_cast<double>(taken) > kLegMaxOfSide * static_cast<double>(points[r]))
      continue;
    for (std::size_t end = 0; end < 2; ++end) {
      if (cut[end] == 0) continue;
      std::vector<std::uint32_t> voxels;
      std::int64_t n = 0;
      for (const std::uint32_t* v = first; v != last; ++v) {
        const std::size_t k = (*sc)(pos(*v));
        if (end == 0 ? k < cut[0] : k >= nc - cut[1]) {
          voxels.push_back(*v);
          n += vx.count[*v];
        }
      }
      if (n >= params.voxel_min_segment_size)
        strips.emplace_back(static_cast<std::int32_t>(r), std::move(voxels));
    }
  }
  for (const auto& [r, voxels] : strips) {
    const std::int32_t fresh = num_ranks++;
    apart.emplace_back(static_cast<std::uint32_t>(r), static_cast<std::uint32_t>(fresh));
    for (const std::uint32_t c : voxels) label[c] = fresh;
  }
}

/// The normal of a border point's candidate near it: the plane fit to its support voxels'
/// centroids when they spread in two directions, else (fewer than 4 voxels, or on a line: a
/// strip one voxel wide, whose fitted normal could be any direction across it) their mean voxel
/// normal; zero when that is zero too.
Eigen::Vector3d local_normal(const PlaneSums& sums) {
  constexpr double kMinSpread = 0.05;  // second eigenvalue / largest below this: a line
  const double nlen = sums.nsum.norm();
  const Eigen::Vector3d fallback =
      nlen > 0.0 ? Eigen::Vector3d(sums.nsum / nlen) : Eigen::Vector3d::Zero();
  if (sums.m < 4.0) return fallback;
  const PlaneFit f = fit_plane(sums.s1, sums.s2, sums.m, sums.nsum);
  if (!f.ok || !(f.lambda_mid >= kMinSpread * f.lambda_max) || !(f.lambda_max > 0.0))
    return fallback;
  return f.normal;
}

/// Border points (SegmentationParams::voxel_border_points): every point of a voxel with a
/// neighbour of another segment goes to the candidate segment (its voxel's and its neighbours') of
/// least cost: squared distance to the candidate's local plane in units of tau(d), plus the colour
/// weight times its squared colour distance to the candidate's local mean colour in units of
/// voxel_colour_distance, less voxel_border_keep for its own voxel's segment. The local plane and
/// colour come from the candidate's voxels within two hops, the point's own voxel left out (it is
/// the mixed one). Voxel labels are not changed; only `rank` (per point) is.
void refine_border_points(const Scene& scene, const VoxelGrid& grid, const Voxels& vx,
                          const std::vector<float>& depth, const SegmentationParams& params,
                          const Tolerance& tau, const Eigen::Vector3f& origin,
                          const std::vector<std::int32_t>& label, std::vector<std::int32_t>& rank) {
  const std::size_t nv = vx.size();
  const bool rgb = scene.has_rgb() && params.voxel_colour_distance > 0.0 &&
                   params.voxel_border_colour_weight > 0.0;
  const double colour_scale =
      rgb ? params.voxel_border_colour_weight /
                (params.voxel_colour_distance * params.voxel_colour_distance)
          : 0.0;
  struct Candidate {
    std::int32_t label = kNone;
    PlaneSums sums;
    Eigen::Vector3d colour = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal = Eigen::Vector3d::Zero();
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  };
  parallel_for(nv, params.threads, 2048, [&](std::size_t b, std::size_t e) {
    std::vector<std::uint32_t> support;
    std::vector<Candidate> cand;
    for (std::size_t c = b; c < e; ++c) {
      const std::int32_t own = label[c];
      if (own == kNone) continue;
      cand.clear();
      cand.emplace_back().label = own;
      for (std::uint32_t k = vx.nb_begin[c]; k < vx.nb_begin[c + 1]; ++k) {
        const std::int32_t l = label[vx.nb[k]];
        if (l == kNone ||
            std::any_of(cand.begin(), cand.end(), [l](const Candidate& x) { return x.label == l; }))
          continue;
        cand.emplace_back().label = l;
      }
      if (cand.size() < 2) continue;
      support.clear();
      for (std::uint32_t k = vx.nb_begin[c]; k < vx.nb_begin[c + 1]; ++k) {
        const std::uint32_t w = vx.nb[k];
        support.push_back(w);
        for (std::uint32_t j = vx.nb_begin[w]; j < vx.nb_begin[w + 1]; ++j)
          support.push_back(vx.nb[j]);
      }
      std::sort(support.begin(), support.end());
      support.erase(std::unique(support.begin(), support.end()), support.end());
      for (std::uint32_t w : support) {
        if (w == c) continue;
        for (Candidate& x : cand)
          if (x.label == label[w]) {
            x.sums.add(Eigen::Vector3d((vx.centroid[w] - origin).cast<double>()),
                       vx.normal[w].cast<double>());
            if (rgb) x.colour += vx.colour[w].cast<double>();
            break;
          }
      }
      for (Candidate& x : cand) {
        if (x.sums.m < 1.0) continue;
        x.mean = x.sums.s1 / x.sums.m;
        x.normal = local_normal(x.sums);
        if (rgb) x.colour /= x.sums.m;
        if (!(x.normal.squaredNorm() > 0.0)) x.sums.m = 0.0;  // no direction: not a candidate
      }
      if (cand[0].sums.m < 1.0) continue;
      const auto cell = static_cast<std::uint32_t>(c);
      for (std::uint32_t k = grid.cell_begin(cell); k < grid.cell_end(cell); ++k) {
        const std::uint32_t o = grid.original(k);
        const Eigen::Vector3d x = (scene.xyz[o] - origin).cast<double>();
        const double t = tau(depth[o]);
        const Eigen::Vector3d col =
            rgb ? Eigen::Vector3d(scene.rgb[o][0], scene.rgb[o][1], scene.rgb[o][2])
                : Eigen::Vector3d::Zero();
        double best = std::numeric_limits<double>::infinity();
        std::int32_t pick = own;
        for (const Candidate& q : cand) {
          if (q.sums.m < 1.0) continue;
          const double r = q.normal.dot(x - q.mean) / t;
          double cost = r * r;
          if (rgb) cost += colour_scale * (col - q.colour).squaredNorm();
          if (q.label == own) cost -= params.voxel_border_keep;
          if (cost < best) {
            best = cost;
            pick = q.label;
          }
        }
        rank[o] = pick;
      }
    }
  });
}

}  // namespace

VoxelGrowth grow_voxels(const Scene& scene, const std::vector<std::uint32_t>& valid,
                        const std::vector<Eigen::Vector3f>& camera, const std::vector<float>& depth,
                        const SegmentationParams& params, bool segment,
                        std::vector<Eigen::Vector3f>& normal, std::vector<float>& curvature) {
  VoxelGrowth out;
  VoxelGrid grid;
  Voxels vx;
  build_voxels(scene, valid, camera, depth, params, grid, vx);
  voxel_normals(params, vx);
  const std::size_t nv = vx.size();
  out.voxels = nv;
  for (std::size_t s = 0; s < grid.size(); ++s) {
    const std::uint32_t o = grid.original(s), c = grid.cell_of(s);
    normal[o] = vx.normal[c];
    curvature[o] = vx.curvature[c];
  }
  if (!segment) return out;
  const Tolerance tau{static_cast<float>(params.voxel_step_base),
                      static_cast<float>(params.voxel_step_per_d2)};
  const Eigen::Vector3f origin = vx.centroid[0];
  int num_ranks = 0;
  std::vector<std::int32_t> grown = grow(vx, params, tau, origin, num_ranks);
  RankPairs grown_apart = split_regions(vx, params, tau, origin, grown, num_ranks);
  // Each pass returns a union-find parent array over ranks: the voxels take their roots, and so
  // do the kept-apart pairs (dropped voxels, kNone, stay dropped).
  const auto apply = [nv](std::vector<std::int32_t>& label, RankPairs& apart,
                          std::vector<std::uint32_t> parent) {
    for (std::size_t c = 0; c < nv; ++c)
      if (label[c] != kNone)
        label[c] =
            static_cast<std::int32_t>(find_root(parent, static_cast<std::uint32_t>(label[c])));
    for (auto& [x, y] : apart) {
      x = find_root(parent, x);
      y = find_root(parent, y);
    }
  };
  apply(grown, grown_apart, merge_segments(vx, grown, num_ranks, params, tau, origin, grown_apart));
  // Everything after the first merge pass, at the minimum segment size `p` holds. Returns the
  // number of segments that hold points at the end.
  const auto finish = [&](const SegmentationParams& p, VoxelGrowth& res) {
    std::vector<std::int32_t> label = grown;
    RankPairs apart = grown_apart;
    int ranks = num_ranks;
    settle_small_segments(vx, p, tau, origin, label, ranks, res);
    // The merge pass again: segments that a seam of small-segment voxels kept apart are now
    // adjacent (dropped voxels take part in no merge).
    apply(label, apart, merge_segments(vx, label, ranks, p, tau, origin, apart));
    apply(label, apart, merge_leftovers(vx, label, ranks, p, tau, apart));
    split_colours(vx, p, label, ranks, apart);
    cut_textured_patches(vx, p, label, ranks, apart);
    if (p.voxel_front_band > 0.0) split_front_bands(vx, p, origin, label, ranks, apart);
    if (p.voxel_leg_strip_drop > 0.0 || p.voxel_leg_strip_recess > 0.0)
      split_leg_strips(vx, p, origin, label, ranks, apart);
    apply(label, apart, cap_segments(vx, label, ranks, p, tau, apart));
    if (p.voxel_min_segment_size < params.voxel_min_segment_size && p.voxel_max_segments > 0) {
      // Still over the cap: the smallest segments below params' minimum size are absorbed (as
      // in settle_small_segments), as many as the count is over.
      const std::vector<std::int64_t> points = rank_points(vx, label, ranks);
      std::vector<std::pair<std::int64_t, std::int32_t>> small;
      int count = 0;
      for (std::size_t r = 0; r < points.size(); ++r) {
        if (points[r] == 0) continue;
        ++count;
        if (points[r] < params.voxel_min_segment_size)
          small.emplace_back(points[r], static_cast<std::int32_t>(r));
      }
      // (Only when nothing was dropped: the absorption treats every voxel outside `chosen` as a
      // settled one of a segment. Under merge_then_drop a dropped speck sends the scene to the
      // classic run instead.)
      const bool dropped =
          std::any_of(label.begin(), label.end(), [](std::int32_t l) { return l == kNone; });
      if (count > p.voxel_max_segments && !dropped) {
        std::sort(small.begin(), small.end());
        small.resize(
            std::min(small.size(), static_cast<std::size_t>(count - p.voxel_max_segments)));
        std::vector<char> chosen(static_cast<std::size_t>(ranks), 0);
        for (const auto& [n, r] : small) chosen[static_cast<std::size_t>(r)] = 1;
        // Every chosen segment is absorbed: no cluster of them becomes a segment again.
        SegmentationParams absorb_all = params;
        absorb_all.voxel_min_segment_size = std::numeric_limits<int>::max();
        settle_small_segments(vx, absorb_all, tau, origin, label, ranks, res, &chosen);
      }
    }
    res.num_ranks = ranks;
    res.rank.assign(scene.size(), kNone);
    for (std::size_t q = 0; q < grid.size(); ++q)
      res.rank[grid.original(q)] = label[grid.cell_of(q)];
    // Border points before the slab edges: the slab edges are a rule over geometry (a top's edge
    // face flush with the panel below it belongs to the top), which the plane test would undo.
    if (p.voxel_border_points)
      refine_border_points(scene, grid, vx, depth, p, tau, origin, label, res.rank);
    if (p.voxel_slab_edge > 0.0)
      for (std::uint32_t c : move_slab_edges(vx, p, origin, label, ranks))
        for (std::uint32_t k = grid.cell_begin(c); k < grid.cell_end(c); ++k)
          res.rank[grid.original(k)] = label[c];
    // Segments that the border points took below the minimum size give their points away
    // (emptied_segments.hpp). After the slab edges, so that `whole` holds their moves too.
    if (p.voxel_border_points) {
      std::vector<std::int32_t> whole(scene.size(), kNone);
      for (std::size_t q = 0; q < grid.size(); ++q)
        whole[grid.original(q)] = label[grid.cell_of(q)];
      absorb_emptied_segments(whole, ranks, p.voxel_min_segment_size, res.rank);
    }
    std::vector<char> used(static_cast<std::size_t>(ranks), 0);
    int segments = 0;
    for (std::int32_t r : res.rank)
      if (r != kNone && !used[static_cast<std::size_t>(r)]) {
        used[static_cast<std::size_t>(r)] = 1;
        ++segments;
      }
    return segments;
  };
  // Room under the cap (voxel_min_segment_size_under_cap): the smaller minimum size first; its
  // result stands when it ends within voxel_max_segments, else the run at voxel_min_segment_size.
  const int under_cap = params.voxel_min_segment_size_under_cap;
  if (under_cap > 0 && under_cap < params.voxel_min_segment_size && params.voxel_max_segments > 0) {
    SegmentationParams roomy = params;
    roomy.voxel_min_segment_size = under_cap;
    roomy.voxel_max_segments_last_resort = false;  // over the cap, the classic run stands
    VoxelGrowth trial = out;
    if (finish(roomy, trial) <= params.voxel_max_segments) {
      trial.min_segment_size = under_cap;
      return trial;
    }
  }
  finish(params, out);
  out.min_segment_size = params.voxel_min_segment_size;
  return out;
}

}  // namespace scenelab::detail
