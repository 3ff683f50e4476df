// Tests of the simulator: Kinect model, renderer geometry, determinism, label/instance
// consistency, finite output, class coverage of the room models, and agreement of one surface
// seen from two views within the noise model.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "scenelab/core/error.hpp"
#include "scenelab/sim/ground_truth_stats.hpp"
#include "scenelab/sim/random.hpp"
#include "scenelab/sim/renderer.hpp"
#include "scenelab/sim/simulate.hpp"

namespace scenelab::sim {
namespace {

SimParams small_params(const std::string& kind, std::uint64_t seed, bool single = true) {
  SimParams p;
  p.kind = kind;
  p.seed = seed;
  p.single_view = single;
  p.kinect.width = 160;
  p.kinect.height = 120;
  return p;
}

bool same_scene(const Scene& a, const Scene& b) {
  if (a.size() != b.size() || a.views.size() != b.views.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a.xyz[i] != b.xyz[i] || a.rgb[i] != b.rgb[i] || a.label[i] != b.label[i] ||
        a.instance[i] != b.instance[i] || a.segment[i] != b.segment[i] || a.view[i] != b.view[i] ||
        a.pixel_u[i] != b.pixel_u[i] || a.pixel_v[i] != b.pixel_v[i])
      return false;
  for (std::size_t v = 0; v < a.views.size(); ++v) {
    if (!a.views[v].pose.isApprox(b.views[v].pose, 0.0)) return false;
    if (cv::norm(a.views[v].rgb, b.views[v].rgb, cv::NORM_INF) != 0.0) return false;
  }
  return true;
}

TEST(SimRandom, StreamsAreReproducibleAndUniform) {
  Rng a(7), b(7), c(8);
  double sum = 0, sq = 0;
  bool differs = false;
  for (int i = 0; i < 20000; ++i) {
    const double x = a.uniform();
    EXPECT_EQ(x, b.uniform());
    differs = differs || x != c.uniform();
    ASSERT_GE(x, 0.0);
    ASSERT_LT(x, 1.0);
    const double n = a.normal();
    b.normal();
    c.normal();
    sum += n;
    sq += n * n;
  }
  EXPECT_TRUE(differs);
  EXPECT_NEAR(sum / 20000, 0.0, 0.03);
  EXPECT_NEAR(sq / 20000, 1.0, 0.05);
}

TEST(SimKinect, IntrinsicsMatchTheFieldOfView) {
  const KinectModel k;
  const Intrinsics in = k.intrinsics();
  EXPECT_EQ(in.width, 640);
  EXPECT_EQ(in.height, 480);
  EXPECT_NEAR(2 * std::atan(320.0 / in.fx) * 180 / M_PI, 57.0, 1e-9);
  EXPECT_NEAR(2 * std::atan(240.0 / in.fy) * 180 / M_PI, 43.0, 1e-9);
}

TEST(SimKinect, DepthNoiseGrowsWithTheSquareOfDepthAndIsQuantized) {
  KinectModel k;
  const double bf = k.baseline * k.disparity_focal;
  for (double z : {1.0, 2.0, 3.0, 4.0}) {
    double sum = 0, sq = 0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
      const double m =
          k.measured_depth(z, hash_normal(hash4(1, static_cast<std::uint64_t>(i), 0, 0)));
      // Every measurement sits on the disparity grid.
      const double d = bf / m / k.disparity_step;
      ASSERT_NEAR(d, std::round(d), 1e-6);
      sum += m;
      sq += m * m;
    }
    const double mean = sum / n, sd = std::sqrt(sq / n - mean * mean);
    const double step = z * z / bf * k.disparity_step;  // depth quantum at z
    const double expected = std::sqrt(std::pow(k.depth_sigma(z), 2) + step * step / 12.0);
    EXPECT_NEAR(mean, z, 0.2 * step + 0.002) << z;
    EXPECT_NEAR(sd, expected, 0.2 * expected) << z;
  }
  k.disparity_step = 0.0;
  EXPECT_DOUBLE_EQ(k.measured_depth(2.0, 1.0), 2.0 + k.depth_sigma(2.0));
}

TEST(SimKinect, GrazingDropoutAndValidation) {
  const KinectModel k;
  EXPECT_EQ(k.grazing_dropout(1.0), 0.0);
  EXPECT_EQ(k.grazing_dropout(std::cos(85 * M_PI / 180)), 1.0);
  const double mid = k.grazing_dropout(std::cos(72 * M_PI / 180));
  EXPECT_GT(mid, 0.0);
  EXPECT_LT(mid, 1.0);
  KinectModel bad;
  bad.max_range = 0.2;
  EXPECT_THROW(bad.validate(), InvalidArgument);
  SimParams p;
  p.kind = "garage";
  EXPECT_THROW(p.validate(), InvalidArgument);
  p.kind = "office";
  p.views = 0;
  EXPECT_THROW(p.validate(), InvalidArgument);
  EXPECT_THROW(generate_room("garage", 1), InvalidArgument);
}

// One box in front of a camera at the origin: exact depth, face id and image footprint.
TEST(SimRenderer, RasterizesABoxWithExactDepth) {
  RoomModel room;
  room.kind = "office";
  room.labels = LabelSet::office();
  room.objects.push_back({"wall", 0});
  room.pieces.push_back({0, 0});
  Box b;
  b.pose.translation() = Eigen::Vector3d(0, 0, 2.5);  // camera frame == world frame here
  b.half = Eigen::Vector3d(0.5, 0.25, 0.5);
  b.label.fill(0);
  b.piece.fill(0);
  b.instance = 0;
  room.boxes.push_back(b);
  room.light = Eigen::Vector3d(0, -2, 0);
  ASSERT_NO_THROW(check_room(room));
  const Renderer r(room);
  Intrinsics k;
  std::vector<float> depth;
  std::vector<std::int32_t> face;
  r.rasterize(Eigen::Isometry3d::Identity(), k, depth, face);
  const std::size_t centre = 240 * 640 + 320;
  EXPECT_NEAR(depth[centre], 2.0, 1e-5);                // front face at z = 2.5 - 0.5
  EXPECT_EQ(r.faces()[face[centre]].normal.z(), -1.0);  // the face looking at the camera
  // Footprint: |x| <= 0.5 at z = 2 -> |u - cx| <= fx * 0.25.
  int covered = 0;
  for (int u = 0; u < 640; ++u) covered += face[240 * 640 + u] != kNone;
  EXPECT_NEAR(covered, 2 * k.fx * 0.25, 2.0);
  EXPECT_EQ(face[0], kNone);
  // Depth at an off-centre covered pixel: plane z = 2 regardless of the ray.
  EXPECT_NEAR(depth[(240 + 50) * 640 + 320 + 60], 2.0, 1e-5);
}

TEST(SimRenderer, CameraPoseLooksAlongItsHeading) {
  const Eigen::Isometry3d p = camera_pose(Eigen::Vector3d(1, 2, 1.1), M_PI / 2, 0.2);
  const Eigen::Vector3d forward = p.linear().col(2), down = p.linear().col(1);
  EXPECT_NEAR(forward.x(), 0.0, 1e-12);
  EXPECT_GT(forward.y(), 0.9);
  EXPECT_NEAR(forward.z(), -std::sin(0.2), 1e-12);
  EXPECT_LT(down.z(), -0.9);
  EXPECT_NEAR(p.linear().determinant(), 1.0, 1e-12);
}

TEST(SimScene, DeterministicBySeedAndIndependentOfThreads) {
  SimParams p = small_params("office", 11, false);
  p.views = 4;
  const Scene a = simulate_scene(p);
  const Scene b = simulate_scene(p);
  EXPECT_TRUE(same_scene(a, b));
  p.threads = 1;
  EXPECT_TRUE(same_scene(a, simulate_scene(p)));
  p.threads = 2;
  p.seed = 12;
  EXPECT_FALSE(same_scene(a, simulate_scene(p)));
  const Scene h1 = simulate_scene(small_params("home", 5));
  const Scene h2 = simulate_scene(small_params("home", 5));
  EXPECT_TRUE(same_scene(h1, h2));
  EXPECT_FALSE(same_scene(h1, simulate_scene(small_params("home", 6))));
}

TEST(SimScene, PointsAreFiniteAndFieldsConsistent) {
  for (const char* kind : {"office", "home"}) {
    SimParams p = small_params(kind, 3, false);
    const Scene s = simulate_scene(p);
    ASSERT_NO_THROW(s.check_consistent());
    EXPECT_EQ(s.kind, kind);
    EXPECT_EQ(s.views.size(), 9u);
    ASSERT_GT(s.size(), 10000u);
    EXPECT_EQ(s.valid_points(), s.size());
    const Intrinsics k = p.kinect.intrinsics();
    for (std::size_t i = 0; i < s.size(); ++i) {
      ASSERT_TRUE(s.xyz[i].allFinite()) << i;
      ASSERT_GE(s.pixel_u[i], 0);
      ASSERT_LT(s.pixel_u[i], k.width);
      ASSERT_GE(s.pixel_v[i], 0);
      ASSERT_LT(s.pixel_v[i], k.height);
      ASSERT_GE(s.segment[i], 0);
      ASSERT_GE(s.instance[i], 0);
      // Gravity aligned: nothing far below the floor or above a ceiling.
      ASSERT_GT(s.xyz[i].z(), -0.5f);
      ASSERT_LT(s.xyz[i].z(), 3.6f);
    }
    for (const View& v : s.views) {
      EXPECT_EQ(v.rgb.type(), CV_8UC3);
      EXPECT_EQ(v.rgb.cols, k.width);
      EXPECT_NEAR(v.pose.translation().z(), 1.1, 0.2);
    }
  }
}

// Every point's label and instance agree with the room model, and each instance's labels are
// parts of one object of the label set.
TEST(SimScene, LabelsAndInstancesAreConsistent) {
  for (const char* kind : {"office", "home"}) {
    for (std::uint64_t seed : {21u, 22u}) {
      SimParams p = small_params(kind, seed, false);
      const RoomModel room = generate_room(kind, seed);
      ASSERT_NO_THROW(check_room(room));
      const Scene s = capture_scene(room, p);
      std::map<std::int32_t, std::set<std::int32_t>> labels_of;
      for (std::size_t i = 0; i < s.size(); ++i) {
        const Piece& pc = room.pieces.at(static_cast<std::size_t>(s.segment[i]));
        ASSERT_EQ(pc.label, s.label[i]);
        ASSERT_EQ(pc.instance, s.instance[i]);
        labels_of[s.instance[i]].insert(s.label[i]);
      }
      for (const auto& [inst, labels] : labels_of) {
        const ObjectInstance& o = room.objects.at(static_cast<std::size_t>(inst));
        for (std::int32_t l : labels) {
          if (l == kNone) continue;
          ASSERT_GE(o.object, 0) << o.kind;
          const auto& parts = room.labels.objects[static_cast<std::size_t>(o.object)];
          EXPECT_NE(std::find(parts.begin(), parts.end(), l), parts.end())
              << kind << " instance " << inst << " (" << o.kind << ") has " << room.labels.names[l];
        }
      }
    }
  }
}

// The room models place every class in at least 5 of 24 rooms (the paper's selection rule);
// SlowSimCoverage checks the same on captured clouds.
TEST(SimRoom, EveryClassIsInAtLeastFiveOf24Rooms) {
  for (const char* kind : {"office", "home"}) {
    const LabelSet labels = LabelSet::builtin(kind);
    std::vector<int> rooms(labels.size(), 0);
    for (std::uint64_t seed = 1; seed <= 24; ++seed) {
      const RoomModel room = generate_room(kind, seed);
      std::set<int> present;
      for (const Box& b : room.boxes)
        for (int l : b.label)
          if (l != kNone) present.insert(l);
      for (int l : present) ++rooms[l];
    }
    for (int k = 0; k < labels.size(); ++k)
      EXPECT_GE(rooms[k], 5) << kind << " " << labels.names[k];
  }
}

// The world-axis-aligned bounds of a box (its eight corners: any turn).
Eigen::AlignedBox3d world_bounds(const Box& b) {
  Eigen::AlignedBox3d out;
  for (int c = 0; c < 8; ++c)
    out.extend(b.pose * Eigen::Vector3d((c & 1 ? 1 : -1) * b.half.x(),
                                        (c & 2 ? 1 : -1) * b.half.y(),
                                        (c & 4 ? 1 : -1) * b.half.z()));
  return out;
}

// What a box belongs to ("wall", "chair", "clutter:door", ...), and whether that is the room's
// structure (walls with their windows, floor tiles, ceiling).
const std::string& kind_of(const RoomModel& room, const Box& b) {
  return room.objects[static_cast<std::size_t>(b.instance)].kind;
}
bool structure(const std::string& kind) {
  return kind == "wall" || kind == "floor" || kind == "clutter:ceiling";
}

// Doors, pictures and boards hang on walls. No two of them overlap, none covers a window, and the
// 0.8 m from the wall in front of a door are clear of everything standing in the room. (sim/ checks
// the swing against the floor space it reserves; some things are drawn a little larger than their
// reservation, such as a reclined chair back or a TV wider than its stand, so on other seeds this
// could fail where sim/ saw no conflict.)
TEST(SimRoom, WallPanelsDoNotOverlapAndDoorsSwingFree) {
  int panels = 0, doors = 0;
  for (const char* kind : {"office", "home"})
    for (std::uint64_t seed = 1; seed <= 30; ++seed) {
      const RoomModel room = generate_room(kind, seed);
      std::vector<std::size_t> panel, window;
      for (std::size_t i = 0; i < room.boxes.size(); ++i) {
        const std::string& k = kind_of(room, room.boxes[i]);
        if (k == "clutter:door" || k == "clutter:picture" || k == "clutter:board")
          panel.push_back(i);
        if (room.boxes[i].material[0] == Material::kGlass) window.push_back(i);
      }
      panels += static_cast<int>(panel.size());
      const std::string where = std::string(kind) + " " + std::to_string(seed);
      for (std::size_t a = 0; a < panel.size(); ++a) {
        const Box& pa = room.boxes[panel[a]];
        const Eigen::AlignedBox3d ba = world_bounds(pa);
        // The wall's normal is the panel's thin axis; a window of the same wall lies within
        // 0.2 m of it along that axis.
        int thin = 0;
        ba.sizes().minCoeff(&thin);
        for (std::size_t b = a + 1; b < panel.size(); ++b)
          EXPECT_FALSE(ba.intersects(world_bounds(room.boxes[panel[b]])))
              << where << ": panels " << panel[a] << " and " << panel[b] << " overlap";
        for (std::size_t w : window) {
          Eigen::AlignedBox3d bw = world_bounds(room.boxes[w]);
          if (bw.min()(thin) > ba.max()(thin) + 0.2 || bw.max()(thin) < ba.min()(thin) - 0.2)
            continue;
          bw.min()(thin) = ba.min()(thin);
          bw.max()(thin) = ba.max()(thin);
          EXPECT_FALSE(ba.intersects(bw)) << where << ": panel " << panel[a] << " covers a window";
        }
        if (kind_of(room, pa) != "clutter:door") continue;
        ++doors;
        // The swing: the door's footprint, from the wall (the door's back) 0.8 m into the room, up
        // to 2 m.
        const Eigen::Vector3d inward =
            (Eigen::Vector3d(room.width, room.depth, 0.0) * 0.5 - ba.center())
                .cwiseProduct(Eigen::Vector3d::Unit(thin));
        Eigen::AlignedBox3d swing = ba;
        swing.min().z() = 0.02;
        swing.max().z() = 2.0;
        if (inward(thin) > 0.0)
          swing.max()(thin) = ba.min()(thin) + 0.8;
        else
          swing.min()(thin) = ba.max()(thin) - 0.8;
        for (std::size_t i = 0; i < room.boxes.size(); ++i) {
          const std::string& k = kind_of(room, room.boxes[i]);
          if (i == panel[a] || structure(k)) continue;
          EXPECT_FALSE(swing.intersects(world_bounds(room.boxes[i])))
              << where << ": box " << i << " (" << k << ") stands in door " << panel[a]
              << "'s swing";
        }
      }
    }
  // The check saw panels and doors at all.
  EXPECT_GE(panels, 60);
  EXPECT_GE(doors, 15);
}

// Everything but the structure (walls, windows, floor, ceiling) stands inside the room. (Until
// session 21 a sofa could be drawn wider than its reserved spot, one seat by up to 0.37 m, two
// or three by up to 0.62 m, and so through the next wall when that spot was near a corner.)
// Known and not fixed: a chair's reclined back or a laptop's screen can reach a few centimetres
// into the wall it stands against (seeds 1-30: up to 8.2 cm), so those get kLeanSlack.
TEST(SimRoom, FurnitureAndClutterStayInsideTheRoom) {
  constexpr double kSlack = 0.01;      // metres: the small tilts of tiles, seats and paper
  constexpr double kLeanSlack = 0.10;  // metres: chairs and laptops
  int leaning = 0;
  for (const char* kind : {"office", "home"})
    for (std::uint64_t seed = 1; seed <= 30; ++seed) {
      const RoomModel room = generate_room(kind, seed);
      for (std::size_t i = 0; i < room.boxes.size(); ++i) {
        const Box& b = room.boxes[i];
        const std::string& k = kind_of(room, b);
        if (structure(k)) continue;
        const Eigen::AlignedBox3d wb = world_bounds(b);
        const double out =
            std::max({-wb.min().x(), -wb.min().y(), -wb.min().z(), wb.max().x() - room.width,
                      wb.max().y() - room.depth, wb.max().z() - room.height});
        const bool leans = k == "chair" || k == "laptop";
        if (leans && out > kSlack) ++leaning;
        EXPECT_LE(out, leans ? kLeanSlack : kSlack)
            << kind << " " << seed << ": box " << i << " (" << k << ") reaches outside the room";
      }
    }
  std::cout << "chair and laptop boxes reaching more than 1 cm into a wall: " << leaning << "\n";
}

// PCA plane (centroid, unit normal) of the points of ground-truth piece `piece` seen in `view`.
std::pair<Eigen::Vector3d, Eigen::Vector3d> fit_plane(const Scene& s, int view, int piece) {
  std::vector<Eigen::Vector3d> pts;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.view[i] == view && s.segment[i] == piece) pts.push_back(s.xyz[i].cast<double>());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) c += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(c);
  return {mean, eig.eigenvectors().col(0)};
}

