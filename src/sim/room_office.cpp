// The procedural office: desks against walls (top, panel or post legs, drawer pedestals) with
// monitors, keyboards in front of them, computer cases on or under the desk, paper and books;
// chairs at the desks; printers on desks or cabinets; unlabelled clutter (cabinets, bins, boxes,
// whiteboards, doors, mugs). Sizes follow real office furniture (ranges in docs/simulator.md).
#include "room_builder.hpp"

namespace scenelab::sim::detail {
namespace {

using Eigen::Vector3d;
using Eigen::Vector3f;

// A chair whose seat centre stands at floor frame `f` (front along +y).
void office_chair(RoomBuilder& b, const Eigen::Isometry3d& f, bool home) {
  Rng& rng = b.rng();
  const int inst = b.instance("chair", "chairBackRest");
  const int base = b.cls("chairBase"), rest = b.cls("chairBackRest");
  const int back = home ? kNone : b.cls("chairBack");
  const double seat_h = rng.uniform(0.43, 0.50), sw = rng.uniform(0.40, 0.50);
  const double sd = rng.uniform(0.40, 0.48), st = rng.uniform(0.02, 0.04);
  const Vector3f fabric = pick(rng, fabrics());
  const Vector3f metal = pick(rng, plastics());
  b.part(local_pose(f, Vector3d(0, 0, seat_h - 0.5 * st), b.uneven(2.0, 5.0)), Vector3d(sw, sd, st),
         inst, base, Material::kFabric, fabric);
  const int leg = b.piece(inst, kNone);
  const double col = seat_h - st - 0.1;
  b.part_in_piece(local_pose(f, Vector3d(0, 0, 0.1 + 0.5 * col)), Vector3d(0.05, 0.05, col), leg,
                  Material::kMetal, metal);
  for (double a : {0.25 * kPi, -0.25 * kPi})
    b.part_in_piece(local_pose(f, Vector3d(0, 0, 0.06), rot_z(a)), Vector3d(0.62, 0.05, 0.04), leg,
                    Material::kPlastic, metal);
  const double bw = rng.uniform(0.24, 0.36), bh = rng.uniform(0.18, 0.30);
  const double bt = rng.uniform(0.04, 0.07), recline = rng.uniform(8.0, 22.0) * kDeg;
  const double zb = seat_h + rng.uniform(0.08, 0.16), yb = -0.5 * sd + 0.03;
  Eigen::Isometry3d pivot = local_pose(f, Vector3d(0, yb, zb), rot_x(recline));
  b.box(local_pose(pivot, Vector3d(0, -0.5 * bt, 0.5 * bh)), Vector3d(bw, bt, bh), inst,
        {kNone, kNone, rest, back, kNone, kNone}, PieceMode::kByLabel, Material::kFabric, fabric);
  // Support bar from the seat to the backrest.
  b.part_in_piece(local_pose(f, Vector3d(0, yb - 0.04, 0.5 * (seat_h + zb + 0.05))),
                  Vector3d(0.05, 0.02, zb - seat_h + 0.12), leg, Material::kMetal, metal);
  if (!home && rng.bernoulli(0.5)) {
    const int arms = b.piece(inst, kNone);
    for (double x : {-0.5 * sw - 0.03, 0.5 * sw + 0.03})
      b.part_in_piece(local_pose(f, Vector3d(x, -0.02, seat_h + 0.2)), Vector3d(0.05, 0.3, 0.04),
                      arms, Material::kPlastic, metal);
  }
}

// Monitor standing on surface frame position c (facing +y of the surface).
void monitor(RoomBuilder& b, const Surface& s, const Eigen::Vector2d& c, double yaw) {
  Rng& rng = b.rng();
  const int inst = b.instance("monitor", "monitor");
  const Vector3f body = pick(rng, plastics());
  const double w = rng.uniform(0.33, 0.44), h = rng.uniform(0.27, 0.35);
  const double dpt = rng.uniform(0.035, 0.06), lift = rng.uniform(0.05, 0.11);
  const double tilt = rng.uniform(2.0, 8.0) * kDeg;
  const Eigen::Isometry3d f = local_pose(s.frame, Vector3d(c.x(), c.y(), 0), rot_z(yaw));
  const int stand = b.piece(inst, kNone);
  b.part_in_piece(local_pose(f, Vector3d(0, 0, 0.008)), Vector3d(0.22, 0.18, 0.016), stand,
                  Material::kPlastic, body);
  b.part_in_piece(local_pose(f, Vector3d(0, -0.02, 0.5 * (lift + 0.06))),
                  Vector3d(0.05, 0.03, lift + 0.06), stand, Material::kPlastic, body);
  const Eigen::Isometry3d pivot = local_pose(f, Vector3d(0, 0.0, lift), rot_x(tilt));
  const int screen = b.part(local_pose(pivot, Vector3d(0, 0, 0.5 * h)), Vector3d(w, dpt, h), inst,
                            b.cls("monitor"), Material::kPlastic, body);
  b.room().boxes[screen].material[kPosY] = Material::kScreen;
}

void keyboard(RoomBuilder& b, const Surface& s, const Eigen::Vector2d& c, double yaw,
              const Vector3d& size) {
  Rng& rng = b.rng();
  const int inst = b.instance("keyboard", "keyboard");
  const double tilt = rng.uniform(2.0, 6.0) * kDeg;
  const int k = b.part(local_pose(s.frame, Vector3d(c.x(), c.y(), 0.5 * size.z() + 0.006),
                                  rot_z(yaw) * rot_x(-tilt)),
                       size, inst, b.cls("keyboard"), Material::kPlastic, pick(rng, plastics()));
  b.room().boxes[k].material[kPosZ] = Material::kKeyboard;
}

// A computer case standing at frame f (front along +y).
void computer_case(RoomBuilder& b, const Eigen::Isometry3d& f, const Vector3d& size) {
  Rng& rng = b.rng();
  const int inst = b.instance("computer", "cpuFront");
  const int front = b.cls("cpuFront"), side = b.cls("cpuSide"), top = b.cls("cpuTop");
  const Vector3f colour = pick(rng, plastics());
  b.box(local_pose(f, Vector3d(0, 0, 0.5 * size.z())), size, inst,
        {side, side, front, kNone, kNone, kNone}, PieceMode::kPerFace, Material::kPlastic, colour);
  // The top panel (cpuTop) is not level: real cpuTop normals are 0.993-0.998.
  b.part(local_pose(f, Vector3d(0, 0, size.z() + 0.005), b.uneven(3.0, 6.0)),
         Vector3d(size.x(), size.y(), 0.01), inst, top, Material::kPlastic, colour);
}

// A printer standing at frame f (front along +y): body, sides, a front panel leaning forward.
void printer(RoomBuilder& b, const Eigen::Isometry3d& f, const Vector3d& size) {
  Rng& rng = b.rng();
  const int inst = b.instance("printer", "printerFront");
  const int side = b.cls("printerSide"), front = b.cls("printerFront");
  const Vector3f colour = pick(rng, plastics());
  b.box(local_pose(f, Vector3d(0, 0, 0.5 * size.z())), size, inst,
        {side, side, kNone, kNone, kNone, kNone}, PieceMode::kPerFace, Material::kPlastic, colour);
  const double lean = rng.uniform(1.5, 5.0) * kDeg, ph = size.z() * rng.uniform(0.85, 0.98);
  const Eigen::Isometry3d pivot =
      local_pose(f, Vector3d(0, 0.5 * size.y() + 0.005, 0.0), rot_x(-lean));
  b.part(local_pose(pivot, Vector3d(0, 0, 0.5 * ph)), Vector3d(size.x() * 0.96, 0.01, ph), inst,
         front, Material::kPlastic, b.jitter(colour, 0.05));
}

Vector3d case_size(Rng& rng) {
  return {rng.uniform(0.16, 0.19), rng.uniform(0.36, 0.42), rng.uniform(0.378, 0.398)};
}

Vector3d printer_size(Rng& rng) {
  return {rng.uniform(0.30, 0.39), rng.uniform(0.40, 0.48), rng.uniform(0.42, 0.50)};
}

struct Desk {
  Eigen::Isometry3d frame;
  double w = 0, d = 0, h = 0;
  Surface top;
  bool pedestal_left = false, has_pedestal = false;
  int instance = kNone;
};

Desk office_desk(RoomBuilder& b, const Eigen::Isometry3d& f, double w, double d, bool home) {
  Rng& rng = b.rng();
  Desk desk;
  desk.frame = f;
  desk.w = w;
  desk.d = d;
  const double h = home ? rng.uniform(0.70, 0.76) : rng.uniform(0.70, 0.76);
  const double t = rng.uniform(0.025, 0.045);
  desk.h = h;
  const int inst = b.instance("desk", "tableTop");
  desk.instance = inst;
  const Vector3f colour = home ? pick(rng, woods()) : pick(rng, laminates());
  const Material mat = Material::kWood;
  b.part(local_pose(f, Vector3d(0.5 * w, 0.5 * d, h - 0.5 * t)), Vector3d(w, d, t), inst,
         b.cls("tableTop"), mat, colour);
  const int leg = b.cls("tableLeg");
  const Vector3f leg_colour = rng.bernoulli(0.6) ? colour : pick(rng, plastics());
  double inner0 = 0.0, inner1 = w;
  if (rng.bernoulli(0.85)) {
    // Side panel legs standing on a foot rail (the common office desk); the rail is unlabelled.
    const double pt = rng.uniform(0.02, 0.035), pd = std::min(d - 0.04, rng.uniform(0.5, 0.75));
    const double z0 = rng.uniform(0.08, 0.3);
    for (double x : {0.01 + 0.5 * pt, w - 0.01 - 0.5 * pt}) {
      b.part(local_pose(f, Vector3d(x, 0.5 * d, 0.5 * (z0 + h - t))), Vector3d(pt, pd, h - t - z0),
             inst, leg, mat, leg_colour);
      b.part(local_pose(f, Vector3d(x, 0.5 * d, 0.5 * z0)), Vector3d(0.05, pd, z0), inst, kNone,
             Material::kMetal, pick(rng, plastics()));
    }
    inner0 = 0.01 + pt;
    inner1 = w - 0.01 - pt;
  } else {  // leg frames: two legs and a rail at each end, one part each
    const double s = rng.uniform(0.04, 0.06);
    for (double x : {0.03 + 0.5 * s, w - 0.03 - 0.5 * s}) {
      const int pc = b.piece(inst, leg);
      for (double y : {0.05 + 0.5 * s, d - 0.05 - 0.5 * s})
        b.part_in_piece(local_pose(f, Vector3d(x, y, 0.5 * (h - t))), Vector3d(s, s, h - t), pc,
                        Material::kMetal, leg_colour);
      b.part_in_piece(local_pose(f, Vector3d(x, 0.5 * d, h - t - 0.06)),
                      Vector3d(0.025, d - 0.1, 0.1), pc, Material::kMetal, leg_colour);
    }
    inner0 = 0.03 + s;
    inner1 = w - 0.03 - s;
  }
  if (rng.bernoulli(home ? 0.5 : 0.7)) {  // drawer pedestal
    desk.has_pedestal = true;
    desk.pedestal_left = rng.bernoulli(0.5);
    const double pw = std::min(rng.uniform(0.38, 0.46), 0.45 * (inner1 - inner0));
    const double x0 = desk.pedestal_left ? inner0 + 0.005 : inner1 - 0.005 - pw;
    const bool hanging = rng.bernoulli(0.45);
    const double z0 = hanging ? rng.uniform(0.28, 0.42) : 0.02, z1 = h - t;
    const int n = std::max(1, static_cast<int>(std::round((z1 - z0) / rng.uniform(0.25, 0.36))));
    const double pdp = d - 0.06;
    b.part(local_pose(f, Vector3d(x0 + 0.5 * pw, 0.5 * d - 0.01, 0.5 * (z0 + z1))),
           Vector3d(pw, pdp, z1 - z0), inst, kNone, mat, leg_colour);
    const double fh = (z1 - z0) / n;
    const int drawer = b.cls("tableDrawer");
    for (int i = 0; i < n; ++i) {
      const double zc = z0 + (i + 0.5) * fh;
      b.part(local_pose(f, Vector3d(x0 + 0.5 * pw, 0.5 * d - 0.01 + 0.5 * pdp + 0.01, zc)),
             Vector3d(pw - 0.01, 0.02, fh - 0.008), inst, drawer, mat, b.jitter(colour, 0.03));
      b.clutter("handle",
                local_pose(f, Vector3d(x0 + 0.5 * pw, 0.5 * d + 0.5 * pdp + 0.025, zc + 0.3 * fh)),
                Vector3d(0.1, 0.015, 0.015), Material::kMetal, Vector3f(0.6f, 0.6f, 0.6f));
    }
  }
  if (!home && rng.bernoulli(0.5)) {  // modesty panel at the back (unlabelled)
    const double ph = rng.uniform(0.3, 0.45);
    b.part(local_pose(f, Vector3d(0.5 * w, 0.06, h - t - 0.5 * ph)),
           Vector3d(inner1 - inner0 - 0.01, 0.02, ph), inst, kNone, mat, leg_colour);
  }
  desk.top.frame = local_pose(f, Vector3d(0, 0, h));
  desk.top.w = w;
  desk.top.d = d;
  return desk;
}

// A filing cabinet / low cupboard against a wall; returns its top surface (w = 0 when none).
Surface cabinet(RoomBuilder& b, bool low) {
  Rng& rng = b.rng();
  Surface s;
  const double w = rng.uniform(0.45, 0.9), d = rng.uniform(0.45, 0.6);
  const double h = low ? rng.uniform(0.66, 0.74) : rng.uniform(0.9, 1.3);
  Eigen::Isometry3d f;
  if (!b.place_against_wall(w, d, f)) return s;
  b.clutter("cabinet", local_pose(f, Vector3d(0.5 * w, 0.5 * d, 0.5 * h)), Vector3d(w, d, h),
            Material::kMetal, pick(rng, plastics()));
  s.frame = local_pose(f, Vector3d(0, 0, h));
  s.w = w;
  s.d = d;
  return s;
}

void floor_clutter(RoomBuilder& b, int n) {
  Rng& rng = b.rng();
  const char* names[] = {"bin", "box", "bag", "plant", "heater"};
  for (int i = 0; i < n; ++i) {
    const int k = rng.uniform_int(0, 4);
    Vector3d size{rng.uniform(0.2, 0.5), rng.uniform(0.2, 0.45), rng.uniform(0.25, 0.6)};
    Eigen::Isometry3d f;
    if (rng.bernoulli(0.7)) {
      if (!b.place_against_wall(size.x(), size.y(), f, 20)) continue;
      b.clutter(names[k], local_pose(f, 0.5 * size), size,
                k == 1 ? Material::kPaper : Material::kPlastic, pick(rng, brights()));
    } else {
      const double x = rng.uniform(0.3, b.room().width - 0.3);
      const double y = rng.uniform(0.3, b.room().depth - 0.3);
      const Rect r{x - 0.5 * size.x(), y - 0.5 * size.y(), x + 0.5 * size.x(), y + 0.5 * size.y()};
      if (!b.floor_free(r)) continue;
      b.occupy(r);
      b.clutter(names[k],
                local_pose(floor_frame(x, y, rng.uniform(0, kPi)), Vector3d(0, 0, 0.5 * size.z())),
                size, Material::kFabric, pick(rng, brights()));
    }
  }
}

}  // namespace

void build_office(RoomBuilder& b, const RoomParams& params) {
  RoomModel& room = b.room();
  Rng& rng = b.rng();
  room.width = rng.uniform(3.6, 6.0);
  room.depth = rng.uniform(3.2, 5.0);
  room.height = rng.uniform(2.6, 3.0);
  room.light = Vector3d(0.5 * room.width + rng.uniform(-0.5, 0.5),
                        0.5 * room.depth + rng.uniform(-0.5, 0.5), room.height - 0.05);
  build_structure(b, 0.6, 1.7);
  // The robot stands near the middle; keep a clear square there.
  room.robot_xy = Eigen::Vector2d(0.5 * room.width + rng.uniform(-0.3, 0.3),
                                  0.5 * room.depth + rng.uniform(-0.3, 0.3));
  b.occupy(Rect{room.robot_xy.x() - 0.55, room.robot_xy.y() - 0.55, room.robot_xy.x() + 0.55,
                room.robot_xy.y() + 0.55});
  const double clutter = params.clutter;
  // Flat things on walls (whiteboard, poster, door, notice board): unlabelled, they occlude walls.
  WallPanelSpec boards;
  boards.name = "board";
  boards.door_probability = 0.35;
  boards.door_width = 0.9;
  boards.width_lo = 0.5;
  boards.width_hi = 1.5;
  boards.height_lo = 0.4;
  boards.height_hi = 1.0;
  boards.bottom_lo = 0.9;
  boards.bottom_hi = 1.3;
  boards.thickness = 0.024;
  put_wall_panels(b, static_cast<int>(std::round(rng.uniform(0.5, 2.5) * clutter)), boards);

  const int n_desks = rng.bernoulli(0.3) ? 1 : (rng.bernoulli(0.65) ? 2 : 3);
  std::vector<Desk> desks;
  bool printer_placed = false;
  const bool want_printer = rng.bernoulli(0.7);
  for (int i = 0; i < n_desks; ++i) {
    const double w = rng.uniform(1.2, 1.8), d = rng.uniform(0.6, 0.8);
    Eigen::Isometry3d f;
    // Desk and the chair space in front of it.
    if (!b.place_against_wall(w, d + 0.55, f)) continue;
    Desk desk = office_desk(b, f, w, d, false);
    const int desk_instance = desk.instance;
    Surface& top = desk.top;
    // Monitors at the back, keyboards in front of them.
    const int n_mon = rng.bernoulli(0.12) ? 0 : (rng.bernoulli(0.65) ? 1 : 2);
    const double slot = w / std::max(1, n_mon);
    for (int m = 0; m < n_mon; ++m) {
      const double x = (m + 0.5) * slot + rng.uniform(-0.1, 0.1) * slot;
      const double y = rng.uniform(0.12, 0.25);
      const double yaw = rng.uniform(-12.0, 12.0) * kDeg + (n_mon == 2 ? (m == 0 ? -0.2 : 0.2) : 0);
      top.used.push_back(Rect{x - 0.25, y - 0.12, x + 0.25, y + 0.12});
      monitor(b, top, Eigen::Vector2d(x, y), yaw);
      if (m == 0 || rng.bernoulli(0.3)) {
        const Vector3d ks{rng.uniform(0.42, 0.48), rng.uniform(0.13, 0.17),
                          rng.uniform(0.02, 0.035)};
        const double kx = x + rng.uniform(-0.06, 0.06);
        double ky = std::min(d - 0.5 * ks.y() - 0.03, y + rng.uniform(0.25, 0.4));
        if (m == 0 && rng.bernoulli(0.7)) {
          // A pull-out keyboard tray under the top (unlabelled, part of the desk).
          Surface tray;
          const double drop = rng.uniform(0.07, 0.12);
          tray.frame = local_pose(top.frame, Vector3d(kx - 0.3, d - 0.25, -drop));
          tray.w = 0.6;
          tray.d = 0.35;
          b.part(local_pose(tray.frame, Vector3d(0.3, 0.175, -0.01)), Vector3d(0.6, 0.35, 0.02),
                 desk_instance, kNone, Material::kWood, pick(rng, laminates()));
          keyboard(b, tray, Eigen::Vector2d(0.3, 0.2), rng.uniform(-8.0, 8.0) * kDeg, ks);
        } else {
          top.used.push_back(Rect{kx - 0.25, ky - 0.09, kx + 0.25, ky + 0.09});
          keyboard(b, top, Eigen::Vector2d(kx, ky), rng.uniform(-8.0, 8.0) * kDeg, ks);
        }
        // Mouse beside it.
        Eigen::Vector2d mc(kx + 0.32, ky);
        if (mc.x() < w - 0.05)
          b.clutter("mouse", local_pose(top.frame, Vector3d(mc.x(), mc.y(), 0.018)),
                    Vector3d(0.06, 0.1, 0.035), Material::kPlastic, pick(rng, plastics()));
      }
    }
    // Computer case: on the desk, under it, or none.
    const double u = rng.uniform();
    if (u < 0.6) {
      const Vector3d cs = case_size(rng);
      Eigen::Vector2d c;
      if (b.place_on(top, cs.x(), cs.y(), 0.0, c))
        computer_case(b,
                      local_pose(top.frame, Vector3d(c.x(), c.y(), 0),
                                 rot_z(rng.uniform(-10.0, 10.0) * kDeg)),
                      cs);
    } else if (u < 0.93) {
      const Vector3d cs = case_size(rng);
      const double x = desk.has_pedestal && !desk.pedestal_left ? rng.uniform(0.1, 0.3)
                                                                : w - rng.uniform(0.15, 0.35);
      const double y = d - 0.5 * cs.y() - rng.uniform(0.03, 0.15);
      double z = 0.0;
      if (rng.bernoulli(0.5)) {  // on a low stand
        z = rng.uniform(0.1, 0.3);
        b.clutter("cpu_stand", local_pose(f, Vector3d(x, y, 0.5 * z)),
                  Vector3d(cs.x() + 0.04, cs.y(), z), Material::kWood, pick(rng, laminates()));
      }
      computer_case(b, local_pose(f, Vector3d(x, y, z), rot_z(rng.uniform(-8.0, 8.0) * kDeg)), cs);
    }
    if (want_printer && !printer_placed && rng.bernoulli(0.1)) {
      const Vector3d ps = printer_size(rng);
      Eigen::Vector2d c;
      if (b.place_on(top, ps.x(), ps.y() + 0.05, 0.0, c)) {
        printer(b,
                local_pose(top.frame, Vector3d(c.x(), c.y() - 0.025, 0),
                           rot_z(rng.uniform(-35.0, 35.0) * kDeg)),
                ps);
        printer_placed = true;
      }
    }
    const int n_paper = rng.uniform_int(0, 2), n_books = rng.uniform_int(0, 2);
    for (int p = 0; p < n_paper; ++p) put_paper(b, top);
    for (int p = 0; p < n_books; ++p) put_lying_books(b, top, 3);
    const int n_small = static_cast<int>(std::round(rng.uniform(0.0, 3.0) * clutter));
    for (int p = 0; p < n_small; ++p) put_small_clutter(b, top);
    // Chair at the desk, mostly facing it, sometimes turned.
    if (rng.bernoulli(0.9)) {
      const double cx = std::clamp(0.5 * w + rng.uniform(-0.35, 0.35), 0.3, w - 0.3);
      const double cy = d + rng.uniform(0.15, 0.4);
      const double turn =
          rng.bernoulli(0.55) ? rng.uniform(-30.0, 30.0) : rng.uniform(-150.0, 150.0);
      office_chair(b, local_pose(f, Vector3d(cx, cy, 0), rot_z(kPi + turn * kDeg)), false);
    }
    desks.push_back(desk);
  }
  // Cabinets (with a printer, paper or books on top sometimes).
  const int n_cab = rng.uniform_int(want_printer && !printer_placed ? 1 : 0, 2);
  for (int i = 0; i < n_cab; ++i) {
    Surface s = cabinet(b, i == 0 ? want_printer || rng.bernoulli(0.6) : rng.bernoulli(0.6));
    if (s.w <= 0) continue;
    if (want_printer && !printer_placed && s.frame.translation().z() < 0.75) {
      const Vector3d ps = printer_size(rng);
      Eigen::Vector2d c;
      if (b.place_on(s, ps.x(), ps.y() + 0.04, 0.0, c, 0.005)) {
        printer(b,
                local_pose(s.frame, Vector3d(c.x(), c.y() - 0.02, 0),
                           rot_z(rng.uniform(-30.0, 30.0) * kDeg)),
                ps);
        printer_placed = true;
      }
    }
    if (rng.bernoulli(0.75)) put_paper(b, s);
    if (rng.bernoulli(0.3)) put_lying_books(b, s, 2);
  }
  // Extra chairs standing free.
  if (rng.bernoulli(0.35)) {
    for (int tries = 0; tries < 20; ++tries) {
      const double x = rng.uniform(0.5, room.width - 0.5), y = rng.uniform(0.5, room.depth - 0.5);
      const Rect r{x - 0.35, y - 0.35, x + 0.35, y + 0.35};
      if (!b.floor_free(r)) continue;
      b.occupy(r);
      office_chair(b, floor_frame(x, y, rng.uniform(0, 2 * kPi)), false);
      break;
    }
  }
  floor_clutter(b, static_cast<int>(std::round(rng.uniform(1.0, 4.0) * clutter)));
  room.focus_xy =
      desks.empty()
          ? Eigen::Vector2d(0.5 * room.width, 0.0)
          : Eigen::Vector2d(
                (desks.front().frame * Vector3d(0.5 * desks.front().w, 0.3, 0)).head<2>());
}

}  // namespace scenelab::sim::detail
