// Test support: the observable-boundary oracle, a segmentation computed from the ground truth
// that cuts only where the data shows a boundary. Ground-truth parts are split into planar faces;
// faces (of any parts) that touch, are parallel, flush and of the same colour are joined, because
// no test at the sensor's level can separate them. Scored like SlowSimulatedQuality, it bounds
// what a segmentation that cuts only at observable boundaries can reach (docs/segmentation.md,
// "The observable-boundary bound").
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <numeric>
#include <stdexcept>
#include <string>
#include <tuple>
#include <unordered_map>
#include <utility>
#include <vector>

#include "scenelab/core/error.hpp"
#include "scenelab/core/scene.hpp"
#include "scenelab/sim/renderer.hpp"
#include "scenelab/sim/room_model.hpp"
#include "scenelab/sim/simulate.hpp"

namespace scenelab::testing {

/// Every choice of the oracle. The defaults are the geometric version (i) on exact positions.
struct OracleParams {
  double voxel_size = 0.015;      ///< adjacency: points in 26-adjacent (or the same) voxels touch
  double split_angle_deg = 3.0;   ///< face split: one face's exact normals within this
  double split_offset = 0.001;    ///< face split: exact planes within this along the normal (m)
  double parallel_deg = 3.0;      ///< join: the two faces' normals within this (same orientation)
  double flush = 0.001;           ///< join: contact bands' mean offset along the normal at most
  bool colour_by_scatter = true;  ///< join colour: |mean a - mean b| <= the bands' pooled
                                  ///< per-point RMS colour scatter; false: <= colour_limit
  double colour_limit = 20.0;     ///< 8-bit Euclidean RGB, used when !colour_by_scatter
  int min_contact_points = 10;    ///< each side of a contact needs this many band points
  bool joins = true;              ///< false: no face is joined to any other
};

/// The faces of the ground-truth parts: connected planar regions of one part each.
struct FaceSplit {
  std::vector<std::int32_t> face;  ///< per point; kNone where the part is kNone
  int num_faces = 0;
  std::vector<std::int32_t> face_part;       ///< per face
  std::vector<Eigen::Vector3d> face_normal;  ///< per face: mean exact normal (unit)
  std::vector<std::int64_t> face_size;       ///< per face: points
};

/// Two faces that touch, with what the data shows at their contact. Band A: the points of face a
/// in voxels within one voxel (26-neighbourhood) of a voxel holding points of face b; band B
/// likewise. Offset and colours are band means.
struct Contact {
  std::int32_t a = 0, b = 0;  ///< faces, a < b
  std::int64_t points_a = 0, points_b = 0;
  double angle_deg = 180.0;      ///< between the faces' normals
  double offset = 0.0;           ///< |n . (mean band A - mean band B)|, n the mean normal
  double colour_distance = 0.0;  ///< |mean colour A - mean colour B|
  double colour_scatter = 0.0;   ///< sqrt((var A + var B) / 2), var = mean |c - mean|^2
  bool joined = false;
};

/// The join rule on one contact's measurements.
inline bool join_rule(const Contact& c, const OracleParams& p) {
  if (!p.joins || c.points_a < p.min_contact_points || c.points_b < p.min_contact_points)
    return false;
  const double colour_limit = p.colour_by_scatter ? c.colour_scatter : p.colour_limit;
  return c.angle_deg <= p.parallel_deg && c.offset <= p.flush && c.colour_distance <= colour_limit;
}

struct OracleResult {
  std::vector<Contact> contacts;      ///< every touching face pair, sorted by (a, b)
  std::vector<std::int32_t> segment;  ///< per point: component of joined faces (kNone: no face)
  int num_segments = 0;               ///< ids ordered by decreasing size
  /// Per point: after the greedy dilution (an impure component merged into a touching segment
  /// when the union is pure, i.e. its majority part covers >= purity of it).
  std::vector<std::int32_t> diluted;
  int num_diluted = 0;
  /// Share of the points with a face that lie in faces joined to a face of another part.
  double joined_share = 0.0;
};

namespace oracle_detail {

inline constexpr std::int64_t kCoordBias = 1 << 20;

inline std::uint64_t voxel_key(const Eigen::Vector3f& x, double voxel) {
  std::uint64_t key = 0;
  for (int d = 0; d < 3; ++d) {
    const double c = std::floor(static_cast<double>(x[d]) / voxel);
    if (!(std::abs(c) < kCoordBias - 2))
      throw InvalidArgument("point coordinate out of the voxel range", "observable_oracle");
    key = (key << 21) | static_cast<std::uint64_t>(static_cast<std::int64_t>(c) + kCoordBias);
  }
  return key;
}

inline std::uint64_t shifted(std::uint64_t key, int dx, int dy, int dz) {
  const auto field = [&](int i) { return static_cast<std::int64_t>((key >> (21 * i)) & 0x1fffff); };
  const std::int64_t x = field(2) + dx, y = field(1) + dy, z = field(0) + dz;
  return (static_cast<std::uint64_t>(x) << 42) | (static_cast<std::uint64_t>(y) << 21) |
         static_cast<std::uint64_t>(z);
}

struct UnionFind {
  std::vector<std::int32_t> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::int32_t find(std::int32_t x) {
    while (parent[static_cast<std::size_t>(x)] != x) {
      auto& px = parent[static_cast<std::size_t>(x)];
      px = parent[static_cast<std::size_t>(px)];
      x = px;
    }
    return x;
  }
  bool unite(std::int32_t a, std::int32_t b) {
    a = find(a);
    b = find(b);
    if (a == b) return false;
    if (b < a) std::swap(a, b);
    parent[static_cast<std::size_t>(b)] = a;  // the smaller id is the root: deterministic
    return true;
  }
};

inline double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.dot(b), -1.0, 1.0)) * 180.0 / 3.14159265358979323846;
}