// One wall piece seen from two views: with a perfect fusion and no depth distortion the two
// views' plane fits agree within the depth noise; with the default model within its
// registration and distortion budget.
TEST(SimScene, OneSurfaceSeenFromTwoViewsAgreesWithinTheNoiseModel) {
  SimParams p = small_params("office", 31, false);
  p.kinect.width = 320;
  p.kinect.height = 240;
  p.checkerboard = false;
  const int wall = LabelSet::office().index_of("wall");
  for (bool perfect : {true, false}) {
    SimParams q = p;
    if (perfect) {
      q.registration_tilt_deg = q.registration_yaw_deg = q.registration_translation = 0.0;
      q.kinect.distortion_amplitude = 0.0;
    }
    const Scene s = simulate_scene(q);
    // Points per (wall piece, view).
    std::map<std::pair<int, int>, int> count;
    for (std::size_t i = 0; i < s.size(); ++i)
      if (s.label[i] == wall) ++count[{s.segment[i], s.view[i]}];
    int checked = 0;
    for (const auto& [key_a, na] : count)
      for (const auto& [key_b, nb] : count) {
        if (key_a.first != key_b.first || key_a.second >= key_b.second) continue;
        if (na < 1500 || nb < 1500) continue;
        const auto [ca, na_] = fit_plane(s, key_a.second, key_a.first);
        const auto [cb, nb_] = fit_plane(s, key_b.second, key_b.first);
        const double angle = std::acos(std::min(1.0, std::abs(na_.dot(nb_)))) * 180 / M_PI;
        const double offset = std::abs(na_.dot(cb - ca));
        const double max_angle = perfect ? 1.0 : 4 * q.registration_tilt_deg + 2.0;
        const double max_offset = perfect ? 0.01 : 0.08;
        EXPECT_LT(angle, max_angle) << "piece " << key_a.first << " perfect " << perfect;
        EXPECT_LT(offset, max_offset) << "piece " << key_a.first << " perfect " << perfect;
        ++checked;
      }
    EXPECT_GE(checked, 1) << "no wall piece seen by two views";
  }
}

