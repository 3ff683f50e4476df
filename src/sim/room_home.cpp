// The procedural home room (bedroom or living room): beds with sides, pillows and folded
// quilts; sofas with seat and back cushions and arms; bookshelves with rows of books; tables
// with leg frames or posts and drawers (desks, dining and side tables, night stands); chairs;
// laptops on tables or beds; unlabelled clutter (TV, wardrobe, lamps, boxes, doors, pictures).
#include "room_builder.hpp"

#include <algorithm>

namespace scenelab::sim::detail {
namespace {

using Eigen::Vector3d;
using Eigen::Vector3f;

// A tilted soft box (pillow, folded quilt) resting on surface s at c.
void tilted_soft(RoomBuilder& b, const Surface& s, const Eigen::Vector2d& c, double yaw,
                 const Vector3d& size, double tilt, int inst, int label, const Vector3f& colour) {
  // Lift so the lowest edge touches the surface: tilt about the box's local x axis.
  const double lift = 0.5 * (size.y() * std::abs(std::sin(tilt)) + size.z() * std::cos(tilt));
  b.part(local_pose(s.frame, Vector3d(c.x(), c.y(), lift), rot_z(yaw) * rot_x(tilt)), size, inst,
         label, Material::kFabric, colour);
}

void laptop(RoomBuilder& b, Surface& s) {
  Rng& rng = b.rng();
  const double w = rng.uniform(0.30, 0.36), d = rng.uniform(0.21, 0.25);
  const double yaw = rng.uniform(-0.5, 0.5);
  Eigen::Vector2d c;
  if (!b.place_on(s, w, d + 0.05, yaw, c)) return;
  const int inst = b.instance("laptop", "laptopScreen");
  const Vector3f colour = pick(rng, plastics());
  const Eigen::Isometry3d f = local_pose(s.frame, Vector3d(c.x(), c.y(), 0), rot_z(yaw));
  b.part(local_pose(f, Vector3d(0, 0, 0.01)), Vector3d(w, d, 0.02), inst, kNone, Material::kPlastic,
         colour);
  const double tilt = rng.uniform(14.0, 32.0) * kDeg, sh = rng.uniform(0.22, 0.25);
  const Eigen::Isometry3d hinge = local_pose(f, Vector3d(0, -0.5 * d, 0.02), rot_x(tilt));
  const int k = b.part(local_pose(hinge, Vector3d(0, -0.004, 0.5 * sh)), Vector3d(w, 0.008, sh),
                       inst, b.cls("laptopScreen"), Material::kPlastic, colour);
  b.room().boxes[k].material[kPosY] = Material::kScreen;
}

// A table against a wall or free: top, legs (panels, leg frames or posts), optional drawers.
Surface table(RoomBuilder& b, const Eigen::Isometry3d& f, double w, double d, double h,
              int drawers) {
  Rng& rng = b.rng();
  const int inst = b.instance("table", "tableTop");
  const Vector3f colour = pick(rng, woods());
  const double t = rng.uniform(0.025, 0.05);
  b.part(local_pose(f, Vector3d(0.5 * w, 0.5 * d, h - 0.5 * t)), Vector3d(w, d, t), inst,
         b.cls("tableTop"), Material::kWood, colour);
  const int leg = b.cls("tableLeg");
  const double s = rng.uniform(0.04, 0.07);
  const double u = rng.uniform();
  if (drawers > 0 || u < 0.5) {  // side panels (cabinet-like: dressers, night stands, desks)
    const double pt = rng.uniform(0.02, 0.035), z0 = std::min(0.3, rng.uniform(0.08, 0.3) * h);
    for (double x : {0.5 * pt, w - 0.5 * pt})
      b.part(local_pose(f, Vector3d(x, 0.5 * d, 0.5 * (z0 + h - t))),
             Vector3d(pt, d - 0.02, h - t - z0), inst, leg, Material::kWood, colour);
  } else {  // leg frames: two legs and a rail at each end, one part each
    for (double x : {0.03 + 0.5 * s, w - 0.03 - 0.5 * s}) {
      const int pc = b.piece(inst, leg);
      for (double y : {0.04 + 0.5 * s, d - 0.04 - 0.5 * s})
        b.part_in_piece(local_pose(f, Vector3d(x, y, 0.5 * (h - t))), Vector3d(s, s, h - t), pc,
                        Material::kWood, colour);
      b.part_in_piece(local_pose(f, Vector3d(x, 0.5 * d, h - t - 0.06)),
                      Vector3d(0.025, d - 0.08, 0.1), pc, Material::kWood, colour);
    }
  }
  if (drawers > 0) {
    const double z1 = h - t;
    const double z0 = std::max(0.05, z1 - drawers * rng.uniform(0.2, 0.32));
    const double fh = (z1 - z0) / drawers;
    const int cols = static_cast<int>(std::ceil((w - 0.08) / 0.65));
    const double cw = (w - 0.08) / cols;
    b.part(local_pose(f, Vector3d(0.5 * w, 0.5 * d, 0.5 * (z0 + z1))),
           Vector3d(w - 0.07, d - 0.05, z1 - z0), inst, kNone, Material::kWood, colour);
    for (int i = 0; i < drawers; ++i)
      for (int c = 0; c < cols; ++c) {
        const double zc = z0 + (i + 0.5) * fh, xc = 0.04 + (c + 0.5) * cw;
        b.part(local_pose(f, Vector3d(xc, d - 0.015, zc)), Vector3d(cw - 0.01, 0.02, fh - 0.01),
               inst, b.cls("tableDrawer"), Material::kWood, b.jitter(colour, 0.04));
        b.clutter("knob", local_pose(f, Vector3d(xc, d + 0.005, zc)), Vector3d(0.04, 0.02, 0.03),
                  Material::kMetal, Vector3f(0.7f, 0.65f, 0.4f));
      }
  }
  Surface top;
  top.frame = local_pose(f, Vector3d(0, 0, h));
  top.w = w;
  top.d = d;
  return top;
}

// A wooden chair with seat at frame f (front +y).
void chair(RoomBuilder& b, const Eigen::Isometry3d& f) {
  Rng& rng = b.rng();
  const int inst = b.instance("chair", "chairBackRest");
  const Vector3f colour = pick(rng, woods());
  const double sh = rng.uniform(0.42, 0.48), sw = rng.uniform(0.40, 0.48);
  const double sd = rng.uniform(0.40, 0.46), st = rng.uniform(0.02, 0.04);
  const bool cushion = rng.bernoulli(0.4);
  b.part(local_pose(f, Vector3d(0, 0, sh - 0.5 * st), b.uneven(1.5, 4.0)), Vector3d(sw, sd, st),
         inst, b.cls("chairBase"), cushion ? Material::kFabric : Material::kWood,
         cushion ? pick(rng, fabrics()) : colour);
  const int legs = b.piece(inst, kNone);
  for (double x : {-0.5 * sw + 0.03, 0.5 * sw - 0.03})
    for (double y : {-0.5 * sd + 0.03, 0.5 * sd - 0.03})
      b.part_in_piece(local_pose(f, Vector3d(x, y, 0.5 * (sh - st))),
                      Vector3d(0.035, 0.035, sh - st), legs, Material::kWood, colour);
  const double recline = rng.uniform(6.0, 20.0) * kDeg;
  const double bw = rng.uniform(0.26, 0.40), bh = rng.uniform(0.14, 0.26);
  const double zb = sh + rng.uniform(0.12, 0.22);
  const Eigen::Isometry3d pivot = local_pose(f, Vector3d(0, -0.5 * sd + 0.02, sh), rot_x(recline));
  // Uprights (unlabelled) and the backrest panel.
  for (double x : {-0.5 * sw + 0.03, 0.5 * sw - 0.03})
    b.part_in_piece(local_pose(pivot, Vector3d(x, 0, 0.5 * (zb - sh + bh))),
                    Vector3d(0.03, 0.03, zb - sh + bh), legs, Material::kWood, colour);
  const int rest = b.cls("chairBackRest");
  b.box(local_pose(pivot, Vector3d(0, 0.0, zb - sh + 0.5 * bh)), Vector3d(bw, 0.025, bh), inst,
        {kNone, kNone, rest, kNone, kNone, kNone}, PieceMode::kByLabel, Material::kWood, colour);
}

void bed(RoomBuilder& b, const Eigen::Isometry3d& f, double w, double len) {
  Rng& rng = b.rng();
  const int inst = b.instance("bed", "bed");
  const int top = b.cls("bed"), side = b.cls("bedSide");
  const Vector3f frame_colour = pick(rng, woods());
  const Vector3f sheet = rng.bernoulli(0.5) ? Vector3f(0.9f, 0.9f, 0.88f) : pick(rng, fabrics());
  const double base_h = rng.uniform(0.24, 0.34), mt = rng.uniform(0.28, 0.36);
  const double top_h = base_h + mt;
  // Frame (unlabelled) and headboard.
  b.clutter("bed_frame", local_pose(f, Vector3d(0.5 * w, 0.5 * len, 0.5 * base_h)),
            Vector3d(w + 0.04, len + 0.04, base_h), Material::kWood, frame_colour);
  b.part(local_pose(f, Vector3d(0.5 * w, 0.03, 0.5 * (top_h + 0.45))),
         Vector3d(w + 0.06, 0.05, top_h + 0.45), inst, kNone, Material::kWood, frame_colour);
  // Mattress in two halves (head, foot): tops are "bed", sides "bedSide", each its own piece.
  const double split = len * rng.uniform(0.42, 0.58);
  const std::array<std::pair<double, double>, 2> halves{{{0.06, split}, {split, len}}};
  for (int i = 0; i < 2; ++i) {
    const auto [y0, y1] = halves[i];
    // Soft, uneven mattress and cover: each half sags by a few degrees.
    // The upper 6-10 cm (rounded edge) belongs to the top, as region growing merges it.
    const Eigen::Matrix3d sag = b.uneven(1.5, 4.0);
    const double band = rng.uniform(0.06, 0.1);
    const Eigen::Isometry3d half = local_pose(f, Vector3d(0.5 * w, 0.5 * (y0 + y1), base_h), sag);
    b.part(local_pose(half, Vector3d(0, 0, mt - 0.5 * band)), Vector3d(w, y1 - y0, band), inst, top,
           Material::kFabric, sheet);
    b.box(local_pose(half, Vector3d(0, 0, 0.5 * (mt - band))),
          Vector3d(w - 0.004, y1 - y0 - 0.004, mt - band), inst,
          {side, side, i == 1 ? side : kNone, kNone, kNone, kNone}, PieceMode::kPerFace,
          Material::kFabric, sheet);
  }
  Surface s;
  s.frame = local_pose(f, Vector3d(0, 0, top_h));
  s.w = w;
  s.d = len;
  // Pillows at the head, leaning on the headboard.
  const int n_pillows = w > 1.2 ? rng.uniform_int(1, 2) : 1;
  for (int i = 0; i < n_pillows; ++i) {
    const Vector3d ps{std::min(rng.uniform(0.45, 0.65), w / n_pillows - 0.04),
                      rng.uniform(0.25, 0.35), rng.uniform(0.07, 0.12)};
    const double x = (i + 0.5) * w / n_pillows;
    const double tilt = rng.uniform(8.0, 30.0) * kDeg;
    s.used.push_back(Rect{x - 0.5 * ps.x(), 0.0, x + 0.5 * ps.x(), 0.1 + ps.y()});
    tilted_soft(b, s, Eigen::Vector2d(x, 0.1 + 0.5 * ps.y()), rng.uniform(-0.1, 0.1), ps, -tilt,
                b.instance("pillow", "pillow"), b.cls("pillow"),
                b.jitter(rng.bernoulli(0.5) ? sheet : pick(rng, fabrics()), 0.05));
  }
  // Folded quilts / blankets lying on the bed.
  // A crumpled quilt: one instance made of tilted fold strips (ridges), each its own piece.
  if (rng.bernoulli(0.85)) {
    const int quilt = b.instance("quilt", "quilt");
    const Vector3f quilt_colour = pick(rng, fabrics());
    const int folds = rng.uniform_int(2, 5);
    for (int i = 0; i < folds; ++i) {
      const Vector3d qs{rng.uniform(0.3, 0.55), rng.uniform(0.12, 0.22), rng.uniform(0.03, 0.05)};
      const double yaw = rng.uniform(-0.5, 0.5), tilt = rng.uniform(15.0, 38.0) * kDeg;
      Eigen::Vector2d c;
      if (!b.place_on(s, qs.x(), qs.y() * 0.9, yaw, c, 0.0)) continue;
      tilted_soft(b, s, c, yaw, qs, i % 2 == 0 ? tilt : -tilt, quilt, b.cls("quilt"),
                  b.jitter(quilt_colour, 0.05));
    }
  }
  if (rng.bernoulli(0.25)) laptop(b, s);
  if (rng.bernoulli(0.2)) put_lying_books(b, s, 2);
}

void sofa(RoomBuilder& b, const Eigen::Isometry3d& f, int seats, double width) {
  Rng& rng = b.rng();
  const int inst = b.instance("sofa", "sofaBase");
  const Vector3f fabric = pick(rng, fabrics());
  const double cw_drawn = rng.uniform(0.55, 0.85), arm_w = rng.uniform(0.15, 0.26);
  // The sofa stays within the `width` its spot was reserved for (session 21: until then any sofa
  // could be wider, one seat by up to 0.37 m, two or three by up to 0.62 m, into the next wall or
  // what stood beside it): narrower cushions.
  const double cw = std::min(cw_drawn, (width - 2 * arm_w) / seats);
  const double depth = rng.uniform(0.8, 0.95), seat_top = rng.uniform(0.40, 0.46);
  const double ct = rng.uniform(0.07, 0.12), base_top = seat_top - ct;
  const double w = seats * cw + 2 * arm_w;
  // Frame (unlabelled): the base under the cushions and the back.
  b.part(local_pose(f, Vector3d(0.5 * w, 0.5 * depth, 0.5 * base_top)),
         Vector3d(w - 2 * arm_w, depth, base_top), inst, kNone, Material::kFabric,
         b.jitter(fabric, 0.05));
  const double back_t = rng.uniform(0.12, 0.2), back_h = rng.uniform(0.7, 0.85);
  b.part(local_pose(f, Vector3d(0.5 * w, 0.5 * back_t, 0.5 * back_h)), Vector3d(w, back_t, back_h),
         inst, kNone, Material::kFabric, fabric);
  const int base = b.cls("sofaBase"), rest = b.cls("sofaBackRest"), arm = b.cls("sofaArm");
  const double cushion_back = rng.uniform(0.15, 0.2);
  for (int i = 0; i < seats; ++i) {
    const double x = arm_w + (i + 0.5) * cw;
    b.part(local_pose(f, Vector3d(x, back_t + 0.5 * (depth - back_t) + 0.02, base_top + 0.5 * ct)),
           Vector3d(cw - 0.01, depth - back_t - 0.02, ct), inst, base, Material::kFabric,
           b.jitter(fabric, 0.03));
    const double bh = rng.uniform(0.30, 0.40), recline = rng.uniform(18.0, 30.0) * kDeg;
    const Eigen::Isometry3d pivot =
        local_pose(f, Vector3d(x, back_t + cushion_back, seat_top), rot_x(recline));
    b.part(local_pose(pivot, Vector3d(0, -0.5 * cushion_back, 0.5 * bh)),
           Vector3d(cw - 0.02, cushion_back, bh), inst, rest, Material::kFabric,
           b.jitter(fabric, 0.03));
  }
  const double arm_top = seat_top + rng.uniform(0.12, 0.24), arm_d = rng.uniform(0.4, 0.58);
  // Arms: the top and the inner face are sofaArm; outer side and front are unlabelled (the
  // real data's sofaSide / sofaFrontBelowSeat).
  for (int side = 0; side < 2; ++side) {
    const double x = side == 0 ? 0.5 * arm_w : w - 0.5 * arm_w;
    const int inner = side == 0 ? arm : kNone, outer = side == 0 ? kNone : arm;
    b.box(local_pose(f, Vector3d(x, depth - 0.5 * arm_d, 0.5 * arm_top)),
          Vector3d(arm_w, arm_d, arm_top), inst, {inner, outer, kNone, kNone, arm, kNone},
          PieceMode::kByLabel, Material::kFabric, fabric);
  }
  for (double x : {0.5 * arm_w, w - 0.5 * arm_w})  // rear part of the arm, under the back
    b.part(local_pose(f, Vector3d(x, 0.5 * (depth - arm_d), 0.5 * (arm_top - 0.05))),
           Vector3d(arm_w, depth - arm_d, arm_top - 0.05), inst, kNone, Material::kFabric, fabric);
}

// A bookcase against a wall: boards and sides are shelfRack pieces; rows of books stand on boards.
void bookshelf(RoomBuilder& b, const Eigen::Isometry3d& f, double w, double d, double h) {
  Rng& rng = b.rng();
  const int inst = b.instance("shelf", "shelfRack");
  const int rack = b.cls("shelfRack");
  const Vector3f colour = rng.bernoulli(0.5) ? pick(rng, woods()) : pick(rng, laminates());
  const double t = 0.025;
  for (double x : {0.5 * t, w - 0.5 * t})
    b.part(local_pose(f, Vector3d(x, 0.5 * d, 0.5 * h)), Vector3d(t, d, h), inst, rack,
           Material::kWood, colour);
  b.part(local_pose(f, Vector3d(0.5 * w, 0.005, 0.5 * h)), Vector3d(w, 0.01, h), inst, kNone,
         Material::kWood, b.jitter(colour, 0.1));
  const bool divider = w > 0.75;
  if (divider)
    b.part(local_pose(f, Vector3d(0.5 * w, 0.5 * d, 0.5 * h)), Vector3d(t, d, h), inst, rack,
           Material::kWood, colour);
  const int n_boards = std::max(2, static_cast<int>(h / rng.uniform(0.3, 0.38)) + 1);
  for (int i = 0; i < n_boards; ++i) {
    const double z =
        i == 0 ? 0.05 : (i == n_boards - 1 ? h - 0.5 * t : 0.05 + i * (h - 0.05) / (n_boards - 1));
    const int cells = divider ? 2 : 1;
    for (int c = 0; c < cells; ++c) {
      const double cx0 = c == 0 ? t : 0.5 * w + 0.5 * t;
      const double cx1 = divider && c == 0 ? 0.5 * w - 0.5 * t : w - t;
      const double cw = cx1 - cx0;
      b.part(local_pose(f, Vector3d(cx0 + 0.5 * cw, 0.5 * d, z - 0.5 * t), b.uneven(1.5, 3.5)),
             Vector3d(cw, d, t), inst, rack, Material::kWood, colour);
      if (i == n_boards - 1 || !rng.bernoulli(0.7)) continue;
      // A row of books: one "books" instance and piece (the real data labels rows "books").
      const double space = std::min(0.36, (h - 0.05) / (n_boards - 1) - 0.03);
      const double row_w = std::min(0.32, cw * rng.uniform(0.25, 0.6));
      const double x_start = cx0 + rng.uniform(0.0, cw - row_w);
      const int binst = b.instance("books", "book");
      const int pc = b.piece(binst, b.cls("book"));
      double x = x_start;
      while (x < x_start + row_w - 0.02) {
        const double bt = rng.uniform(0.015, 0.05), bh = std::min(space, rng.uniform(0.14, 0.22));
        const double bd = std::min(d - 0.03, rng.uniform(0.12, 0.22));
        b.part_in_piece(local_pose(f, Vector3d(x + 0.5 * bt, 0.02 + 0.5 * bd, z + 0.5 * bh)),
                        Vector3d(bt, bd, bh), pc, Material::kBook, pick(rng, book_covers()));
        x += bt + 0.002;
      }
    }
  }
}

void home_clutter(RoomBuilder& b, int n) {
  Rng& rng = b.rng();
  const char* names[] = {"tv_stand", "wardrobe", "lamp", "box", "plant", "basket", "fridge"};
  for (int i = 0; i < n; ++i) {
    const int k = rng.uniform_int(0, 6);
    Vector3d size;
    switch (k) {
      case 0:
        size = {rng.uniform(0.8, 1.4), rng.uniform(0.35, 0.5), rng.uniform(0.4, 0.6)};
        break;
      case 1:
        size = {rng.uniform(0.8, 1.5), rng.uniform(0.5, 0.65), rng.uniform(1.7, 2.1)};
        break;
      case 2:
        size = {0.3, 0.3, rng.uniform(1.2, 1.7)};
        break;
      case 6:
        size = {0.65, 0.65, rng.uniform(1.5, 1.8)};
        break;
      default:
        size = {rng.uniform(0.25, 0.5), rng.uniform(0.25, 0.5), rng.uniform(0.2, 0.6)};
    }
    Eigen::Isometry3d f;
    if (!b.place_against_wall(size.x(), size.y(), f, 20)) continue;
    const Material mat = k == 1 || k == 0 ? Material::kWood : Material::kPlastic;
    b.clutter(names[k], local_pose(f, 0.5 * size), size, mat,
              mat == Material::kWood ? pick(rng, woods()) : pick(rng, brights()));
    if (k == 0) {  // a TV on the stand
      const double tw = rng.uniform(0.6, 1.0);
      b.clutter("tv", local_pose(f, Vector3d(0.5 * size.x(), 0.5 * size.y(), size.z() + 0.3)),
                Vector3d(tw, 0.06, 0.6 * tw), Material::kScreen, Vector3f(0.05f, 0.05f, 0.06f));
    }
  }
  // Pictures and doors on walls.
  put_wall_panels(b, rng.uniform_int(1, 3), WallPanelSpec{});
}

}  // namespace

void build_home(RoomBuilder& b, const RoomParams& params) {
  RoomModel& room = b.room();
  Rng& rng = b.rng();
  room.width = rng.uniform(3.4, 5.6);
  room.depth = rng.uniform(3.2, 5.0);
  room.height = rng.uniform(2.4, 2.8);
  room.light = Vector3d(0.5 * room.width, 0.5 * room.depth, room.height - 0.05);
  build_structure(b, 0.5, 1.45);
  room.robot_xy = Eigen::Vector2d(0.5 * room.width + rng.uniform(-0.3, 0.3),
                                  0.5 * room.depth + rng.uniform(-0.3, 0.3));
  b.occupy(Rect{room.robot_xy.x() - 0.55, room.robot_xy.y() - 0.55, room.robot_xy.x() + 0.55,
                room.robot_xy.y() + 0.55});
  home_clutter(b, static_cast<int>(std::round(rng.uniform(1.0, 3.0) * params.clutter)));
  const bool bedroom = rng.bernoulli(0.5);
  std::vector<Surface> tables;
  Eigen::Vector2d focus(0.5 * room.width, 0.0);
  Eigen::Isometry3d f;
  if (bedroom) {
    const double w = rng.bernoulli(0.5) ? rng.uniform(0.9, 1.0) : rng.uniform(1.35, 1.6);
    const double len = rng.uniform(1.9, 2.05);
    if (b.place_against_wall(w, len, f)) {
      bed(b, f, w, len);
      focus = (f * Vector3d(0.5 * w, 0.5 * len, 0)).head<2>();
    }
    // Night stand with a drawer.
    for (int i = 0; i < rng.uniform_int(1, 2); ++i) {
      const double nw = rng.uniform(0.45, 0.6), nd = rng.uniform(0.35, 0.45);
      if (b.place_against_wall(nw, nd, f))
        tables.push_back(table(b, f, nw, nd, rng.uniform(0.62, 0.74), rng.uniform_int(1, 2)));
    }
    if (rng.bernoulli(0.3)) {
      const double sw = rng.uniform(1.2, 2.0);
      if (b.place_against_wall(sw, 0.95, f)) sofa(b, f, sw > 1.6 ? 2 : 1, sw);
    }
  } else {
    const int seats = rng.uniform_int(2, 3);
    const double sw = seats * 0.7 + 0.4;
    if (b.place_against_wall(sw, 0.95, f)) {
      sofa(b, f, seats, sw);
      focus = (f * Vector3d(0.5 * sw, 0.5, 0)).head<2>();
      if (rng.bernoulli(0.5)) {  // coffee table in front of the sofa (if the floor is free)
        const double cw = rng.uniform(0.7, 1.1), cd = rng.uniform(0.45, 0.6);
        const Eigen::Isometry3d cf = local_pose(f, Vector3d(0.5 * (sw - cw), 1.3, 0));
        const Rect r = footprint(cf, 0, 0, cw, cd);
        if (b.floor_free(r)) {
          b.occupy(r);
          tables.push_back(table(b, cf, cw, cd, rng.uniform(0.42, 0.5), 0));
        }
      }
    }
    if (rng.bernoulli(0.5)) {
      const double sw2 = rng.uniform(1.0, 1.6);
      if (b.place_against_wall(sw2, 0.95, f)) sofa(b, f, 1, sw2);
    }
  }
  // Desks / dining tables with chairs; side tables with drawers.
  const int n_tables = rng.uniform_int(1, 2);
  for (int i = 0; i < n_tables; ++i) {
    const double w = rng.uniform(0.8, 1.5), d = rng.uniform(0.55, 0.85);
    if (!b.place_against_wall(w, d + 0.5, f)) continue;
    const int drawers = rng.bernoulli(0.6) ? rng.uniform_int(1, 2) : 0;
    tables.push_back(table(b, f, w, d, rng.uniform(0.68, 0.76), drawers));
    const int chairs = rng.uniform_int(0, 2);
    for (int c = 0; c < chairs; ++c) {
      const double cx = (c + 0.5) * w / chairs, cy = d + rng.uniform(0.1, 0.35);
      const double turn = rng.uniform(-35.0, 35.0) * kDeg;
      chair(b, local_pose(f, Vector3d(cx, cy, 0), rot_z(kPi + turn)));
    }
  }
  // Chairs standing against a wall, facing the room.
  const int wall_chairs = rng.bernoulli(0.55) ? rng.uniform_int(1, 2) : 0;
  for (int i = 0; i < wall_chairs; ++i)
    if (b.place_against_wall(0.5, 0.55, f))
      chair(b, local_pose(f, Vector3d(0.25, 0.27, 0), rot_z(rng.uniform(-25.0, 25.0) * kDeg)));
  // Bookshelves.
  const int n_shelves = rng.bernoulli(0.35) ? 0 : rng.uniform_int(1, 2);
  for (int i = 0; i < n_shelves; ++i) {
    const double w = rng.uniform(0.45, 1.0), d = rng.uniform(0.26, 0.35);
    const double h = rng.bernoulli(0.6) ? rng.uniform(0.7, 1.2) : rng.uniform(1.5, 1.9);
    if (b.place_against_wall(w, d, f)) bookshelf(b, f, w, d, h);
  }
  // Things on tables.
  for (Surface& s : tables) {
    if (rng.bernoulli(0.45)) laptop(b, s);
    if (rng.bernoulli(0.6)) put_lying_books(b, s, 3);
    const int n_small = static_cast<int>(std::round(rng.uniform(0.0, 2.0) * params.clutter));
    for (int k = 0; k < n_small; ++k) put_small_clutter(b, s);
  }
  room.focus_xy = focus;
}

}  // namespace scenelab::sim::detail
