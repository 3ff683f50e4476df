// The shared part of the procedural layouts: RoomBuilder bookkeeping, palettes, the room
// structure (floor tiles, wall panels with windows, ceiling), generate_room() and check_room().
#include "room_builder.hpp"

#include <algorithm>
#include <bit>
#include <cstdint>

#include "scenelab/core/error.hpp"

namespace scenelab::sim {
namespace detail {

int RoomBuilder::cls(const char* name) const {
  const int k = room_.labels.index_of(name);
  if (k < 0) throw InvalidArgument(std::string("class ") + name + " not in " + room_.kind, "sim");
  return k;
}

int RoomBuilder::instance(const std::string& kind, const char* part) {
  ObjectInstance o;
  o.kind = kind;
  if (part != nullptr) {
    const int k = cls(part);
    for (std::size_t j = 0; j < room_.labels.objects.size(); ++j) {
      const auto& parts = room_.labels.objects[j];
      if (std::find(parts.begin(), parts.end(), k) != parts.end()) o.object = static_cast<int>(j);
    }
  }
  room_.objects.push_back(o);
  return static_cast<int>(room_.objects.size()) - 1;
}

int RoomBuilder::piece(int inst, int label) {
  room_.pieces.push_back(Piece{inst, label});
  return static_cast<int>(room_.pieces.size()) - 1;
}

int RoomBuilder::part(const Eigen::Isometry3d& pose, const Eigen::Vector3d& size, int inst,
                      int label, Material mat, const Eigen::Vector3f& colour) {
  return part_in_piece(pose, size, piece(inst, label), mat, colour);
}

int RoomBuilder::part_in_piece(const Eigen::Isometry3d& pose, const Eigen::Vector3d& size, int pc,
                               Material mat, const Eigen::Vector3f& colour) {
  Box bx;
  bx.pose = pose;
  bx.half = 0.5 * size;
  bx.instance = room_.pieces[pc].instance;
  bx.label.fill(room_.pieces[pc].label);
  bx.piece.fill(pc);
  bx.material.fill(mat);
  bx.colour = colour;
  bx.texture_seed = static_cast<std::uint32_t>(rng_.next());
  room_.boxes.push_back(bx);
  return static_cast<int>(room_.boxes.size()) - 1;
}

int RoomBuilder::box(const Eigen::Isometry3d& pose, const Eigen::Vector3d& size, int inst,
                     const std::array<int, 6>& labels, PieceMode mode, Material mat,
                     const Eigen::Vector3f& colour) {
  Box bx;
  bx.pose = pose;
  bx.half = 0.5 * size;
  bx.instance = inst;
  bx.material.fill(mat);
  bx.colour = colour;
  bx.texture_seed = static_cast<std::uint32_t>(rng_.next());
  for (int f = 0; f < 6; ++f) {
    bx.label[f] = labels[f];
    int pc = -1;
    if (mode == PieceMode::kByLabel)
      for (int g = 0; g < f; ++g)
        if (labels[g] == labels[f]) pc = bx.piece[g];
    bx.piece[f] = pc >= 0 ? pc : piece(inst, labels[f]);
  }
  room_.boxes.push_back(bx);
  return static_cast<int>(room_.boxes.size()) - 1;
}

int RoomBuilder::clutter(const std::string& kind, const Eigen::Isometry3d& pose,
                         const Eigen::Vector3d& size, Material mat, const Eigen::Vector3f& colour) {
  return part(pose, size, instance("clutter:" + kind, nullptr), kNone, mat, colour);
}

bool RoomBuilder::floor_free(const Rect& r, double margin) const {
  if (r.x0 < 0.0 || r.y0 < 0.0 || r.x1 > room_.width || r.y1 > room_.depth) return false;
  for (const auto& u : floor_used_)
    if (r.overlaps(u, margin)) return false;
  return true;
}

bool RoomBuilder::wall_free(int side, const Rect& r, double margin) const {
  for (const auto& [s, u] : wall_used_)
    if (s == side && r.overlaps(u, margin)) return false;
  return true;
}

Eigen::Isometry3d RoomBuilder::wall_frame(int side, double t, double off) const {
  const double w = room_.width, d = room_.depth;
  switch (side) {
    case 0:
      return floor_frame(t, off, 0.0);
    case 1:
      return floor_frame(w - off, t, 0.5 * kPi);
    case 2:
      return floor_frame(w - t, d - off, kPi);
    default:
      return floor_frame(off, d - t, 1.5 * kPi);
  }
}

bool RoomBuilder::place_against_wall(double w, double d, Eigen::Isometry3d& frame, int tries,
                                     int side) {
  for (int i = 0; i < tries; ++i) {
    const int s = side >= 0 ? side : rng_.uniform_int(0, 3);
    const double len = wall_length(s);
    if (len < w + 0.1) continue;
    const double t = rng_.uniform(0.05, len - w - 0.05);
    const double off = rng_.uniform(0.02, 0.08);
    Eigen::Isometry3d f = wall_frame(s, t, off);
    const Rect r = footprint(f, 0.0, 0.0, w, d);
    if (!floor_free(r)) continue;
    occupy(r);
    frame = f;
    return true;
  }
  return false;
}

bool RoomBuilder::place_on(Surface& s, double sx, double sy, double yaw, Eigen::Vector2d& centre,
                           double margin, int tries) {
  const double c = std::abs(std::cos(yaw)), sn = std::abs(std::sin(yaw));
  const double ex = 0.5 * (c * sx + sn * sy), ey = 0.5 * (sn * sx + c * sy);
  if (2 * ex + 2 * margin > s.w || 2 * ey + 2 * margin > s.d) return false;
  for (int i = 0; i < tries; ++i) {
    const double x = rng_.uniform(ex + margin, s.w - ex - margin);
    const double y = rng_.uniform(ey + margin, s.d - ey - margin);
    const Rect r{x - ex, y - ey, x + ex, y + ey};
    bool ok = true;
    for (const auto& u : s.used) ok = ok && !r.overlaps(u, margin);
    if (!ok) continue;
    s.used.push_back(r);
    centre = Eigen::Vector2d(x, y);
    return true;
  }
  return false;
}

Eigen::Vector3f RoomBuilder::jitter(const Eigen::Vector3f& c, double amount) {
  Eigen::Vector3f out = c;
  const float scale = static_cast<float>(1.0 + rng_.uniform(-amount, amount));
  for (int i = 0; i < 3; ++i)
    out[i] = std::clamp(c[i] * scale + static_cast<float>(rng_.uniform(-0.3, 0.3) * amount), 0.02f,
                        0.98f);
  return out;
}

Eigen::Matrix3d RoomBuilder::uneven(double lo_deg, double hi_deg) {
  const double phi = rng_.uniform(0.0, 2 * kPi), angle = rng_.uniform(lo_deg, hi_deg) * kDeg;
  return Eigen::AngleAxisd(angle, Eigen::Vector3d(std::cos(phi), std::sin(phi), 0.0))
      .toRotationMatrix();
}

Eigen::Vector3f pick(Rng& rng, const std::vector<Eigen::Vector3f>& palette) {
  return palette[static_cast<std::size_t>(
      rng.uniform_int(0, static_cast<int>(palette.size()) - 1))];
}

#define SCENELAB_PALETTE(name, ...)                              \
  const std::vector<Eigen::Vector3f>& name() {                   \
    static const std::vector<Eigen::Vector3f> p = {__VA_ARGS__}; \
    return p;                                                    \
  }
using V = Eigen::Vector3f;
SCENELAB_PALETTE(wall_paints, V(0.86f, 0.85f, 0.80f), V(0.90f, 0.88f, 0.82f),
                 V(0.80f, 0.82f, 0.84f), V(0.85f, 0.80f, 0.70f), V(0.75f, 0.80f, 0.72f),
                 V(0.88f, 0.86f, 0.70f), V(0.78f, 0.76f, 0.80f))
SCENELAB_PALETTE(woods, V(0.62f, 0.45f, 0.28f), V(0.72f, 0.56f, 0.36f), V(0.45f, 0.30f, 0.18f),
                 V(0.80f, 0.66f, 0.46f), V(0.35f, 0.22f, 0.14f))
SCENELAB_PALETTE(laminates, V(0.78f, 0.74f, 0.66f), V(0.60f, 0.60f, 0.60f), V(0.90f, 0.90f, 0.88f),
                 V(0.70f, 0.55f, 0.38f), V(0.40f, 0.40f, 0.42f))
SCENELAB_PALETTE(fabrics, V(0.15f, 0.15f, 0.18f), V(0.20f, 0.25f, 0.45f), V(0.55f, 0.15f, 0.12f),
                 V(0.35f, 0.40f, 0.30f), V(0.60f, 0.55f, 0.45f), V(0.30f, 0.30f, 0.32f),
                 V(0.70f, 0.65f, 0.55f), V(0.45f, 0.20f, 0.35f))
SCENELAB_PALETTE(carpets, V(0.35f, 0.36f, 0.38f), V(0.30f, 0.33f, 0.42f), V(0.42f, 0.36f, 0.30f),
                 V(0.50f, 0.47f, 0.42f), V(0.62f, 0.50f, 0.36f))
SCENELAB_PALETTE(plastics, V(0.08f, 0.08f, 0.09f), V(0.20f, 0.20f, 0.22f), V(0.75f, 0.74f, 0.70f),
                 V(0.55f, 0.55f, 0.56f), V(0.85f, 0.85f, 0.83f))
SCENELAB_PALETTE(book_covers, V(0.65f, 0.10f, 0.10f), V(0.10f, 0.25f, 0.55f),
                 V(0.15f, 0.45f, 0.20f), V(0.85f, 0.75f, 0.20f), V(0.90f, 0.90f, 0.88f),
                 V(0.10f, 0.10f, 0.10f), V(0.55f, 0.35f, 0.60f), V(0.90f, 0.45f, 0.15f))
SCENELAB_PALETTE(brights, V(0.85f, 0.20f, 0.15f), V(0.20f, 0.55f, 0.85f), V(0.95f, 0.80f, 0.20f),
                 V(0.30f, 0.70f, 0.35f), V(0.90f, 0.90f, 0.90f), V(0.10f, 0.10f, 0.10f))
#undef SCENELAB_PALETTE

void build_structure(RoomBuilder& b, double window_probability, double band_top) {
  RoomModel& room = b.room();
  Rng& rng = b.rng();
  const int wall = b.cls("wall"), floor = b.cls("floor");
  // Floor: tiles of about a real floor segment's size (the paper's segmentation breaks floors
  // at occluders and by noise; one floor plane would be one 4 m segment).
  const Eigen::Vector3f carpet = pick(rng, carpets());
  const Material floor_mat = rng.bernoulli(0.5) ? Material::kCarpet : Material::kTile;
  const int nx = std::max(1, static_cast<int>(std::round(room.width / rng.uniform(1.0, 1.4))));
  const int ny = std::max(1, static_cast<int>(std::round(room.depth / rng.uniform(1.0, 1.4))));
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      const double x0 = room.width * i / nx, x1 = room.width * (i + 1) / nx;
      const double y0 = room.depth * j / ny, y1 = room.depth * (j + 1) / ny;
      const int inst = b.instance("floor", "floor");
      b.part(
          local_pose(Eigen::Isometry3d::Identity(),
                     Eigen::Vector3d(0.5 * (x0 + x1), 0.5 * (y0 + y1), -0.01), b.uneven(2.5, 5.0)),
          Eigen::Vector3d(x1 - x0, y1 - y0, 0.02), inst, floor, floor_mat, carpet);
    }
  // Ceiling (unlabelled).
  b.clutter("ceiling",
            local_pose(Eigen::Isometry3d::Identity(),
                       Eigen::Vector3d(0.5 * room.width, 0.5 * room.depth, room.height + 0.01)),
            Eigen::Vector3d(room.width + 0.4, room.depth + 0.4, 0.02), Material::kPaint,
            Eigen::Vector3f(0.92f, 0.92f, 0.92f));
  // Walls: panels along each wall, each split into three height bands; some panels on the
  // window wall carry a recessed glass window (labelled wall, as in the Cornell label map).
  const Eigen::Vector3f paint = pick(rng, wall_paints());
  const int window_side = rng.uniform_int(0, 3);
  const double thickness = 0.1;
  for (int side = 0; side < 4; ++side) {
    const double len = b.wall_length(side);
    double t = 0.0;
    while (t < len - 1e-6) {
      double w = rng.uniform(0.7, 1.4);
      if (len - (t + w) < 0.45) w = len - t;
      const double c1 = rng.uniform(0.5, 0.85), c2 = rng.uniform(band_top - 0.3, band_top);
      const bool window = side == window_side && w > 0.8 && rng.bernoulli(window_probability);
      std::vector<std::pair<double, double>> bands;
      double sill = 0.0, head = 0.0;
      if (window) {
        sill = rng.uniform(0.8, 1.0);
        head = std::min(room.height - 0.3, rng.uniform(1.9, 2.2));
        bands = {{0.0, std::min(c1, sill)}, {std::min(c1, sill), sill}, {head, room.height}};
      } else {
        bands = {{0.0, c1}, {c1, c2}, {c2, room.height}};
      }
      // Wall frame: local x along the wall, y into the room; the wall body lies at y < 0.
      const Eigen::Isometry3d f = b.wall_frame(side, t, 0.0);
      const Eigen::Vector3f colour = b.jitter(paint, 0.02);
      for (const auto& [z0, z1] : bands) {
        if (z1 - z0 < 0.05) continue;
        const int inst = b.instance("wall", "wall");
        b.part(local_pose(f, Eigen::Vector3d(0.5 * w, -0.5 * thickness, 0.5 * (z0 + z1))),
               Eigen::Vector3d(w, thickness, z1 - z0), inst, wall, Material::kPaint, colour);
      }
      if (window) {
        b.occupy_wall(side, Rect{t, sill, t + w, head});
        const double inset = rng.uniform(0.04, 0.1), margin = 0.08;
        const int inst = b.instance("wall", "wall");  // window: raw label 33 -> wall
        b.part(local_pose(f, Eigen::Vector3d(0.5 * w, -inset - 0.05, 0.5 * (sill + head))),
               Eigen::Vector3d(w - 2 * margin, 0.1, head - sill), inst, wall, Material::kGlass,
               Eigen::Vector3f(0.75f, 0.82f, 0.90f));
        // Frame jambs (wall colour) around the recess.
        for (double x : {0.5 * margin, w - 0.5 * margin})
          b.part(local_pose(f, Eigen::Vector3d(x, -0.5 * thickness, 0.5 * (sill + head))),
                 Eigen::Vector3d(margin, thickness, head - sill), b.instance("wall", "wall"), wall,
                 Material::kPaint, colour);
      }
      t += w;
    }
  }
}

bool put_paper(RoomBuilder& b, Surface& s) {
  Rng& rng = b.rng();
  const double sx = rng.uniform(0.32, 0.50), sy = rng.uniform(0.21, 0.31);
  const double th = rng.uniform(0.01, 0.05);
  const double yaw = rng.uniform(-0.6, 0.6);
  Eigen::Vector2d c;
  if (!b.place_on(s, sx, sy, yaw, c)) return false;
  const int inst = b.instance("paper", "paper");
  b.part(
      local_pose(s.frame, Eigen::Vector3d(c.x(), c.y(), 0.5 * th), rot_z(yaw) * b.uneven(0.5, 2.5)),
      Eigen::Vector3d(sx, sy, th), inst, b.cls("paper"), Material::kPaper,
      b.jitter(Eigen::Vector3f(0.93f, 0.93f, 0.90f), 0.03));
  return true;
}

bool put_lying_books(RoomBuilder& b, Surface& s, int max_books) {
  Rng& rng = b.rng();
  const double sx = rng.uniform(0.27, 0.35), sy = rng.uniform(0.18, 0.24);
  const double yaw = rng.uniform(-0.5, 0.5);
  Eigen::Vector2d c;
  if (!b.place_on(s, sx + 0.02, sy + 0.02, yaw, c)) return false;
  const int n = max_books > 1 && rng.bernoulli(0.4) ? 2 : 1;
  // A stack is one "books" instance and piece (the real data labels stacks and rows "books").
  const int inst = b.instance("books", "book");
  const int pc = b.piece(inst, b.cls("book"));
  const Eigen::Matrix3d tilt = b.uneven(1.5, 4.0);
  double z = 0.0;
  for (int i = 0; i < n; ++i) {
    const double th = rng.uniform(0.012, 0.035);
    const double bx = sx - rng.uniform(0.0, 0.04), by = sy - rng.uniform(0.0, 0.03);
    const double yw = yaw + rng.uniform(-0.04, 0.04);
    b.part_in_piece(
        local_pose(s.frame, Eigen::Vector3d(c.x(), c.y(), z + 0.5 * th), rot_z(yw) * tilt),
        Eigen::Vector3d(bx, by, th), pc, Material::kBook, pick(rng, book_covers()));
    z += th;
  }
  return true;
}

void put_wall_panels(RoomBuilder& b, int n, const WallPanelSpec& spec) {
  constexpr int kTries = 10;
  Rng& rng = b.rng();
  for (int k = 0; k < n; ++k) {
    const int side_first = rng.uniform_int(0, 3);
    const bool door = rng.bernoulli(spec.door_probability);
    const double w = door ? spec.door_width : rng.uniform(spec.width_lo, spec.width_hi);
    const double h = door ? 2.05 : rng.uniform(spec.height_lo, spec.height_hi);
    if (b.wall_length(side_first) < w + 0.4) continue;  // (no wall is this short: rooms >= 3.2 m)
    // A panel must lie clear of the windows and of the panels already on its wall, and a door's
    // swing (0.8 m from the wall) clear of the floor space reserved so far; else other spots are
    // drawn (session 21), or the panel is left out. The first spot and the colour are drawn from
    // the room's stream as before this check, the other spots from a stream of their own. So a
    // room whose panels all lie clear at their first spots is what it was before the check; a
    // moved door moves what is placed after it (its swing is reserved elsewhere), and a panel left
    // out moves everything drawn after it (its box draws no texture seed).
    const double t_first = rng.uniform(0.2, b.wall_length(side_first) - w - 0.2);
    const double z_first = door ? 0.0 : rng.uniform(spec.bottom_lo, spec.bottom_hi);
    const Eigen::Vector3f colour = door ? pick(rng, woods()) : pick(rng, brights());
    Rng other(hash_combine(std::bit_cast<std::uint64_t>(w) ^ std::bit_cast<std::uint64_t>(t_first),
                           static_cast<std::uint64_t>(k)));
    for (int i = 0; i < kTries; ++i) {
      const int side = i == 0 ? side_first : other.uniform_int(0, 3);
      const double len = b.wall_length(side);
      if (len < w + 0.4) continue;
      const double t = i == 0 ? t_first : other.uniform(0.2, len - w - 0.2);
      const double z0 = door || i == 0 ? z_first : other.uniform(spec.bottom_lo, spec.bottom_hi);
      const Rect spot{t, z0, t + w, z0 + h};
      const Eigen::Isometry3d f = b.wall_frame(side, t, 0.0);
      // (From 1 cm off the wall: on a turned wall frame a corner at 0 can round to just outside
      // the room, which floor_free refuses.)
      const Rect swing = footprint(f, 0.0, 0.01, w, 0.8);
      if (!b.wall_free(side, spot) || (door && !b.floor_free(swing, 0.0))) continue;
      b.clutter(door ? "door" : spec.name,
                local_pose(f, Eigen::Vector3d(0.5 * w, 0.5 * spec.thickness, z0 + 0.5 * h)),
                Eigen::Vector3d(w, spec.thickness, h), door ? Material::kWood : Material::kPaper,
                colour);
      b.occupy_wall(side, spot);
      if (door) b.occupy(swing);
      break;
    }
  }
}

bool put_small_clutter(RoomBuilder& b, Surface& s) {
  Rng& rng = b.rng();
  const int kind = rng.uniform_int(0, 4);
  const char* names[] = {"mug", "bottle", "phone", "pen_holder", "box"};
  Eigen::Vector3d size;
  switch (kind) {
    case 0:
      size = {0.08, 0.08, 0.10};
      break;
    case 1:
      size = {0.07, 0.07, rng.uniform(0.18, 0.28)};
      break;
    case 2:
      size = {0.18, 0.20, 0.06};
      break;
    case 3:
      size = {0.08, 0.08, 0.11};
      break;
    default:
      size = {rng.uniform(0.1, 0.3), rng.uniform(0.1, 0.25), rng.uniform(0.05, 0.2)};
      break;
  }
  const double yaw = rng.uniform(0.0, kPi);
  Eigen::Vector2d c;
  if (!b.place_on(s, size.x(), size.y(), yaw, c)) return false;
  b.clutter(names[kind],
            local_pose(s.frame, Eigen::Vector3d(c.x(), c.y(), 0.5 * size.z()), rot_z(yaw)), size,
            kind == 4 ? Material::kPaper : Material::kPlastic, pick(rng, brights()));
  return true;
}

}  // namespace detail

