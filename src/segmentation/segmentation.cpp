// Normals and region growing for segmentation.hpp. Two paths: unorganized (or fused) clouds use
// a voxel hash grid (voxel_grid.hpp) for k-nearest-neighbour normals and radius-bounded growth;
// organized single-view frames use image windows for normals and 8-connected pixels for growth.
#include "scenelab/segmentation/segmentation.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <thread>

#include "absorb_rounds.hpp"
#include "parallel_for.hpp"
#include "voxel_grid.hpp"
#include "voxel_growth.hpp"

namespace scenelab {
namespace {

using detail::parallel_for;
using detail::VoxelGrid;

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

/// Per point: camera position (float) and distance to it; NaN depth for invalid points.
struct PointFrame {
  std::vector<std::uint32_t> valid;  ///< original indices of finite points, ascending
  std::vector<Eigen::Vector3f> camera;
  std::vector<float> depth;
};

PointFrame prepare(const Scene& scene) {
  PointFrame f;
  const std::size_t n = scene.size();
  f.camera.resize(n);
  f.depth.assign(n, kNaN);
  f.valid.reserve(n);
  for (std::size_t p = 0; p < n; ++p) {
    const Eigen::Vector3f cam = camera_of_point(scene, p).cast<float>();
    f.camera[p] = cam;
    if (!scene.xyz[p].allFinite()) continue;
    f.valid.push_back(static_cast<std::uint32_t>(p));
    f.depth[p] = (scene.xyz[p] - cam).norm();
  }
  return f;
}

/// Normal (smallest eigenvector, towards the camera) and curvature from neighbour sums taken
/// relative to the point itself: s1 = sum(q - p), s2 = sum((q - p)(q - p)^T), over m points.
void normal_from_sums(const Eigen::Vector3d& s1, const Eigen::Matrix3d& s2, int m,
                      const Eigen::Vector3f& to_camera, Eigen::Vector3f& normal, float& curvature) {
  if (m < 3) {
    normal = to_camera.normalized();
    curvature = 1.0f;
    return;
  }
  const Eigen::Vector3d mean = s1 / m;
  const Eigen::Matrix3d cov = s2 / m - mean * mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(cov);
  const Eigen::Vector3d ev = solver.eigenvalues().cwiseMax(0.0);
  Eigen::Vector3f n = solver.eigenvectors().col(0).cast<float>();
  if (!n.allFinite() || n.squaredNorm() < 0.5f) {
    normal = to_camera.normalized();
    curvature = 1.0f;
    return;
  }
  n.normalize();
  if (n.dot(to_camera) < 0.0f) n = -n;
  normal = n;
  const double sum = ev.sum();
  curvature = sum > 0.0 ? static_cast<float>(ev[0] / sum) : 0.0f;
}

// ---- normals ---------------------------------------------------------------------------------

void normals_unorganized(const Scene& scene, const PointFrame& f, const SegmentationParams& params,
                         std::vector<Eigen::Vector3f>& normal, std::vector<float>& curvature) {
  // Support: the ball of radius normal_radius_factor * d(p) (the 3D counterpart of the organized
  // window), sampled evenly: every m-th point of each grid cell meeting the ball's box, m chosen
  // so that about normal_neighbours points are taken.
  const float fac = static_cast<float>(params.normal_radius_factor);
  std::vector<float> radii;
  radii.reserve(f.valid.size() / 7 + 1);
  for (std::size_t k = 0; k < f.valid.size(); k += 7) radii.push_back(fac * f.depth[f.valid[k]]);
  std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
  VoxelGrid grid;
  grid.build(scene.xyz, f.valid, std::max(radii[radii.size() / 2], 1e-4f));
  const std::size_t want = static_cast<std::size_t>(params.normal_neighbours);
  parallel_for(grid.size(), params.threads, 4096, [&](std::size_t b, std::size_t e) {
    std::vector<std::uint32_t> cells;
    cells.reserve(64);
    for (std::size_t s = b; s < e; ++s) {
      const Eigen::Vector3f p = grid.position(s);
      const std::uint32_t o = grid.original(s);
      const float r = fac * f.depth[o];
      const float r2 = r * r;
      const Eigen::Vector3f rr(r, r, r);
      cells.clear();
      std::size_t total = 0;
      grid.for_each_cell(p - rr, p + rr, [&](std::uint32_t c) {
        cells.push_back(c);
        total += grid.cell_end(c) - grid.cell_begin(c);
      });
      // The box holds about 6/pi times the ball's points on a surface through its centre.
      const std::size_t step = std::max<std::size_t>(1, total / (2 * want));
      float sx = 0, sy = 0, sz = 0, sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0, szz = 0;
      int m = 0;
      for (std::uint32_t c : cells) {
        const std::uint32_t cb = grid.cell_begin(c), ce = grid.cell_end(c);
        // Offset by the point so that neighbouring points sample different subsets.
        for (std::uint32_t k = cb + static_cast<std::uint32_t>((s + c) % step); k < ce;
             k += static_cast<std::uint32_t>(step)) {
          const Eigen::Vector3f d = grid.position(k) - p;
          const float d2 = d.squaredNorm();
          if (d2 > r2) continue;
          sx += d.x();
          sy += d.y();
          sz += d.z();
          sxx += d.x() * d.x();
          sxy += d.x() * d.y();
          sxz += d.x() * d.z();
          syy += d.y() * d.y();
          syz += d.y() * d.z();
          szz += d.z() * d.z();
          ++m;
        }
      }
      Eigen::Matrix3d s2;
      s2 << sxx, sxy, sxz, sxy, syy, syz, sxz, syz, szz;
      normal_from_sums(Eigen::Vector3d(sx, sy, sz), s2, m, f.camera[o] - p, normal[o],
                       curvature[o]);
    }
  });
}

void normals_organized(const Scene& scene, const PointFrame& f, const SegmentationParams& params,
                       std::vector<Eigen::Vector3f>& normal, std::vector<float>& curvature) {
  const int w = scene.width, h = scene.height, r = params.organized_normal_window;
  // A 5 x 5 grid of samples spread over the (2r+1)^2 window (every pixel when r <= 2).
  const int step = std::max(1, r / 2);
  const int reach = 2 * step;
  const float gate = static_cast<float>(params.normal_depth_gate);
  parallel_for(static_cast<std::size_t>(h), params.threads, 8, [&](std::size_t b, std::size_t e) {
    for (int v = static_cast<int>(b); v < static_cast<int>(e); ++v)
      for (int u = 0; u < w; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * w + u;
        const Eigen::Vector3f p = scene.xyz[i];
        if (!(f.depth[i] == f.depth[i])) continue;
        const float g = gate * f.depth[i];
        const float g2 = g * g;
        float sx = 0, sy = 0, sz = 0, sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0, szz = 0;
        int m = 0;
        for (int vv = v - reach; vv <= v + reach; vv += step) {
          if (vv < 0 || vv >= h) continue;
          const Eigen::Vector3f* row = scene.xyz.data() + static_cast<std::size_t>(vv) * w;
          for (int uu = u - reach; uu <= u + reach; uu += step) {
            if (uu < 0 || uu >= w) continue;
            const float dx = row[uu].x() - p.x(), dy = row[uu].y() - p.y(),
                        dz = row[uu].z() - p.z();
            const float d2 = dx * dx + dy * dy + dz * dz;
            if (!(d2 <= g2)) continue;  // also rejects NaN
            sx += dx;
            sy += dy;
            sz += dz;
            sxx += dx * dx;
            sxy += dx * dy;
            sxz += dx * dz;
            syy += dy * dy;
            syz += dy * dz;
            szz += dz * dz;
            ++m;
          }
        }
        Eigen::Matrix3d s2;
        s2 << sxx, sxy, sxz, sxy, syy, syz, sxz, syz, szz;
        normal_from_sums(Eigen::Vector3d(sx, sy, sz), s2, m, f.camera[i] - p, normal[i],
                         curvature[i]);
      }
  });
}

// ---- seeds -------------------------------------------------------------------------------------

std::vector<std::uint32_t> seed_order(const PointFrame& f, const std::vector<float>& curvature,
                                      const SegmentationParams& params) {
  std::vector<std::uint32_t> seeds = f.valid;
  if (params.seed_order == SeedOrder::random) {
    std::uint64_t state = params.seed;
    for (std::size_t i = seeds.size(); i > 1; --i) {
      const std::size_t j = static_cast<std::size_t>(splitmix64(state) % i);
      std::swap(seeds[i - 1], seeds[j]);
    }
  } else {
    std::stable_sort(seeds.begin(), seeds.end(),
                     [&](std::uint32_t a, std::uint32_t b) { return curvature[a] < curvature[b]; });
  }
  return seeds;
}

// ---- growth ------------------------------------------------------------------------------------

/// Raw growth result: a rank per original point (kNone invalid) and the size of each rank.
struct Grown {
  std::vector<std::int32_t> rank;
  std::vector<int> size;
};

Grown grow_unorganized(const Scene& scene, const PointFrame& f,
                       const std::vector<Eigen::Vector3f>& normal,
                       const std::vector<float>& curvature, const std::vector<std::uint32_t>& seeds,
                       const SegmentationParams& params, VoxelGrid& grid) {
  const float fac = static_cast<float>(params.distance_factor);
  const float cos_t = static_cast<float>(std::cos(params.normal_angle_deg * M_PI / 180.0));
  // Search radius from p: q qualifies when |p - q| < fac d(q) <= fac (d(p) + |p - q|), hence
  // |p - q| < fac d(p) / (1 - fac).
  std::vector<float> radii;
  radii.reserve(f.valid.size());
  for (std::size_t k = 0; k < f.valid.size(); k += 7) radii.push_back(fac * f.depth[f.valid[k]]);
  std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
  const float cell = std::max(radii[radii.size() / 2] / (1.0f - fac), 1e-4f);
  grid.build(scene.xyz, f.valid, cell);
  const std::size_t n = grid.size();
  std::vector<Eigen::Vector3f> nrm(n);
  std::vector<float> thr2(n), radius(n);
  std::vector<std::uint8_t> grows(n);
  const float max_curv = static_cast<float>(params.curvature_threshold);
  std::vector<std::uint32_t> sorted_of(scene.size(), 0);
  // With several cameras, q's threshold uses q's own camera: d(q) <= |q - p| + |p - c_q|, so
  // the search radius from p uses the farthest camera from p (the own one for a single view).
  std::vector<Eigen::Vector3f> cameras;
  for (std::uint32_t o : f.valid) {
    const Eigen::Vector3f& c = f.camera[o];
    if (cameras.empty() || (cameras.back() - c).squaredNorm() > 0.0f) {
      if (std::find(cameras.begin(), cameras.end(), c) == cameras.end()) cameras.push_back(c);
    }
  }
  for (std::size_t s = 0; s < n; ++s) {
    const std::uint32_t o = grid.original(s);
    sorted_of[o] = static_cast<std::uint32_t>(s);
    nrm[s] = normal[o];
    const float t = fac * f.depth[o];
    thr2[s] = t * t;
    float reach = f.depth[o];
    if (cameras.size() > 1)
      for (const Eigen::Vector3f& c : cameras)
        reach = std::max(reach, (grid.position(s) - c).norm());
    // A relative margin covers float rounding of the bound.
    radius[s] = fac * reach / (1.0f - fac) * 1.0001f;
    grows[s] = curvature[o] <= max_curv ? 1 : 0;
  }
  std::vector<std::uint32_t> unassigned(grid.num_cells());
  for (std::uint32_t c = 0; c < grid.num_cells(); ++c)
    unassigned[c] = grid.cell_end(c) - grid.cell_begin(c);
  std::vector<std::int32_t> label(n, kNone);
  Grown g;
  std::vector<std::uint32_t> queue;
  queue.reserve(n);
  for (std::uint32_t seed_original : seeds) {
    const std::uint32_t seed = sorted_of[seed_original];
    if (label[seed] != kNone) continue;
    const auto rank = static_cast<std::int32_t>(g.size.size());
    label[seed] = rank;
    --unassigned[grid.cell_of(seed)];
    queue.clear();
    queue.push_back(seed);
    int members = 1;
    if (!grows[seed]) queue.clear();
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const std::uint32_t p = queue[head];
      const Eigen::Vector3f pp = grid.position(p);
      const Eigen::Vector3f np = nrm[p];
      const Eigen::Vector3f rr(radius[p], radius[p], radius[p]);
      grid.for_each_cell(pp - rr, pp + rr, [&](std::uint32_t c) {
        if (unassigned[c] == 0) return;
        for (std::uint32_t q = grid.cell_begin(c); q < grid.cell_end(c); ++q) {
          if (label[q] != kNone) continue;
          if ((grid.position(q) - pp).squaredNorm() >= thr2[q]) continue;
          if (np.dot(nrm[q]) < cos_t) continue;
          label[q] = rank;
          --unassigned[c];
          ++members;
          if (grows[q]) queue.push_back(q);
        }
      });
    }
    g.size.push_back(members);
  }
  g.rank.assign(scene.size(), kNone);
  for (std::size_t s = 0; s < n; ++s) g.rank[grid.original(s)] = label[s];
  return g;
}

Grown grow_organized(const Scene& scene, const PointFrame& f,
                     const std::vector<Eigen::Vector3f>& normal,
                     const std::vector<float>& curvature, const std::vector<std::uint32_t>& seeds,
                     const SegmentationParams& params) {
  const float fac = static_cast<float>(params.distance_factor);
  const float cos_t = static_cast<float>(std::cos(params.normal_angle_deg * M_PI / 180.0));
  const int w = scene.width, h = scene.height;
  const float max_curv = static_cast<float>(params.curvature_threshold);
  Grown g;
  g.rank.assign(scene.size(), kNone);
  std::vector<std::uint32_t> queue;
  queue.reserve(scene.size());
  for (std::uint32_t seed : seeds) {
    if (g.rank[seed] != kNone) continue;
    const auto rank = static_cast<std::int32_t>(g.size.size());
    g.rank[seed] = rank;
    queue.clear();
    queue.push_back(seed);
    int members = 1;
    if (!(curvature[seed] <= max_curv)) queue.clear();
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const std::uint32_t p = queue[head];
      const int u = static_cast<int>(p % static_cast<std::uint32_t>(w));
      const int v = static_cast<int>(p / static_cast<std::uint32_t>(w));
      const Eigen::Vector3f& pp = scene.xyz[p];
      const Eigen::Vector3f& np = normal[p];
      for (int dv = -1; dv <= 1; ++dv) {
        const int vv = v + dv;
        if (vv < 0 || vv >= h) continue;
        for (int du = -1; du <= 1; ++du) {
          const int uu = u + du;
          if (uu < 0 || uu >= w || (du == 0 && dv == 0)) continue;
          const std::uint32_t q = static_cast<std::uint32_t>(vv * w + uu);
          if (g.rank[q] != kNone) continue;
          const float dq = f.depth[q];
          if (!(dq == dq)) continue;  // invalid pixel
          const float t = fac * dq;
          if ((scene.xyz[q] - pp).squaredNorm() >= t * t) continue;
          if (np.dot(normal[q]) < cos_t) continue;
          g.rank[q] = rank;
          ++members;
          if (curvature[q] <= max_curv) queue.push_back(q);
        }
      }
    }
    g.size.push_back(members);
  }
  return g;
}