/// Dense ids of `root[i]` ordered by decreasing size (ties: smallest first member).
inline std::vector<std::int32_t> order_by_size(const std::vector<std::int32_t>& root,
                                               const std::vector<std::int64_t>& weight,
                                               int& count) {
  std::map<std::int32_t, std::pair<std::int64_t, std::size_t>> total;  // root -> (size, first)
  for (std::size_t i = 0; i < root.size(); ++i) {
    auto [it, fresh] = total.emplace(root[i], std::make_pair(std::int64_t{0}, i));
    it->second.first += weight[i];
  }
  std::vector<std::pair<std::int64_t, std::size_t>> order;
  std::map<std::size_t, std::int32_t> root_of_first;
  for (const auto& [r, sf] : total) {
    order.emplace_back(-sf.first, sf.second);
    root_of_first[sf.second] = r;
  }
  std::sort(order.begin(), order.end());
  std::map<std::int32_t, std::int32_t> id;
  for (std::size_t k = 0; k < order.size(); ++k)
    id[root_of_first[order[k].second]] = static_cast<std::int32_t>(k);
  count = static_cast<int>(order.size());
  std::vector<std::int32_t> out(root.size());
  for (std::size_t i = 0; i < root.size(); ++i) out[i] = id[root[i]];
  return out;
}

}  // namespace oracle_detail

