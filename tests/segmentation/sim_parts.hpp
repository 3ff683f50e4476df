// Ground-truth parts of a simulated scene for segmentation quality, in the paper's sense: one
// labelled part of one object. sim/'s Scene::segment holds finer physical pieces (wall bands and
// panels, floor tiles) that no segmentation can (or should) tell apart; see docs/segmentation.md.
#pragma once

#include <cmath>
#include <cstdint>
#include <map>
#include <tuple>
#include <vector>

#include "scenelab/core/scene.hpp"
#include "scenelab/sim/room_model.hpp"

namespace scenelab::testing {

/// Per point: a ground-truth part id (kNone where the point has no piece). A part is the
/// (instance, label) of the point's piece, with two exceptions for the room's structure, whose
/// instances sim/ splits only to mimic real segment sizes: every wall piece whose room-facing
/// face (box +y, the wall frame's "into the room" axis) lies in one plane is one part (one wall:
/// its panels, height bands and window jambs; a recessed window pane is a plane of its own), and
/// every floor tile is one part (the floor). Unlabelled clutter is its own instance, so its own
/// part; so are an object's unlabelled pieces ((instance, kNone)).
inline std::vector<std::int32_t> sim_parts(const sim::RoomModel& room, const Scene& scene) {
  using Key = std::tuple<int, long, long, long, long>;  // (kind, a, b, c, d)
  std::map<Key, std::int32_t> ids;
  std::vector<std::int32_t> part_of_piece(room.pieces.size(), kNone);
  auto id_of = [&](const Key& k) {
    return ids.emplace(k, static_cast<std::int32_t>(ids.size())).first->second;
  };
  for (const sim::Box& b : room.boxes)
    for (int f = 0; f < 6; ++f) {
      const std::int32_t pc = b.piece[static_cast<std::size_t>(f)];
      if (pc < 0 || part_of_piece[static_cast<std::size_t>(pc)] != kNone) continue;
      const sim::Piece& piece = room.pieces[static_cast<std::size_t>(pc)];
      const std::string& kind = room.objects[static_cast<std::size_t>(piece.instance)].kind;
      Key key{0, piece.instance, piece.label, 0, 0};
      if (kind == "floor") {
        key = Key{1, 0, 0, 0, 0};
      } else if (kind == "wall") {
        const Eigen::Vector3d n = b.pose.linear().col(1);
        const double offset = n.dot(b.pose * Eigen::Vector3d(0.0, b.half.y(), 0.0));
        key = Key{2, std::lround(n.x() * 100), std::lround(n.y() * 100), std::lround(n.z() * 100),
                  std::lround(offset * 100)};
      }
      part_of_piece[static_cast<std::size_t>(pc)] = id_of(key);
    }
  std::vector<std::int32_t> part(scene.size(), kNone);
  for (std::size_t p = 0; p < scene.size() && p < scene.segment.size(); ++p) {
    const std::int32_t pc = scene.segment[p];
    if (pc >= 0 && static_cast<std::size_t>(pc) < part_of_piece.size())
      part[p] = part_of_piece[static_cast<std::size_t>(pc)];
  }
  return part;
}

}  // namespace scenelab::testing