// ---- small segments and numbering ------------------------------------------------------------

/// Final ids: the ranks in use, numbered by decreasing size (ties by first point).
void number_segments(const PointFrame& f, const std::vector<std::int32_t>& label, std::size_t ranks,
                     Segmentation& out) {
  const std::size_t n = label.size();
  // Number by decreasing size, ties by first point.
  std::vector<int> count(ranks, 0);
  std::vector<std::uint32_t> first(ranks, std::numeric_limits<std::uint32_t>::max());
  for (std::uint32_t p : f.valid) {
    const std::int32_t l = label[p];
    if (l == kNone) continue;
    ++count[static_cast<std::size_t>(l)];
    first[static_cast<std::size_t>(l)] = std::min(first[static_cast<std::size_t>(l)], p);
  }
  std::vector<std::int32_t> used;
  for (std::size_t r = 0; r < ranks; ++r)
    if (count[r] > 0) used.push_back(static_cast<std::int32_t>(r));
  std::sort(used.begin(), used.end(), [&](std::int32_t a, std::int32_t b) {
    if (count[static_cast<std::size_t>(a)] != count[static_cast<std::size_t>(b)])
      return count[static_cast<std::size_t>(a)] > count[static_cast<std::size_t>(b)];
    return first[static_cast<std::size_t>(a)] < first[static_cast<std::size_t>(b)];
  });
  std::vector<std::int32_t> new_id(ranks, kNone);
  out.num_segments = static_cast<int>(used.size());
  out.segment_size.resize(used.size());
  out.growth_rank.resize(used.size());
  for (std::size_t k = 0; k < used.size(); ++k) {
    new_id[static_cast<std::size_t>(used[k])] = static_cast<std::int32_t>(k);
    out.segment_size[k] = count[static_cast<std::size_t>(used[k])];
    out.growth_rank[k] = used[k];
  }
  out.segment.assign(n, kNone);
  for (std::uint32_t p : f.valid)
    if (label[p] != kNone) out.segment[p] = new_id[static_cast<std::size_t>(label[p])];
}