/// Splits every part into faces: points of one part are grouped per voxel into cells of one
/// plane (exact normal within split_angle_deg of the cell's first point, plane offset within
/// split_offset), and cells of one part in 26-adjacent voxels are joined when their planes agree
/// the same way. `xyz` and `normal` are the exact (noise-free) positions and unit normals.
inline FaceSplit split_faces(const std::vector<Eigen::Vector3f>& xyz,
                             const std::vector<Eigen::Vector3f>& normal,
                             const std::vector<std::int32_t>& part, const OracleParams& p = {}) {
  if (xyz.size() != part.size() || normal.size() != part.size())
    throw InvalidArgument("xyz, normal and part sizes differ", "split_faces");
  using oracle_detail::angle_deg;
  struct Cell {
    std::int32_t part;
    Eigen::Vector3d n, x;  // representative: the first point's normal and position
  };
  std::vector<Cell> cells;
  // (voxel, part) -> cells; the part is folded into the map key's second level.
  std::unordered_map<std::uint64_t, std::vector<std::int32_t>> cells_of_voxel;
  std::vector<std::int32_t> cell_of(part.size(), kNone);
  auto fits = [&](const Cell& c, const Eigen::Vector3d& n, const Eigen::Vector3d& x) {
    return angle_deg(c.n, n) <= p.split_angle_deg && std::abs(c.n.dot(x - c.x)) <= p.split_offset &&
           std::abs(n.dot(x - c.x)) <= p.split_offset;
  };
  for (std::size_t i = 0; i < part.size(); ++i) {
    if (part[i] == kNone || !xyz[i].allFinite()) continue;
    const Eigen::Vector3d n = normal[i].cast<double>().normalized(), x = xyz[i].cast<double>();
    auto& list = cells_of_voxel[oracle_detail::voxel_key(xyz[i], p.voxel_size)];
    std::int32_t found = kNone;
    for (std::int32_t c : list)
      if (cells[static_cast<std::size_t>(c)].part == part[i] &&
          fits(cells[static_cast<std::size_t>(c)], n, x)) {
        found = c;
        break;
      }
    if (found == kNone) {
      found = static_cast<std::int32_t>(cells.size());
      cells.push_back({part[i], n, x});
      list.push_back(found);
    }
    cell_of[i] = found;
  }
  oracle_detail::UnionFind uf(cells.size());
  for (const auto& [key, list] : cells_of_voxel)
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells_of_voxel.find(oracle_detail::shifted(key, dx, dy, dz));
          if (it == cells_of_voxel.end()) continue;
          for (std::int32_t c : list)
            for (std::int32_t d : it->second) {
              const Cell& a = cells[static_cast<std::size_t>(c)];
              const Cell& b = cells[static_cast<std::size_t>(d)];
              if (c != d && a.part == b.part && fits(a, b.n, b.x)) uf.unite(c, d);
            }
        }
  // Face ids in order of first point.
  FaceSplit s;
  s.face.assign(part.size(), kNone);
  std::unordered_map<std::int32_t, std::int32_t> face_of_root;
  std::vector<Eigen::Vector3d> normal_sum;
  for (std::size_t i = 0; i < part.size(); ++i) {
    if (cell_of[i] == kNone) continue;
    const std::int32_t r = uf.find(cell_of[i]);
    const auto [it, fresh] = face_of_root.emplace(r, static_cast<std::int32_t>(s.face_part.size()));
    if (fresh) {
      s.face_part.push_back(part[i]);
      s.face_size.push_back(0);
      normal_sum.push_back(Eigen::Vector3d::Zero());
    }
    const auto f = static_cast<std::size_t>(it->second);
    s.face[i] = it->second;
    ++s.face_size[f];
    normal_sum[f] += normal[i].cast<double>().normalized();
  }
  s.num_faces = static_cast<int>(s.face_part.size());
  for (const Eigen::Vector3d& n : normal_sum) s.face_normal.push_back(n.normalized());
  return s;
}