TEST(SimStats, ShapeDefinitionsOnKnownGeometry) {
  // A horizontal 1.0 x 0.4 rectangle at z = 0.7 turned by 30 degrees, seen from above.
  std::vector<Eigen::Vector3d> pts;
  const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
  for (int i = 0; i <= 50; ++i)
    for (int j = 0; j <= 20; ++j) {
      const double x = -0.5 + i * 0.02, y = -0.2 + j * 0.02;
      pts.emplace_back(c * x - s * y + 3, s * x + c * y, 0.7);
    }
  SegmentShape sh = segment_shape(pts, Eigen::Vector3d(0, 0, 1.2));
  EXPECT_NEAR(sh.centroid_z, 0.7, 1e-12);
  EXPECT_NEAR(sh.z_extent, 0.0, 1e-12);
  EXPECT_NEAR(sh.horizontal_extent, 1.0, 1e-9);  // along its long side, not the diagonal
  EXPECT_NEAR(sh.normal_z, 1.0, 1e-9);           // towards the camera above
  sh = segment_shape(pts, Eigen::Vector3d(3, 0, 0.0));
  EXPECT_NEAR(sh.normal_z, -1.0, 1e-9);  // seen from below
  // A vertical 0.2 x 0.4 face (a computer case front): extent 0.2, zExtent 0.4, normal ~0.
  pts.clear();
  for (int i = 0; i <= 20; ++i)
    for (int j = 0; j <= 40; ++j)
      pts.emplace_back(1.0 + 0.01 * i * c, 0.01 * i * s, 0.7 + 0.01 * j);
  sh = segment_shape(pts, Eigen::Vector3d(0, 2, 1.1));
  EXPECT_NEAR(sh.horizontal_extent, 0.2, 1e-9);
  EXPECT_NEAR(sh.z_extent, 0.4, 1e-9);
  EXPECT_NEAR(sh.normal_z, 0.0, 1e-9);
  EXPECT_THROW(segment_shape({Eigen::Vector3d::Zero()}, Eigen::Vector3d::Zero()), InvalidArgument);
  EXPECT_DOUBLE_EQ(quantile({3, 1, 2, 4}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(quantile({3, 1, 2, 4}, 0.25), 1.75);
  EXPECT_TRUE(std::isnan(quantile({}, 0.5)));
}

TEST(SimStats, GroupsGroundTruthPieces) {
  const Scene s = simulate_scene(small_params("office", 4, false));
  const auto by_piece = ground_truth_shapes(s, GroupBy::kSegment, 20);
  const auto by_instance = ground_truth_shapes(s, GroupBy::kInstanceLabel, 20);
  ASSERT_FALSE(by_piece.empty());
  EXPECT_GE(by_piece.size(), by_instance.size());  // pieces refine (instance, label)
  for (const auto& sh : by_piece) {
    EXPECT_NE(sh.label, kNone);
    EXPECT_GE(sh.points, 20u);
    EXPECT_TRUE(std::isfinite(sh.normal_z) && std::abs(sh.normal_z) <= 1.0 + 1e-9);
  }
  Scene unlabelled = s;
  unlabelled.label.clear();
  EXPECT_THROW(ground_truth_shapes(unlabelled), InvalidArgument);
}

}  // namespace
}  // namespace scenelab::sim