void finish(const Scene& scene, const PointFrame& f, const SegmentationParams& params, Grown& g,
            Segmentation& out) {
  const std::size_t n = scene.size();
  const int min_size = params.min_segment_size;
  std::vector<std::int32_t>& rank = g.rank;
  std::vector<std::uint32_t> small;
  for (std::uint32_t p : f.valid)
    if (g.size[static_cast<std::size_t>(rank[p])] < min_size) small.push_back(p);
  // label: the rank a point finally belongs to; kNone while a small point is unsettled.
  std::vector<std::int32_t> label = rank;
  for (std::uint32_t p : small) label[p] = kNone;
  std::size_t merged = 0;
  const bool merge = params.small_segment_policy != SmallSegmentPolicy::drop &&
                     params.small_segment_merge_radius > 0.0;
  bool any_large = small.size() < f.valid.size();
  if (merge && !small.empty() && any_large) {
    // A grid of half the merge radius over all valid points; each round settles the pending
    // points whose nearest settled point (a large segment's, or one merged in an earlier round)
    // is within the radius, taking its segment (absorb_rounds.hpp, scored by squared distance).
    const float radius = static_cast<float>(params.small_segment_merge_radius);
    VoxelGrid grid;
    grid.build(scene.xyz, f.valid, std::max(radius * 0.5f, 1e-4f));
    std::vector<int> settled_round(n, detail::kUnsettled);
    for (std::uint32_t p : f.valid)
      if (label[p] != kNone) settled_round[p] = 0;
    const Eigen::Vector3f rr(radius, radius, radius);
    const float r2 = radius * radius;
    auto within_radius = [&](std::uint32_t p, auto&& visit) {
      const Eigen::Vector3f& pp = scene.xyz[p];
      grid.for_each_cell(pp - rr, pp + rr, [&](std::uint32_t c) {
        for (std::uint32_t k = grid.cell_begin(c); k < grid.cell_end(c); ++k)
          if ((grid.position(k) - pp).squaredNorm() < r2) visit(grid.original(k));
      });
    };
    auto squared_distance = [&](std::uint32_t p, std::uint32_t q) {
      return (scene.xyz[q] - scene.xyz[p]).squaredNorm();
    };
    int round = 0;
    merged = detail::absorb_in_rounds(small, label, settled_round, round, r2, within_radius,
                                      squared_distance, [](std::uint32_t, std::uint32_t) {});
  }
  // Unsettled small points: keep their own (small) segment, or drop.
  std::size_t dropped = 0;
  const bool keep = params.small_segment_policy == SmallSegmentPolicy::merge_then_keep;
  for (std::uint32_t p : small) {
    if (label[p] != kNone) continue;
    if (keep)
      label[p] = rank[p];
    else
      ++dropped;
  }
  out.merged_points = merged;
  out.dropped_points = dropped;
  number_segments(f, label, g.size.size(), out);
}