/// Every contact of two faces, measured on the positions `xyz` (the exact ones for the geometric
/// version, the fused noisy cloud for the sensor-level one) and the colours `rgb`, at voxel size
/// `voxel`; `joined` is false (join_contacts() decides). Sorted by (a, b).
inline std::vector<Contact> measure_contacts(const FaceSplit& faces,
                                             const std::vector<Eigen::Vector3f>& xyz,
                                             const std::vector<Rgb>& rgb, double voxel = 0.015) {
  if (xyz.size() != faces.face.size() || rgb.size() != faces.face.size())
    throw InvalidArgument("xyz, rgb and face sizes differ", "measure_contacts");
  struct Stats {
    std::int64_t n = 0;
    Eigen::Vector3d x = Eigen::Vector3d::Zero(), c = Eigen::Vector3d::Zero();
    double c2 = 0.0;
    void add(const Stats& o) {
      n += o.n;
      x += o.x;
      c += o.c;
      c2 += o.c2;
    }
  };
  // Per voxel: the cells (face, stats) of the faces with points in it.
  std::unordered_map<std::uint64_t, std::int32_t> voxel_index;
  std::vector<std::vector<std::pair<std::int32_t, Stats>>> voxels;
  for (std::size_t i = 0; i < xyz.size(); ++i) {
    const std::int32_t f = faces.face[i];
    if (f == kNone || !xyz[i].allFinite()) continue;
    const auto [it, fresh] = voxel_index.emplace(oracle_detail::voxel_key(xyz[i], voxel),
                                                 static_cast<std::int32_t>(voxels.size()));
    if (fresh) voxels.emplace_back();
    auto& list = voxels[static_cast<std::size_t>(it->second)];
    auto cell = std::find_if(list.begin(), list.end(), [&](const auto& e) { return e.first == f; });
    if (cell == list.end()) {
      list.emplace_back(f, Stats{});
      cell = list.end() - 1;
    }
    const Eigen::Vector3d c(rgb[i][0], rgb[i][1], rgb[i][2]);
    cell->second.add({1, xyz[i].cast<double>(), c, c.squaredNorm()});
  }
  // Bands: (f, g) -> stats of f's cells within one voxel of a cell of g.
  std::unordered_map<std::uint64_t, Stats> band;
  std::vector<std::int32_t> near;
  for (const auto& [key, index] : voxel_index) {
    near.clear();
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = voxel_index.find(oracle_detail::shifted(key, dx, dy, dz));
          if (it == voxel_index.end()) continue;
          for (const auto& e : voxels[static_cast<std::size_t>(it->second)])
            near.push_back(e.first);
        }
    std::sort(near.begin(), near.end());
    near.erase(std::unique(near.begin(), near.end()), near.end());
    for (const auto& [f, st] : voxels[static_cast<std::size_t>(index)])
      for (std::int32_t g : near)
        if (g != f)
          band[(static_cast<std::uint64_t>(f) << 32) | static_cast<std::uint32_t>(g)].add(st);
  }
  std::vector<Contact> contacts;
  for (const auto& [key, sa] : band) {
    const auto a = static_cast<std::int32_t>(key >> 32),
               b = static_cast<std::int32_t>(key & 0xffffffffu);
    if (a > b) continue;
    const Stats& sb =
        band.at((static_cast<std::uint64_t>(b) << 32) | static_cast<std::uint32_t>(a));
    Contact c;
    c.a = a;
    c.b = b;
    c.points_a = sa.n;
    c.points_b = sb.n;
    const Eigen::Vector3d& na = faces.face_normal[static_cast<std::size_t>(a)];
    const Eigen::Vector3d& nb = faces.face_normal[static_cast<std::size_t>(b)];
    c.angle_deg = oracle_detail::angle_deg(na, nb);
    const Eigen::Vector3d n = (na + nb).norm() > 1e-9 ? (na + nb).normalized() : na;
    const double ia = 1.0 / static_cast<double>(sa.n), ib = 1.0 / static_cast<double>(sb.n);
    c.offset = std::abs(n.dot(sa.x * ia - sb.x * ib));
    const Eigen::Vector3d ca = sa.c * ia, cb = sb.c * ib;
    c.colour_distance = (ca - cb).norm();
    const double va = std::max(0.0, sa.c2 * ia - ca.squaredNorm());
    const double vb = std::max(0.0, sb.c2 * ib - cb.squaredNorm());
    c.colour_scatter = std::sqrt(0.5 * (va + vb));
    contacts.push_back(c);
  }
  std::sort(contacts.begin(), contacts.end(), [](const Contact& x, const Contact& y) {
    return std::tie(x.a, x.b) < std::tie(y.a, y.b);
  });
  return contacts;
}

