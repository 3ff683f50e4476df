// Test-only diagnostic for the simulated-scene criterion: per impure segment (majority part below
// 95% of it), its size and the parts it holds, each with its object kind, label, point count, mean
// normal, mean colour and its mean offset along the segment's dominant normal, so that merged
// part pairs can be told apart (flush coplanar faces, a leak round a crease, a step).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <iomanip>
#include <map>
#include <ostream>
#include <string>
#include <tuple>
#include <vector>

#include "scenelab/core/scene.hpp"
#include "scenelab/segmentation/segmentation.hpp"
#include "scenelab/sim/room_model.hpp"

namespace scenelab::testing {

/// Part id -> "kind#instance/label" (label "-" when the piece has none), from a representative
/// piece of each part.
inline std::map<std::int32_t, std::string> part_names(const sim::RoomModel& room,
                                                      const Scene& scene,
                                                      const std::vector<std::int32_t>& part) {
  std::map<std::int32_t, std::string> names;
  for (std::size_t p = 0; p < scene.size(); ++p) {
    if (part[p] == kNone || names.count(part[p]) > 0) continue;
    const sim::Piece& piece = room.pieces[static_cast<std::size_t>(scene.segment[p])];
    names[part[p]] = room.objects[static_cast<std::size_t>(piece.instance)].kind + "#" +
                     std::to_string(piece.instance) + "/" +
                     (piece.label >= 0 ? room.labels.names[static_cast<std::size_t>(piece.label)]
                                       : std::string("-"));
  }
  return names;
}

/// Writes one block per impure segment to `out`, largest impure segments first; `min_points`
/// skips small ones. Returns the number of points in impure segments.
inline std::size_t dump_impure_segments(const sim::RoomModel& room, const Scene& scene,
                                        const Segmentation& seg,
                                        const std::vector<std::int32_t>& part, std::ostream& out,
                                        int min_points = 500) {
  const std::map<std::int32_t, std::string> names = part_names(room, scene, part);
  auto part_name = [&](std::int32_t pt) { return names.at(pt); };
  struct Acc {
    int n = 0;
    Eigen::Vector3d normal = Eigen::Vector3d::Zero(), xyz = Eigen::Vector3d::Zero(),
                    rgb = Eigen::Vector3d::Zero();
  };
  std::vector<std::map<std::int32_t, Acc>> comp(static_cast<std::size_t>(seg.num_segments));
  std::vector<Eigen::Vector3d> seg_normal(comp.size(), Eigen::Vector3d::Zero());
  for (std::size_t p = 0; p < scene.size(); ++p) {
    const std::int32_t s = seg.segment[p];
    if (s == kNone || part[p] == kNone) continue;
    Acc& a = comp[static_cast<std::size_t>(s)][part[p]];
    ++a.n;
    a.normal += seg.normal[p].cast<double>();
    a.xyz += scene.xyz[p].cast<double>();
    if (scene.has_rgb())
      a.rgb += Eigen::Vector3d(scene.rgb[p][0], scene.rgb[p][1], scene.rgb[p][2]);
    seg_normal[static_cast<std::size_t>(s)] += seg.normal[p].cast<double>();
  }
  std::vector<std::pair<int, std::size_t>> impure;
  for (std::size_t s = 0; s < comp.size(); ++s) {
    int total = 0, best = 0;
    for (const auto& [pt, a] : comp[s]) {
      total += a.n;
      best = std::max(best, a.n);
    }
    if (total >= min_points && best < 0.95 * total) impure.emplace_back(total, s);
  }
  std::sort(impure.rbegin(), impure.rend());
  std::size_t lost = 0;
  out << std::fixed << std::setprecision(3);
  for (const auto& [total, s] : impure) {
    lost += static_cast<std::size_t>(total);
    const Eigen::Vector3d n = seg_normal[s].normalized();
    out << "  segment " << s << ": " << total << " points, normal (" << n.transpose() << ")\n";
    std::vector<std::pair<int, std::int32_t>> parts;
    for (const auto& [pt, a] : comp[s]) parts.emplace_back(a.n, pt);
    std::sort(parts.rbegin(), parts.rend());
    for (std::size_t k = 0; k < parts.size() && k < 6; ++k) {
      const Acc& a = comp[s].at(parts[k].second);
      const Eigen::Vector3d mn = a.normal.normalized(), mx = a.xyz / a.n, mc = a.rgb / a.n;
      out << "    " << std::setw(7) << a.n << " " << std::setw(5) << 100.0 * a.n / total << "% "
          << part_name(parts[k].second) << " normal (" << mn.transpose() << ") at ("
          << mx.transpose() << ") offset " << n.dot(mx) << " rgb (" << std::setprecision(0)
          << mc.transpose() << std::setprecision(3) << ")\n";
    }
  }
  return lost;
}

/// Writes one line per segment, smallest first: its points, its majority part, that part's share
/// of it, the part's points in the scene and how many segments the part is the majority of (the
/// small segments that a count limit would have to merge, and what they are).
inline void dump_segment_majorities(const sim::RoomModel& room, const Scene& scene,
                                    const Segmentation& seg, const std::vector<std::int32_t>& part,
                                    std::ostream& out) {
  const std::map<std::int32_t, std::string> names = part_names(room, scene, part);
  std::map<std::int32_t, int> part_points;
  for (std::size_t p = 0; p < scene.size(); ++p)
    if (part[p] != kNone) ++part_points[part[p]];
  std::vector<std::map<std::int32_t, int>> comp(static_cast<std::size_t>(seg.num_segments));
  for (std::size_t p = 0; p < scene.size(); ++p)
    if (seg.segment[p] != kNone && part[p] != kNone)
      ++comp[static_cast<std::size_t>(seg.segment[p])][part[p]];
  std::vector<std::tuple<int, std::int32_t, int>> rows;  // (total, majority part, its points)
  std::map<std::int32_t, int> majority_of;
  for (const auto& c : comp) {
    int total = 0, best = 0;
    std::int32_t best_part = kNone;
    for (const auto& [pt, n] : c) {
      total += n;
      if (n > best) best = n, best_part = pt;
    }
    rows.emplace_back(total, best_part, best);
    if (best_part != kNone) ++majority_of[best_part];
  }
  std::sort(rows.begin(), rows.end());
  out << std::fixed << std::setprecision(3);
  for (const auto& [total, pt, best] : rows) {
    if (pt == kNone) continue;
    out << "  " << std::setw(7) << total << " " << names.at(pt) << " "
        << static_cast<double>(best) / total << " part " << part_points.at(pt) << " in "
        << majority_of.at(pt) << "\n";
  }
}

}  // namespace scenelab::testing