RoomModel generate_room(const std::string& kind, std::uint64_t seed, const RoomParams& params) {
  if (kind != "office" && kind != "home")
    throw InvalidArgument("unknown scene kind '" + kind + "' (expected office or home)", "sim");
  if (!(params.clutter >= 0.0 && params.clutter <= 10.0))
    throw InvalidArgument("clutter must be in [0, 10]", "RoomParams");
  RoomModel room;
  room.kind = kind;
  room.labels = LabelSet::builtin(kind);
  Rng rng(hash_combine(seed, kind == "office" ? 0x0ff1ceULL : 0x401eULL));
  detail::RoomBuilder b(room, rng);
  if (kind == "office")
    detail::build_office(b, params);
  else
    detail::build_home(b, params);
  check_room(room);
  return room;
}

void check_room(const RoomModel& room) {
  const int k = room.labels.size();
  const auto n_pieces = static_cast<std::int32_t>(room.pieces.size());
  const auto n_objects = static_cast<std::int32_t>(room.objects.size());
  for (std::size_t i = 0; i < room.boxes.size(); ++i) {
    const Box& bx = room.boxes[i];
    const std::string where = "room box " + std::to_string(i);
    if (bx.instance < 0 || bx.instance >= n_objects)
      throw InvalidArgument("instance " + std::to_string(bx.instance) + " out of range", where);
    if (!(bx.half.array() > 0.0).all()) throw InvalidArgument("non-positive size", where);
    for (int f = 0; f < 6; ++f) {
      if (bx.label[f] != kNone && (bx.label[f] < 0 || bx.label[f] >= k))
        throw InvalidArgument("label " + std::to_string(bx.label[f]) + " out of range", where);
      if (bx.piece[f] < 0 || bx.piece[f] >= n_pieces)
        throw InvalidArgument("piece " + std::to_string(bx.piece[f]) + " out of range", where);
      const Piece& p = room.pieces[bx.piece[f]];
      if (p.label != bx.label[f] || p.instance != bx.instance)
        throw InvalidArgument("face " + std::to_string(f) + " disagrees with its piece", where);
      const ObjectInstance& o = room.objects[bx.instance];
      if (bx.label[f] != kNone) {
        if (o.object < 0)
          throw InvalidArgument("labelled face on clutter instance " + o.kind, where);
        const auto& parts = room.labels.objects[o.object];
        if (std::find(parts.begin(), parts.end(), bx.label[f]) == parts.end())
          throw InvalidArgument(
              "label " + room.labels.names[bx.label[f]] + " is not a part of object " + o.kind,
              where);
      }
    }
  }
}

}  // namespace scenelab::sim