/// The oracle on measured contacts: joins faces by join_rule, returns the components and their
/// greedy dilution (`purity` as in QualityParams).
inline OracleResult join_contacts(const FaceSplit& faces, std::vector<Contact> contacts,
                                  const OracleParams& p = {}, double purity = 0.95) {
  OracleResult r;
  r.contacts = std::move(contacts);
  for (Contact& c : r.contacts) c.joined = join_rule(c, p);
  // Components of joined faces.
  const auto nf = static_cast<std::size_t>(faces.num_faces);
  oracle_detail::UnionFind uf(nf);
  std::vector<char> cross_joined(nf, 0);
  for (const Contact& c : r.contacts) {
    if (!c.joined) continue;
    uf.unite(c.a, c.b);
    if (faces.face_part[static_cast<std::size_t>(c.a)] !=
        faces.face_part[static_cast<std::size_t>(c.b)])
      cross_joined[static_cast<std::size_t>(c.a)] = cross_joined[static_cast<std::size_t>(c.b)] = 1;
  }
  std::vector<std::int32_t> root(nf);
  for (std::size_t f = 0; f < nf; ++f) root[f] = uf.find(static_cast<std::int32_t>(f));
  std::vector<std::int32_t> comp =
      oracle_detail::order_by_size(root, faces.face_size, r.num_segments);
  std::int64_t total = 0, joined = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    total += faces.face_size[f];
    if (cross_joined[f]) joined += faces.face_size[f];
  }
  r.joined_share = total > 0 ? static_cast<double>(joined) / static_cast<double>(total) : 0.0;
  // Greedy dilution over the components: part composition per component, touching components
  // from the contacts (both bands at least min_contact_points).
  const auto nc = static_cast<std::size_t>(r.num_segments);
  std::vector<std::map<std::int32_t, std::int64_t>> mix(nc);
  for (std::size_t f = 0; f < nf; ++f)
    mix[static_cast<std::size_t>(comp[f])][faces.face_part[f]] += faces.face_size[f];
  std::vector<std::vector<std::int32_t>> touching(nc);
  for (const Contact& c : r.contacts) {
    const std::int32_t x = comp[static_cast<std::size_t>(c.a)],
                       y = comp[static_cast<std::size_t>(c.b)];
    if (x == y || c.points_a < p.min_contact_points || c.points_b < p.min_contact_points) continue;
    touching[static_cast<std::size_t>(x)].push_back(y);
    touching[static_cast<std::size_t>(y)].push_back(x);
  }
  auto size_of = [](const std::map<std::int32_t, std::int64_t>& m) {
    std::int64_t s = 0, best = 0;
    for (const auto& [pt, n] : m) {
      s += n;
      best = std::max(best, n);
    }
    return std::make_pair(s, best);
  };
  oracle_detail::UnionFind group(nc);
  bool changed = true;
  while (changed) {
    changed = false;
    for (std::size_t c = 0; c < nc; ++c) {  // components in decreasing size
      const std::int32_t gc = group.find(static_cast<std::int32_t>(c));
      const auto [sc, bc] = size_of(mix[static_cast<std::size_t>(gc)]);
      if (static_cast<double>(bc) >= purity * static_cast<double>(sc)) continue;  // pure
      std::int32_t best = kNone;
      std::int64_t best_size = 0;
      std::map<std::int32_t, std::int64_t> best_mix;
      for (std::size_t m = 0; m < nc; ++m) {
        if (group.find(static_cast<std::int32_t>(m)) != gc) continue;
        for (std::int32_t t : touching[m]) {
          const std::int32_t gt = group.find(t);
          if (gt == gc) continue;
          std::map<std::int32_t, std::int64_t> u = mix[static_cast<std::size_t>(gc)];
          for (const auto& [pt, n] : mix[static_cast<std::size_t>(gt)]) u[pt] += n;
          const auto [su, bu] = size_of(u);
          const std::int64_t st = size_of(mix[static_cast<std::size_t>(gt)]).first;
          if (static_cast<double>(bu) >= purity * static_cast<double>(su) &&
              (st > best_size || (st == best_size && gt < best))) {
            best = gt;
            best_size = st;
            best_mix = std::move(u);
          }
        }
      }
      if (best == kNone) continue;
      group.unite(gc, best);
      mix[static_cast<std::size_t>(group.find(gc))] = std::move(best_mix);
      changed = true;
    }
  }
  std::vector<std::int32_t> groot(nc);
  std::vector<std::int64_t> gweight(nc);
  for (std::size_t c = 0; c < nc; ++c) {
    groot[c] = group.find(static_cast<std::int32_t>(c));
    gweight[c] = 0;
  }
  for (std::size_t f = 0; f < nf; ++f)
    gweight[static_cast<std::size_t>(comp[f])] += faces.face_size[f];
  std::vector<std::int32_t> gid = oracle_detail::order_by_size(groot, gweight, r.num_diluted);
  r.segment.assign(faces.face.size(), kNone);
  r.diluted.assign(faces.face.size(), kNone);
  for (std::size_t i = 0; i < faces.face.size(); ++i) {
    const std::int32_t f = faces.face[i];
    if (f == kNone) continue;
    r.segment[i] = comp[static_cast<std::size_t>(f)];
    r.diluted[i] = gid[static_cast<std::size_t>(r.segment[i])];
  }
  return r;
}