void check_input(const Scene& scene, const SegmentationParams& params, const PointFrame& f) {
  if (scene.empty()) throw EmptyCloudError("the point cloud has no points", "segment_scene");
  if (f.valid.empty())
    throw EmptyCloudError(
        "none of the " + std::to_string(scene.size()) + " points has finite coordinates",
        "segment_scene");
  (void)params;
}

void normals_for(const Scene& scene, const PointFrame& f, const SegmentationParams& params,
                 bool organized, std::vector<Eigen::Vector3f>& normal,
                 std::vector<float>& curvature) {
  const Eigen::Vector3f nan3(kNaN, kNaN, kNaN);
  normal.assign(scene.size(), nan3);
  curvature.assign(scene.size(), kNaN);
  if (organized)
    normals_organized(scene, f, params, normal, curvature);
  else
    normals_unorganized(scene, f, params, normal, curvature);
}

}  // namespace

void estimate_normals(const Scene& scene, const SegmentationParams& params,
                      std::vector<Eigen::Vector3f>& normal, std::vector<float>& curvature) {
  scene.check_consistent();
  validate(params);
  const PointFrame f = prepare(scene);
  check_input(scene, params, f);
  if (resolve_method(scene, params) == GrowthMethod::voxels) {
    const Eigen::Vector3f nan3(kNaN, kNaN, kNaN);
    normal.assign(scene.size(), nan3);
    curvature.assign(scene.size(), kNaN);
    detail::grow_voxels(scene, f.valid, f.camera, f.depth, params, false, normal, curvature);
    return;
  }
  const bool organized = params.use_organized_fast_path && is_organized_single_view(scene);
  normals_for(scene, f, params, organized, normal, curvature);
}

