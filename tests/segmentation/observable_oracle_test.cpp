// The observable-boundary oracle (observable_oracle.hpp): unit tests of the face split, the join
// rule and the dilution on small hand-made clouds, and SlowObservableOracle, which scores the
// oracle on sim/'s fused scenes with the truth and metric of SlowSimulatedQuality and prints the
// table of docs/results.md ("Session 5: the observable-boundary bound").
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "scenelab/segmentation/quality.hpp"
#include "scenelab/segmentation/segmentation.hpp"
#include "scenelab/sim/random.hpp"
#include "scenelab/sim/simulate.hpp"
#include "segmentation/observable_oracle.hpp"
#include "segmentation/sim_parts.hpp"
#include "segmentation/sim_seeds.hpp"

namespace scenelab {
namespace {

using testing::Contact;
using testing::OracleParams;

/// A hand-made cloud of planar rectangles sampled on a 5 mm grid, with exact normals and a
/// deterministic colour noise of about 3 per channel.
struct Cloud {
  std::vector<Eigen::Vector3f> xyz, normal;
  std::vector<std::int32_t> part;
  std::vector<Rgb> rgb;
  void rect(const Eigen::Vector3d& origin, const Eigen::Vector3d& u, const Eigen::Vector3d& v,
            double lu, double lv, std::int32_t pt, const Eigen::Vector3d& colour) {
    const double step = 0.005;
    const Eigen::Vector3d n = u.cross(v).normalized();
    for (double a = 0.5 * step; a < lu; a += step)
      for (double b = 0.5 * step; b < lv; b += step) {
        xyz.push_back((origin + a * u + b * v).cast<float>());
        normal.push_back(n.cast<float>());
        part.push_back(pt);
        Rgb c;
        for (int ch = 0; ch < 3; ++ch) {
          const double noise = 3.0 * sim::hash_normal(sim::hash4(xyz.size(), ch, 7, 0));
          c[static_cast<std::size_t>(ch)] =
              static_cast<std::uint8_t>(std::clamp(colour[ch] + noise, 0.0, 255.0));
        }
        rgb.push_back(c);
      }
  }
};

const Eigen::Vector3d kX = Eigen::Vector3d::UnitX(), kY = Eigen::Vector3d::UnitY(),
                      kZ = Eigen::Vector3d::UnitZ();
const Eigen::Vector3d kWood(150, 110, 70), kRed(200, 60, 50);

std::set<std::int32_t> faces_of_part(const testing::FaceSplit& s, std::int32_t pt) {
  std::set<std::int32_t> out;
  for (std::size_t i = 0; i < s.face.size(); ++i)
    if (s.face_part[static_cast<std::size_t>(s.face[i])] == pt) out.insert(s.face[i]);
  return out;
}

TEST(ObservableOracle, SplitsAPartIntoConnectedPlanarFaces) {
  Cloud c;
  c.rect({0, 0, 0.1}, kX, kY, 0.2, 0.2, 0, kWood);      // a top, normal +z
  c.rect({0, 0, 0.075}, kX, kZ, 0.2, 0.025, 0, kWood);  // its front edge, normal -y
  c.rect({0.6, 0, 0.1}, kX, kY, 0.1, 0.1, 0, kWood);    // coplanar with the top, far away
  c.rect({0.2, 0, 0.1}, kX, kY, 0.2, 0.2, 1, kWood);    // another part touching the top
  const testing::FaceSplit s = testing::split_faces(c.xyz, c.normal, c.part);
  EXPECT_EQ(s.num_faces, 4);
  EXPECT_EQ(faces_of_part(s, 0).size(), 3u);
  EXPECT_EQ(faces_of_part(s, 1).size(), 1u);
  std::int64_t total = 0;
  for (std::size_t i = 0; i < c.xyz.size(); ++i) {
    ASSERT_NE(s.face[i], kNone);
    EXPECT_EQ(s.face_part[static_cast<std::size_t>(s.face[i])], c.part[i]);
  }
  for (std::int64_t n : s.face_size) total += n;
  EXPECT_EQ(total, static_cast<std::int64_t>(c.xyz.size()));
  // The edge's face has the edge's normal; the top's and the edge's faces differ.
  const std::size_t edge_point = 1600;  // the first point of the second rectangle (40 x 40 before)
  ASSERT_NEAR(c.xyz[edge_point].z(), 0.0775, 1e-6);
  EXPECT_NEAR(s.face_normal[static_cast<std::size_t>(s.face[edge_point])].y(), -1.0, 1e-9);
  EXPECT_NE(s.face[edge_point], s.face[0]);
  // A step of 5 mm between two coplanar-looking rectangles of one part splits them too.
  Cloud d;
  d.rect({0, 0, 0}, kX, kY, 0.1, 0.1, 0, kWood);
  d.rect({0.1, 0, 0.005}, kX, kY, 0.1, 0.1, 0, kWood);
  EXPECT_EQ(testing::split_faces(d.xyz, d.normal, d.part).num_faces, 2);
  Cloud e;  // no step: one face
  e.rect({0, 0, 0}, kX, kY, 0.1, 0.1, 0, kWood);
  e.rect({0.1, 0, 0}, kX, kY, 0.1, 0.1, 0, kWood);
  EXPECT_EQ(testing::split_faces(e.xyz, e.normal, e.part).num_faces, 1);
}

TEST(ObservableOracle, JoinRuleOnMeasurements) {
  OracleParams p;  // 3 deg, 1 mm, colour by scatter, 10 contact points
  Contact c;
  c.points_a = c.points_b = 50;
  c.angle_deg = 2.0;
  c.offset = 0.0005;
  c.colour_distance = 4.0;
  c.colour_scatter = 6.0;
  EXPECT_TRUE(testing::join_rule(c, p));
  Contact t = c;
  t.angle_deg = 4.0;
  EXPECT_FALSE(testing::join_rule(t, p));
  t = c;
  t.offset = 0.002;
  EXPECT_FALSE(testing::join_rule(t, p));
  p.flush = 0.005;
  EXPECT_TRUE(testing::join_rule(t, p));
  t = c;
  t.colour_distance = 7.0;
  EXPECT_FALSE(testing::join_rule(t, p));
  p.colour_by_scatter = false;  // fixed limit 20
  EXPECT_TRUE(testing::join_rule(t, p));
  t = c;
  t.points_b = 9;
  EXPECT_FALSE(testing::join_rule(t, p));
  p.joins = false;
  EXPECT_FALSE(testing::join_rule(c, p));
}

/// Two touching rectangles of parts 0 and 1; part 1 shifted by `dz` along the normal, tilted by
/// `tilt_deg` about its shared edge, and of colour `colour`.
testing::OracleResult two_rectangles(double dz, double tilt_deg, const Eigen::Vector3d& colour,
                                     const OracleParams& p, Contact* contact = nullptr) {
  Cloud c;
  c.rect({0, 0, 0}, kX, kY, 0.2, 0.2, 0, kWood);
  const double t = tilt_deg * 3.14159265358979323846 / 180.0;
  c.rect({0.2, 0, dz}, Eigen::Vector3d(std::cos(t), 0, std::sin(t)), kY, 0.2, 0.2, 1, colour);
  const testing::FaceSplit s = testing::split_faces(c.xyz, c.normal, c.part, p);
  EXPECT_EQ(s.num_faces, 2);
  const testing::OracleResult r = testing::observable_oracle(s, c.xyz, c.rgb, p);
  EXPECT_EQ(r.contacts.size(), 1u);
  if (r.contacts.empty()) return r;
  if (contact != nullptr) *contact = r.contacts.front();
  const SegmentationQuality q = evaluate_segmentation(c.part, r.segment);
  EXPECT_EQ(r.num_segments, r.contacts.front().joined ? 1 : 2);
  EXPECT_DOUBLE_EQ(q.pure_point_fraction, r.contacts.front().joined ? 0.0 : 1.0);
  EXPECT_DOUBLE_EQ(r.joined_share, r.contacts.front().joined ? 1.0 : 0.0);
  return r;
}

bool joined(const testing::OracleResult& r) {
  return !r.contacts.empty() && r.contacts.front().joined;
}

TEST(ObservableOracle, JoinsTouchingFlushParallelFacesOfOneColour) {
  OracleParams p;
  Contact c;
  EXPECT_TRUE(joined(two_rectangles(0.0, 0.0, kWood, p, &c)));
  EXPECT_EQ(c.a, 0);
  EXPECT_EQ(c.b, 1);
  EXPECT_NEAR(c.offset, 0.0, 1e-6);
  EXPECT_NEAR(c.angle_deg, 0.0, 1e-6);
  EXPECT_LT(c.colour_distance, 2.0);
  EXPECT_GT(c.colour_scatter, 3.0);  // about 3 sqrt(3) = 5.2
  EXPECT_LT(c.colour_scatter, 7.0);
  // Bands: the points of each face within one voxel of the other's (2-3 voxels of 3 columns).
  EXPECT_GE(c.points_a, 40 * 3);
  EXPECT_LE(c.points_a, 40 * 6);
  p.joins = false;
  EXPECT_FALSE(joined(two_rectangles(0.0, 0.0, kWood, p)));
}

TEST(ObservableOracle, OffsetColourAndAngleDecide) {
  OracleParams p;
  Contact c;
  EXPECT_FALSE(joined(two_rectangles(0.008, 0.0, kWood, p, &c)));  // 8 mm step, flush 1 mm
  EXPECT_NEAR(c.offset, 0.008, 1e-4);
  p.flush = 0.005;
  EXPECT_FALSE(joined(two_rectangles(0.008, 0.0, kWood, p)));
  p.flush = 0.010;
  EXPECT_TRUE(joined(two_rectangles(0.008, 0.0, kWood, p)));
  p = {};
  EXPECT_FALSE(joined(two_rectangles(0.0, 0.0, kRed, p, &c)));  // another colour
  EXPECT_GT(c.colour_distance, 60.0);
  EXPECT_FALSE(joined(two_rectangles(0.0, 90.0, kWood, p, &c)));  // a crease
  EXPECT_NEAR(c.angle_deg, 90.0, 1e-6);
  EXPECT_TRUE(joined(two_rectangles(0.0, 2.0, kWood, p)));  // 2 deg: parallel at 3 deg
  p.parallel_deg = 1.0;
  EXPECT_FALSE(joined(two_rectangles(0.0, 2.0, kWood, p)));
}

TEST(ObservableOracle, DilutionMergesASmallImpureComponentIntoAPureNeighbour) {
  for (double big : {0.5, 0.1}) {
    Cloud c;
    c.rect({0, 0, 0}, kX, kY, big, 0.4, 0, kWood);
    c.rect({0, 0.4, 0}, kX, kY, 0.2, 0.02, 1, kRed);    // two strips joined to each other,
    c.rect({0.2, 0.4, 0}, kX, kY, 0.2, 0.02, 2, kRed);  // not to part 0 (another colour)
    const testing::FaceSplit s = testing::split_faces(c.xyz, c.normal, c.part);
    ASSERT_EQ(s.num_faces, 3);
    const testing::OracleResult r = testing::observable_oracle(s, c.xyz, c.rgb);
    EXPECT_EQ(r.num_segments, 2);
    const SegmentationQuality q = evaluate_segmentation(c.part, r.segment);
    const SegmentationQuality qd = evaluate_segmentation(c.part, r.diluted);
    const double strips = 2 * 40 * 4;
    const double n = static_cast<double>(c.xyz.size());
    EXPECT_NEAR(q.pure_point_fraction, (n - strips) / n, 1e-12);
    if (big == 0.5) {  // 8000 wood points take 320 strip points: 96.2% pure
      EXPECT_EQ(r.num_diluted, 1);
      EXPECT_DOUBLE_EQ(qd.pure_point_fraction, 1.0);
    } else {  // 1600 wood points cannot: the strips stay apart
      EXPECT_EQ(r.num_diluted, 2);
      EXPECT_DOUBLE_EQ(qd.pure_point_fraction, q.pure_point_fraction);
    }
  }
}

TEST(ObservableOracle, RejectsMismatchedInput) {
  Cloud c;
  c.rect({0, 0, 0}, kX, kY, 0.05, 0.05, 0, kWood);
  std::vector<std::int32_t> short_part(c.part.begin(), c.part.end() - 1);
  EXPECT_THROW(testing::split_faces(c.xyz, c.normal, short_part), InvalidArgument);
  const testing::FaceSplit s = testing::split_faces(c.xyz, c.normal, c.part);
  std::vector<Rgb> short_rgb(c.rgb.begin(), c.rgb.end() - 1);
  EXPECT_THROW(testing::observable_oracle(s, c.xyz, short_rgb), InvalidArgument);
}

// ---- sim/'s scenes ----------------------------------------------------------------------------

/// The versions of the oracle, fixed before any scene figure was looked at (docs/segmentation.md).
struct Version {
  const char* name;
  bool exact;  ///< measure contacts on the exact (noise-free) positions, else on the fused cloud
  OracleParams params;
};

std::vector<Version> versions() {
  OracleParams none;
  none.joins = false;
  OracleParams geometric;  // defaults: 3 deg, 1 mm, colour by scatter
  OracleParams s5;
  s5.parallel_deg = 5.0;
  s5.flush = 0.005;
  OracleParams s10 = s5;
  s10.flush = 0.010;
  OracleParams g20 = geometric;
  g20.colour_by_scatter = false;
  OracleParams s10c20 = s10;
  s10c20.colour_by_scatter = false;
  return {{"no joins", true, none},        {"(i) geometric", true, geometric},
          {"(ii) sensor 5 mm", false, s5}, {"(ii) sensor 10 mm", false, s10},
          {"(i) colour <= 20", true, g20}, {"(ii) 10 mm, colour <= 20", false, s10c20}};
}

/// Part id -> "object#instance/label" (as segment_dump.hpp names them).
std::map<std::int32_t, std::string> part_names(const sim::RoomModel& room, const Scene& s,
                                               const std::vector<std::int32_t>& part) {
  std::map<std::int32_t, std::string> out;
  for (std::size_t p = 0; p < s.size(); ++p) {
    if (part[p] == kNone || out.count(part[p]) != 0) continue;
    const sim::Piece& piece = room.pieces[static_cast<std::size_t>(s.segment[p])];
    std::string name = room.objects[static_cast<std::size_t>(piece.instance)].kind + "#" +
                       std::to_string(piece.instance) + "/";
    name += piece.label >= 0 ? room.labels.names[static_cast<std::size_t>(piece.label)] : "-";
    out[part[p]] = name;
  }
  return out;
}

/// Per segment id: is the segment pure (majority part >= 95% of it)?
std::vector<char> pure_segments(const std::vector<std::int32_t>& truth,
                                const std::vector<std::int32_t>& seg, int num) {
  std::vector<std::map<std::int32_t, std::int64_t>> mix(static_cast<std::size_t>(num));
  for (std::size_t p = 0; p < seg.size(); ++p)
    if (seg[p] != kNone && truth[p] != kNone) ++mix[static_cast<std::size_t>(seg[p])][truth[p]];
  std::vector<char> pure(mix.size(), 1);
  for (std::size_t s = 0; s < mix.size(); ++s) {
    std::int64_t total = 0, best = 0;
    for (const auto& [pt, n] : mix[s]) {
      total += n;
      best = std::max(best, n);
    }
    pure[s] = static_cast<double>(best) >= 0.95 * static_cast<double>(total) ? 1 : 0;
  }
  return pure;
}

/// Brute-force band of face a towards face b: a's points in voxels within one voxel of a voxel
/// holding a point of b (an independent recomputation of measure_contacts's bands).
void brute_band(const testing::FaceSplit& s, const std::vector<Eigen::Vector3f>& xyz,
                std::int32_t a, std::int32_t b, double voxel, std::int64_t& n,
                Eigen::Vector3d& mean) {
  std::set<std::array<long, 3>> of_b;
  auto cell = [&](const Eigen::Vector3f& x) {
    return std::array<long, 3>{static_cast<long>(std::floor(static_cast<double>(x.x()) / voxel)),
                               static_cast<long>(std::floor(static_cast<double>(x.y()) / voxel)),
                               static_cast<long>(std::floor(static_cast<double>(x.z()) / voxel))};
  };
  for (std::size_t i = 0; i < xyz.size(); ++i)
    if (s.face[i] == b) of_b.insert(cell(xyz[i]));
  n = 0;
  mean.setZero();
  for (std::size_t i = 0; i < xyz.size(); ++i) {
    if (s.face[i] != a) continue;
    const std::array<long, 3> k = cell(xyz[i]);
    bool near = false;
    for (int dx = -1; dx <= 1 && !near; ++dx)
      for (int dy = -1; dy <= 1 && !near; ++dy)
        for (int dz = -1; dz <= 1 && !near; ++dz)
          near = of_b.count({k[0] + dx, k[1] + dy, k[2] + dz}) != 0;
    if (near) {
      ++n;
      mean += xyz[i].cast<double>();
    }
  }
  if (n > 0) mean /= static_cast<double>(n);
}

/// The fused cloud's measured offset of the parallel contacts (angle <= 3 deg) whose exact
/// offset lies in each bucket: what a step of that size looks like in the data.
struct OffsetBuckets {
  static constexpr std::array<double, 6> kEdges{0.0, 0.001, 0.003, 0.007, 0.013, 0.030};
  std::array<std::vector<double>, 5> fused;
  void add(const std::vector<Contact>& exact, const std::vector<Contact>& measured,
           int min_points) {
    std::map<std::pair<std::int32_t, std::int32_t>, const Contact*> by_pair;
    for (const Contact& c : measured) by_pair[{c.a, c.b}] = &c;
    for (const Contact& e : exact) {
      const auto it = by_pair.find({e.a, e.b});
      if (it == by_pair.end() || e.angle_deg > 3.0 || e.points_a < min_points ||
          e.points_b < min_points || it->second->points_a < min_points ||
          it->second->points_b < min_points)
        continue;
      for (std::size_t k = 0; k + 1 < kEdges.size(); ++k)
        if (e.offset >= kEdges[k] && e.offset < kEdges[k + 1])
          fused[k].push_back(it->second->offset);
    }
  }
  void print(std::ostream& out) const {
    for (std::size_t k = 0; k < fused.size(); ++k) {
      std::vector<double> v = fused[k];
      std::sort(v.begin(), v.end());
      out << "    exact offset [" << 1000 * kEdges[k] << ", " << 1000 * kEdges[k + 1]
          << ") mm: " << v.size() << " contacts";
      if (!v.empty()) {
        auto q = [&](double f) { return 1000 * v[static_cast<std::size_t>(f * (v.size() - 1))]; };
        out << ", fused offset mm: p10 " << q(0.1) << " median " << q(0.5) << " p90 " << q(0.9);
      }
      out << "\n";
    }
  }
};

TEST(SlowObservableOracle, BoundOnTheSimulatedScenes) {
  bool custom = false;
  const std::vector<std::uint64_t> seeds = testing::sim_seeds(custom);
  const std::vector<Version> vs = versions();
  std::ostringstream table;
  table << std::fixed << std::setprecision(3);
  table << "| scene | ours (defaults): segments, pure |";
  for (const Version& v : vs)
    table << " " << v.name << ": pure / diluted / UE / segments / joined |";
  table << "\n";
  bool checked_determinism = false;
  OffsetBuckets all_buckets;
  // Pure-point shares pooled over the scenes' evaluated points: ours, then per version pure and
  // diluted (the target read over all points of the scenes rather than per scene).
  double pooled_points = 0.0, pooled_ours = 0.0;
  std::vector<double> pooled_pure(vs.size(), 0.0), pooled_diluted(vs.size(), 0.0);
  for (const char* kind : {"office", "home"})
    for (std::uint64_t seed : seeds) {
      const testing::SimScene sim_scene = testing::capture_sim_scene(kind, seed);
      const sim::SimParams& sp = sim_scene.params;
      const sim::RoomModel& room = sim_scene.room;
      const Scene& s = sim_scene.scene;
      const std::vector<std::int32_t> truth = testing::sim_parts(room, s);
      const testing::SimExactGeometry exact = testing::sim_exact_geometry(room, sp, s);
      const testing::FaceSplit faces = testing::split_faces(exact.xyz, exact.normal, truth);
      // Every point with a part has one face of that part.
      for (std::size_t p = 0; p < s.size(); ++p) {
        ASSERT_EQ(faces.face[p] == kNone, truth[p] == kNone) << kind << " point " << p;
        if (truth[p] != kNone) {
          ASSERT_EQ(faces.face_part[static_cast<std::size_t>(faces.face[p])], truth[p]);
        }
      }
      const std::vector<Contact> contacts_exact =
          testing::measure_contacts(faces, exact.xyz, s.rgb);
      const std::vector<Contact> contacts_fused = testing::measure_contacts(faces, s.xyz, s.rgb);
      OffsetBuckets buckets;
      buckets.add(contacts_exact, contacts_fused, 10);
      all_buckets.add(contacts_exact, contacts_fused, 10);
      const Segmentation seg = segment_scene(s);
      const SegmentationQuality ours = evaluate_segmentation(truth, seg.segment);
      table << "| " << kind << ", seed " << seed << " | " << seg.num_segments << ", "
            << ours.pure_point_fraction << " |";
      pooled_points += static_cast<double>(ours.points);
      pooled_ours += ours.pure_point_fraction * static_cast<double>(ours.points);
      std::cout << kind << " seed " << seed << ": points " << s.size() << " faces "
                << faces.num_faces << " contacts (exact / fused) " << contacts_exact.size() << " / "
                << contacts_fused.size() << " | ours: segments " << seg.num_segments << " pure "
                << ours.pure_point_fraction << "\n";
      std::cout << "  parallel contacts by exact offset, and their offset in the fused cloud:\n";
      buckets.print(std::cout);
      std::map<std::string, testing::OracleResult> result;
      for (std::size_t vi = 0; vi < vs.size(); ++vi) {
        const Version& v = vs[vi];
        testing::OracleResult r =
            testing::join_contacts(faces, v.exact ? contacts_exact : contacts_fused, v.params);
        const SegmentationQuality q = evaluate_segmentation(truth, r.segment);
        const SegmentationQuality qd = evaluate_segmentation(truth, r.diluted);
        pooled_pure[vi] += q.pure_point_fraction * static_cast<double>(q.points);
        pooled_diluted[vi] += qd.pure_point_fraction * static_cast<double>(qd.points);
        std::cout << "  " << std::setw(26) << std::left << v.name << std::right << " pure "
                  << q.pure_point_fraction << " diluted " << qd.pure_point_fraction << " UE "
                  << q.under_segmentation_error << " segments " << r.num_segments << " (diluted "
                  << r.num_diluted << ") joined share " << r.joined_share << "\n";
        table << " " << q.pure_point_fraction << " / " << qd.pure_point_fraction << " / "
              << q.under_segmentation_error << " / " << r.num_segments << " / " << r.joined_share
              << " |";
        // Invariants: every point with a part in exactly one segment, ids dense and by size.
        std::vector<std::int64_t> size(static_cast<std::size_t>(r.num_segments), 0);
        for (std::size_t p = 0; p < s.size(); ++p) {
          ASSERT_EQ(r.segment[p] == kNone, truth[p] == kNone) << v.name << " point " << p;
          ASSERT_EQ(r.diluted[p] == kNone, truth[p] == kNone) << v.name << " point " << p;
          if (r.segment[p] == kNone) continue;
          ASSERT_GE(r.segment[p], 0);
          ASSERT_LT(r.segment[p], r.num_segments);
          ASSERT_LT(r.diluted[p], r.num_diluted);
          ++size[static_cast<std::size_t>(r.segment[p])];
        }
        for (std::size_t k = 1; k < size.size(); ++k) EXPECT_GE(size[k - 1], size[k]) << v.name;
        EXPECT_EQ(q.points, ours.points);
        EXPECT_EQ(q.unassigned_fraction, 0.0);
        EXPECT_GE(qd.pure_point_fraction, q.pure_point_fraction) << v.name;
        EXPECT_LE(r.num_diluted, r.num_segments);
        // Joins exactly where the rule holds; segments are the components of the joins.
        testing::oracle_detail::UnionFind uf(static_cast<std::size_t>(faces.num_faces));
        for (const Contact& c : r.contacts) {
          ASSERT_EQ(c.joined, testing::join_rule(c, v.params)) << v.name;
          if (c.joined) {
            EXPECT_LE(c.angle_deg, v.params.parallel_deg);
            EXPECT_LE(c.offset, v.params.flush);
            uf.unite(c.a, c.b);
          }
        }
        std::map<std::int32_t, std::int32_t> seg_of_root;
        for (std::size_t p = 0; p < s.size(); ++p) {
          if (faces.face[p] == kNone) continue;
          const auto [it, fresh] = seg_of_root.emplace(uf.find(faces.face[p]), r.segment[p]);
          ASSERT_EQ(it->second, r.segment[p]) << v.name << " point " << p;
        }
        EXPECT_EQ(static_cast<int>(seg_of_root.size()), r.num_segments) << v.name;
        if (!v.params.joins) {
          EXPECT_DOUBLE_EQ(q.pure_point_fraction, 1.0);
          EXPECT_DOUBLE_EQ(q.under_segmentation_error, 0.0);
          EXPECT_EQ(r.num_segments, faces.num_faces);
          EXPECT_DOUBLE_EQ(r.joined_share, 0.0);
        }
        result.emplace(v.name, std::move(r));
      }
      // The sensor versions differ only in the flush limit: 10 mm joins a superset of 5 mm.
      const auto& r5 = result.at("(ii) sensor 5 mm").contacts;
      const auto& r10 = result.at("(ii) sensor 10 mm").contacts;
      ASSERT_EQ(r5.size(), r10.size());
      for (std::size_t k = 0; k < r5.size(); ++k)
        if (r5[k].joined) {
          EXPECT_TRUE(r10[k].joined);
        }
      // The bands of the largest cross-part joins, recomputed by brute force.
      std::vector<std::pair<std::int64_t, std::size_t>> cross;
      const auto& c10 = result.at("(ii) sensor 10 mm").contacts;
      for (std::size_t k = 0; k < c10.size(); ++k)
        if (c10[k].joined && faces.face_part[static_cast<std::size_t>(c10[k].a)] !=
                                 faces.face_part[static_cast<std::size_t>(c10[k].b)])
          cross.emplace_back(-(c10[k].points_a + c10[k].points_b), k);
      std::sort(cross.begin(), cross.end());
      for (std::size_t k = 0; k < cross.size() && k < 3; ++k) {
        const Contact& c = c10[cross[k].second];
        std::int64_t na = 0, nb = 0;
        Eigen::Vector3d ma, mb;
        brute_band(faces, s.xyz, c.a, c.b, 0.015, na, ma);
        brute_band(faces, s.xyz, c.b, c.a, 0.015, nb, mb);
        EXPECT_EQ(na, c.points_a);
        EXPECT_EQ(nb, c.points_b);
        const Eigen::Vector3d n = (faces.face_normal[static_cast<std::size_t>(c.a)] +
                                   faces.face_normal[static_cast<std::size_t>(c.b)])
                                      .normalized();
        EXPECT_NEAR(std::abs(n.dot(ma - mb)), c.offset, 1e-6);
      }
      // Deterministic: the whole chain again on the first scene.
      if (!checked_determinism) {
        checked_determinism = true;
        const testing::FaceSplit again = testing::split_faces(exact.xyz, exact.normal, truth);
        EXPECT_EQ(again.face, faces.face);
        const testing::OracleResult r2 =
            testing::observable_oracle(again, s.xyz, s.rgb, vs[3].params);
        EXPECT_EQ(r2.segment, result.at(vs[3].name).segment);
        EXPECT_EQ(r2.diluted, result.at(vs[3].name).diluted);
      }
      // Diagnostics: the part pairs the sensor-level 10 mm oracle joins (points of the smaller
      // face), and our impure segments with the share of their points the oracle keeps pure.
      const std::map<std::int32_t, std::string> name = part_names(room, s, truth);
      std::map<std::pair<std::int32_t, std::int32_t>, double> exact_offset;
      for (const Contact& c : contacts_exact) exact_offset[{c.a, c.b}] = c.offset;
      for (const char* vname : {"(ii) sensor 5 mm", "(ii) sensor 10 mm"}) {
        // Per part pair: points of the smaller faces, and the largest join's offsets (exact,
        // fused).
        struct PairSum {
          std::int64_t points = 0, largest = 0;
          double exact = -1.0, fused = 0.0;
        };
        std::map<std::pair<std::int32_t, std::int32_t>, PairSum> pair_points;
        for (const Contact& c : result.at(vname).contacts) {
          const std::int32_t pa = faces.face_part[static_cast<std::size_t>(c.a)];
          const std::int32_t pb = faces.face_part[static_cast<std::size_t>(c.b)];
          if (!c.joined || pa == pb) continue;
          PairSum& ps = pair_points[{std::min(pa, pb), std::max(pa, pb)}];
          const std::int64_t n = std::min(faces.face_size[static_cast<std::size_t>(c.a)],
                                          faces.face_size[static_cast<std::size_t>(c.b)]);
          ps.points += n;
          if (n > ps.largest) {
            ps.largest = n;
            const auto it = exact_offset.find({c.a, c.b});
            ps.exact = it == exact_offset.end() ? -1.0 : it->second;
            ps.fused = c.offset;
          }
        }
        std::vector<std::pair<std::int64_t, std::pair<std::int32_t, std::int32_t>>> pairs;
        for (const auto& [k, ps] : pair_points) pairs.emplace_back(-ps.points, k);
        std::sort(pairs.begin(), pairs.end());
        std::cout << "  " << vname
                  << ": largest cross-part joins (points of the smaller face; the largest join's "
                     "exact and fused offset, mm):\n";
        for (std::size_t k = 0; k < pairs.size() && k < 6; ++k) {
          const PairSum& ps = pair_points.at(pairs[k].second);
          std::cout << "    " << -pairs[k].first << "  " << name.at(pairs[k].second.first) << " + "
                    << name.at(pairs[k].second.second) << "  exact "
                    << (ps.exact < 0 ? std::string("(no exact contact)")
                                     : std::to_string(1000 * ps.exact))
                    << " fused " << 1000 * ps.fused << "\n";
        }
      }
      // Cross-part joins of the geometric version that the sensor 5 mm version does not make.
      {
        std::map<std::pair<std::int32_t, std::int32_t>, const Contact*> fused5;
        for (const Contact& c : result.at("(ii) sensor 5 mm").contacts) fused5[{c.a, c.b}] = &c;
        std::cout << "  (i) joins across parts that (ii) 5 mm does not make:\n";
        for (const Contact& c : result.at("(i) geometric").contacts) {
          const std::int32_t pa = faces.face_part[static_cast<std::size_t>(c.a)];
          const std::int32_t pb = faces.face_part[static_cast<std::size_t>(c.b)];
          if (!c.joined || pa == pb) continue;
          const auto it = fused5.find({c.a, c.b});
          if (it != fused5.end() && it->second->joined) continue;
          std::cout << "    " << name.at(pa) << " ("
                    << faces.face_size[static_cast<std::size_t>(c.a)] << ") + " << name.at(pb)
                    << " (" << faces.face_size[static_cast<std::size_t>(c.b)] << "): exact offset "
                    << 1000 * c.offset << " mm, angle " << c.angle_deg;
          if (it == fused5.end()) {
            std::cout << "; no contact in the fused cloud\n";
          } else {
            const Contact& f = *it->second;
            std::cout << "; fused offset " << 1000 * f.offset << " mm, colour " << f.colour_distance
                      << " (scatter " << f.colour_scatter << "), band points " << f.points_a
                      << " / " << f.points_b << "\n";
          }
        }
      }
      const testing::OracleResult& o10 = result.at("(ii) sensor 10 mm");
      const std::vector<char> oracle_pure = pure_segments(truth, o10.segment, o10.num_segments);
      const std::vector<char> ours_pure = pure_segments(truth, seg.segment, seg.num_segments);
      std::vector<std::map<std::int32_t, std::int64_t>> mix(
          static_cast<std::size_t>(seg.num_segments));
      std::vector<std::int64_t> avoidable(mix.size(), 0), avoidable_at5(mix.size(), 0);
      std::int64_t avoidable_total = 0, avoidable5 = 0;
      const testing::OracleResult& o5 = result.at("(ii) sensor 5 mm");
      const std::vector<char> oracle5_pure = pure_segments(truth, o5.segment, o5.num_segments);
      for (std::size_t p = 0; p < s.size(); ++p) {
        if (seg.segment[p] == kNone || truth[p] == kNone) continue;
        const auto g = static_cast<std::size_t>(seg.segment[p]);
        ++mix[g][truth[p]];
        if (!ours_pure[g] && oracle5_pure[static_cast<std::size_t>(o5.segment[p])]) {
          ++avoidable5;
          ++avoidable_at5[g];
        }
        if (!ours_pure[g] && oracle_pure[static_cast<std::size_t>(o10.segment[p])]) {
          ++avoidable[g];
          ++avoidable_total;
        }
      }
      std::cout << "  ours: points in impure segments that the sensor 10 mm oracle keeps in pure "
                   "segments: "
                << static_cast<double>(avoidable_total) / static_cast<double>(ours.points)
                << " of the scene (5 mm oracle: "
                << static_cast<double>(avoidable5) / static_cast<double>(ours.points)
                << "); largest impure segments:\n";
      std::vector<std::pair<std::int64_t, std::size_t>> impure;
      for (std::size_t g = 0; g < mix.size(); ++g) {
        if (ours_pure[g]) continue;
        std::int64_t total = 0;
        for (const auto& [pt, n] : mix[g]) total += n;
        impure.emplace_back(-total, g);
      }
      std::sort(impure.begin(), impure.end());
      for (std::size_t k = 0; k < impure.size() && k < 8; ++k) {
        const std::size_t g = impure[k].second;
        const double total = static_cast<double>(-impure[k].first);
        std::vector<std::pair<std::int64_t, std::int32_t>> parts;
        for (const auto& [pt, n] : mix[g]) parts.emplace_back(-n, pt);
        std::sort(parts.begin(), parts.end());
        std::cout << "    " << -impure[k].first << " points, avoidable (5 mm / 10 mm) "
                  << static_cast<double>(avoidable_at5[g]) / total << " / "
                  << static_cast<double>(avoidable[g]) / total << ":";
        for (std::size_t j = 0; j < parts.size() && j < 3; ++j)
          std::cout << " " << static_cast<double>(-parts[j].first) / total << " "
                    << name.at(parts[j].second);
        std::cout << "\n";
      }
      table << "\n";
    }
  std::cout << "all scenes: parallel contacts by exact offset, and their offset in the fused "
               "cloud:\n";
  all_buckets.print(std::cout);
  std::cout << table.str();
  std::cout << "pooled over the scenes' points: ours " << pooled_ours / pooled_points;
  for (std::size_t vi = 0; vi < vs.size(); ++vi)
    std::cout << " | " << vs[vi].name << " " << pooled_pure[vi] / pooled_points << " (diluted "
              << pooled_diluted[vi] / pooled_points << ")";
  std::cout << "\n";
}

}  // namespace
}  // namespace scenelab