/// measure_contacts() then join_contacts().
inline OracleResult observable_oracle(const FaceSplit& faces,
                                      const std::vector<Eigen::Vector3f>& xyz,
                                      const std::vector<Rgb>& rgb, const OracleParams& p = {},
                                      double purity = 0.95) {
  return join_contacts(faces, measure_contacts(faces, xyz, rgb, p.voxel_size), p, purity);
}

/// sim/'s noise-free geometry of a captured scene: per point, the face its ray hit (an index
/// into Renderer::faces()), its exact position (the ray from the view's true pose meeting that
/// face) and the face's normal, from plan_views() and Renderer::rasterize() with the same
/// parameters capture_scene() used. Throws when a face's piece disagrees with Scene::segment.
struct SimExactGeometry {
  std::vector<Eigen::Vector3f> xyz, normal;
  std::vector<std::int32_t> face;
};

inline SimExactGeometry sim_exact_geometry(const sim::RoomModel& room, const sim::SimParams& params,
                                           const Scene& scene) {
  const std::vector<sim::ViewPlan> plans = sim::plan_views(room, params);
  const sim::Renderer renderer(room);
  const Intrinsics k = params.kinect.intrinsics();
  SimExactGeometry g;
  g.xyz.assign(scene.size(), Eigen::Vector3f::Constant(std::nanf("")));
  g.normal.assign(scene.size(), Eigen::Vector3f::Zero());
  g.face.assign(scene.size(), kNone);
  std::vector<std::vector<std::size_t>> points_of_view(plans.size());
  for (std::size_t p = 0; p < scene.size(); ++p)
    points_of_view.at(static_cast<std::size_t>(scene.view.at(p))).push_back(p);
  std::vector<float> depth;
  std::vector<std::int32_t> face;
  for (std::size_t v = 0; v < plans.size(); ++v) {
    if (points_of_view[v].empty()) continue;
    renderer.rasterize(plans[v].true_pose, k, depth, face);
    for (std::size_t p : points_of_view[v]) {
      const int u = scene.pixel_u[p], row = scene.pixel_v[p];
      const std::size_t idx = static_cast<std::size_t>(row) * k.width + u;
      const std::int32_t f = face[idx];
      if (f == kNone || renderer.faces()[static_cast<std::size_t>(f)].piece != scene.segment[p])
        throw InvalidArgument("point " + std::to_string(p) + ": rasterized face disagrees",
                              "sim_exact_geometry");
      const double z = depth[idx];
      const Eigen::Vector3d pc((u - k.cx) / k.fx * z, (row - k.cy) / k.fy * z, z);
      g.xyz[p] = (plans[v].true_pose * pc).cast<float>();
      g.normal[p] = renderer.faces()[static_cast<std::size_t>(f)].normal.cast<float>();
      g.face[p] = f;
    }
  }
  return g;
}

}  // namespace scenelab::testing