Segmentation segment_scene(const Scene& scene, const SegmentationParams& params) {
  scene.check_consistent();
  validate(params);
  const PointFrame f = prepare(scene);
  check_input(scene, params, f);
  Segmentation out;
  out.valid_points = f.valid.size();
  out.method = resolve_method(scene, params);
  if (out.method == GrowthMethod::voxels) {
    const Eigen::Vector3f nan3(kNaN, kNaN, kNaN);
    out.normal.assign(scene.size(), nan3);
    out.curvature.assign(scene.size(), kNaN);
    detail::VoxelGrowth g = detail::grow_voxels(scene, f.valid, f.camera, f.depth, params, true,
                                                out.normal, out.curvature);
    out.voxels = g.voxels;
    out.merged_points = g.merged_points;
    out.dropped_points = g.dropped_points;
    out.min_segment_size = g.min_segment_size;
    number_segments(f, g.rank, static_cast<std::size_t>(g.num_ranks), out);
    return out;
  }
  out.min_segment_size = params.min_segment_size;
  out.organized_path = params.use_organized_fast_path && is_organized_single_view(scene);
  normals_for(scene, f, params, out.organized_path, out.normal, out.curvature);
  const std::vector<std::uint32_t> seeds = seed_order(f, out.curvature, params);
  if (out.organized_path) {
    Grown g = grow_organized(scene, f, out.normal, out.curvature, seeds, params);
    finish(scene, f, params, g, out);
  } else {
    VoxelGrid grid;
    Grown g = grow_unorganized(scene, f, out.normal, out.curvature, seeds, params, grid);
    finish(scene, f, params, g, out);
  }
  return out;
}

}  // namespace scenelab
