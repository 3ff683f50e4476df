// Private helpers shared by the office and home layouts (room_office.cpp, room_home.cpp): a
// RoomBuilder that appends boxes, pieces and instances to a RoomModel, wall frames, floor-space
// bookkeeping, flat surfaces that hold small objects, and colour palettes. Not installed.
#pragma once

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "scenelab/sim/random.hpp"
#include "scenelab/sim/room_model.hpp"

namespace scenelab::sim::detail {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

inline Eigen::Matrix3d rot_x(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX()).toRotationMatrix();
}
inline Eigen::Matrix3d rot_y(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix();
}
inline Eigen::Matrix3d rot_z(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
}

/// Frame on the floor at (x, y) turned by yaw about z.
inline Eigen::Isometry3d floor_frame(double x, double y, double yaw) {
  Eigen::Isometry3d f = Eigen::Isometry3d::Identity();
  f.translate(Eigen::Vector3d(x, y, 0.0));
  f.rotate(rot_z(yaw));
  return f;
}

/// F * translation(c) * r: a pose given in the local frame F.
inline Eigen::Isometry3d local_pose(const Eigen::Isometry3d& f, const Eigen::Vector3d& c,
                                    const Eigen::Matrix3d& r = Eigen::Matrix3d::Identity()) {
  Eigen::Isometry3d p = f;
  p.translate(c);
  p.rotate(r);
  return p;
}

/// An axis-aligned rectangle (room or surface coordinates).
struct Rect {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool overlaps(const Rect& o, double margin) const {
    return x0 < o.x1 + margin && o.x0 < x1 + margin && y0 < o.y1 + margin && o.y0 < y1 + margin;
  }
};

/// Axis-aligned footprint in the parent of F of the local rectangle [x0,x1] x [y0,y1].
inline Rect footprint(const Eigen::Isometry3d& f, double x0, double y0, double x1, double y1) {
  Rect r{1e9, 1e9, -1e9, -1e9};
  for (double x : {x0, x1})
    for (double y : {y0, y1}) {
      Eigen::Vector3d p = f * Eigen::Vector3d(x, y, 0.0);
      r.x0 = std::min(r.x0, p.x());
      r.y0 = std::min(r.y0, p.y());
      r.x1 = std::max(r.x1, p.x());
      r.y1 = std::max(r.y1, p.y());
    }
  return r;
}

/// A flat horizontal surface (desk top, shelf board, bed) that holds small objects. `frame` is
/// at the surface height; the usable area is [0, w] x [0, d] in its x, y.
struct Surface {
  Eigen::Isometry3d frame = Eigen::Isometry3d::Identity();
  double w = 0, d = 0;
  std::vector<Rect> used;
};

/// How the faces of one box are assigned to pieces.
enum class PieceMode {
  kByLabel,  ///< faces with equal labels share one new piece
  kPerFace,  ///< every face its own new piece
};

class RoomBuilder {
 public:
  RoomBuilder(RoomModel& room, Rng& rng) : room_(room), rng_(rng) {}

  RoomModel& room() { return room_; }
  Rng& rng() { return rng_; }

  /// Class index by name in the room's LabelSet; throws when absent (a bug in a layout).
  int cls(const char* name) const;
  /// New instance of `kind`; its LabelSet object is the one containing class `part` (or -1 when
  /// part is null: clutter).
  int instance(const std::string& kind, const char* part);
  int piece(int instance, int label);

  /// A box of full size `size` at `pose`, all faces labelled `label`, one new piece.
  int part(const Eigen::Isometry3d& pose, const Eigen::Vector3d& size, int inst, int label,
           Material mat, const Eigen::Vector3f& colour);
  /// A box whose faces all belong to the existing piece `pc` (several boxes, one part).
  int part_in_piece(const Eigen::Isometry3d& pose, const Eigen::Vector3d& size, int pc,
                    Material mat, const Eigen::Vector3f& colour);
  /// A box with per-face labels and a piece mode.
  int box(const Eigen::Isometry3d& pose, const Eigen::Vector3d& size, int inst,
          const std::array<int, 6>& labels, PieceMode mode, Material mat,
          const Eigen::Vector3f& colour);
  /// An unlabelled clutter box as its own instance.
  int clutter(const std::string& kind, const Eigen::Isometry3d& pose, const Eigen::Vector3d& size,
              Material mat, const Eigen::Vector3f& colour);

  // ---- floor space ----
  /// True when the footprint lies inside the room (with margin) and clear of everything placed.
  bool floor_free(const Rect& r, double margin = 0.05) const;
  void occupy(const Rect& r) { floor_used_.push_back(r); }

  // ---- wall space ----
  /// True when the rectangle [t0, t1] x [z0, z1] of wall `side` (t along the wall as in
  /// wall_frame, z up) is clear, by `margin`, of every window and panel placed on that wall.
  bool wall_free(int side, const Rect& r, double margin = 0.05) const;
  void occupy_wall(int side, const Rect& r) { wall_used_.push_back({side, r}); }

  /// Frame on the floor against wall `side` (0: y=0, 1: x=W, 2: y=D, 3: x=0) at distance t
  /// along the wall and `off` from it; local x runs along the wall, local y into the room.
  Eigen::Isometry3d wall_frame(int side, double t, double off) const;
  double wall_length(int side) const { return side % 2 == 0 ? room_.width : room_.depth; }

  /// Places a w x d footprint against a random wall (tries `tries` times); returns false when
  /// no spot was free. On success `frame` is the object's wall frame (x along wall, y inward).
  bool place_against_wall(double w, double d, Eigen::Isometry3d& frame, int tries = 40,
                          int side = -1);

  /// Finds a spot for a sx x sy footprint (turned by yaw) on `s`; returns its centre in the
  /// surface's local coordinates, or false.
  bool place_on(Surface& s, double sx, double sy, double yaw, Eigen::Vector2d& centre,
                double margin = 0.02, int tries = 30);

  Eigen::Vector3f jitter(const Eigen::Vector3f& c, double amount);
  /// A rotation by a random angle in [lo_deg, hi_deg] about a random horizontal axis: the
  /// unevenness of floors, seats and mattresses (real flat classes have normal_z 0.995-0.999).
  Eigen::Matrix3d uneven(double lo_deg, double hi_deg);

 private:
  RoomModel& room_;
  Rng& rng_;
  std::vector<Rect> floor_used_;
  std::vector<std::pair<int, Rect>> wall_used_;  ///< (side, [t0, t1] x [z0, z1])
};

// ---- palettes (linear-ish RGB in [0,1]) ----
Eigen::Vector3f pick(Rng& rng, const std::vector<Eigen::Vector3f>& palette);
const std::vector<Eigen::Vector3f>& wall_paints();
const std::vector<Eigen::Vector3f>& woods();
const std::vector<Eigen::Vector3f>& laminates();
const std::vector<Eigen::Vector3f>& fabrics();
const std::vector<Eigen::Vector3f>& carpets();
const std::vector<Eigen::Vector3f>& plastics();
const std::vector<Eigen::Vector3f>& book_covers();
const std::vector<Eigen::Vector3f>& brights();

/// Floor tiles, walls (split into panels and height bands, some with windows) and ceiling.
/// Returns nothing; all pieces are separate wall / floor instances.
void build_structure(RoomBuilder& b, double window_probability, double band_top);

/// A paper stack, a book (lying) or a small clutter item on a surface; false when no room.
bool put_paper(RoomBuilder& b, Surface& s);
bool put_lying_books(RoomBuilder& b, Surface& s, int max_books);
bool put_small_clutter(RoomBuilder& b, Surface& s);

/// Flat panels on walls: doors and (per kind) pictures or boards, unlabelled clutter that
/// occludes the walls; a door also keeps its swing area free. Each panel lies clear of the windows
/// and of the panels already on its wall, and a door's swing clear of the floor space reserved so
/// far; a panel that finds no such spot in 10 tries is left out.
struct WallPanelSpec {
  const char* name = "picture";  ///< kind of a panel that is not a door
  double door_probability = 0.4;
  double door_width = 0.85;
  double width_lo = 0.3, width_hi = 0.9;    ///< panel width
  double height_lo = 0.3, height_hi = 0.7;  ///< panel height
  double bottom_lo = 1.1, bottom_hi = 1.5;  ///< height of a panel's lower edge
  double thickness = 0.03;
};
void put_wall_panels(RoomBuilder& b, int n, const WallPanelSpec& spec);

void build_office(RoomBuilder& b, const RoomParams& params);
void build_home(RoomBuilder& b, const RoomParams& params);

}  // namespace scenelab::sim::detail
