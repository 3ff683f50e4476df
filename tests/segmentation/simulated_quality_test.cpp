// The simulated-scene criterion on sim/'s fused 9-view scenes (office and home, seeds 1-3):
// the share of points in segments whose majority ground-truth part covers at least 95% of the
// segment (target >= 0.95) and the segment count (target 30 to 120). Parts are the paper's
// (sim_parts.hpp: (instance, label), one part per wall plane and for the floor); the piece-based
// figure (Scene::segment) is printed as a secondary column. The target is NOT met on every scene
// (docs/segmentation.md): the asserts are regression floors just below the measured figures.
// SCENELAB_SIM_DUMP=1 also prints each impure segment's part composition (segment_dump.hpp);
// SCENELAB_SIM_REGION_STEP=<metres> runs with voxel_merge_region_step at that value,
// SCENELAB_SIM_SPLIT_STEP=<metres> with voxel_split_step at that value,
// SCENELAB_SIM_SPLIT_CUT=<weight> with voxel_split_cut_smoothness (the step-following cut),
// SCENELAB_SIM_SPLIT_TILT=<degrees> with voxel_split_tilt_deg (the tilt band; 0: off),
// SCENELAB_SIM_SPLIT_CREASE=<degrees> with voxel_split_crease_deg (the crease split; 0: off),
// SCENELAB_SIM_LEFTOVER_GAP=<metres> with voxel_leftover_gap, SCENELAB_SIM_LEFTOVER_FLUSH=<points>
// with voxel_leftover_flush_size, SCENELAB_SIM_SLAB_EDGE=<metres> with voxel_slab_edge (0: off),
// SCENELAB_SIM_SLAB_BAND=<metres> with voxel_slab_band (0: off),
// SCENELAB_SIM_BORDER_POINTS=0 without the border points, SCENELAB_SIM_BORDER_COLOUR=<weight> and
// SCENELAB_SIM_BORDER_KEEP=<cost> with voxel_border_colour_weight and voxel_border_keep,
// SCENELAB_SIM_LAST_RESORT=0 without the cap's last resort (voxel_max_segments_last_resort),
// SCENELAB_SIM_MAX_SEGMENTS=<count> (0: no cap) and SCENELAB_SIM_MAX_SEGMENTS_RISK=<share> (inf: a
// hard cap) with the segment cap, SCENELAB_SIM_MIN_SIZE=<points> with voxel_min_segment_size,
// SCENELAB_SIM_MIN_SIZE_UNDER_CAP=<points> (0: off) with voxel_min_segment_size_under_cap,
// SCENELAB_SIM_COLOUR_RATIO=<ratio> and SCENELAB_SIM_MERGE_COLOUR_RATIO=<ratio> (0: off) with the
// brightness ratio tests; SCENELAB_SIM_COLOUR_SPLIT=<distance> (0: off) with voxel_colour_split,
// SCENELAB_SIM_COLOUR_SPLIT_CHROMA=<distance> (0: off) with voxel_colour_split_chroma,
// SCENELAB_SIM_TEXTURE_SPLIT=<deviation> (0: off) with voxel_texture_split,
// SCENELAB_SIM_MERGE_COLOUR_JUMP=<share> (0: off) with voxel_merge_colour_jump,
// SCENELAB_SIM_FRONT_BAND=<metres> (0: off) with voxel_front_band,
// SCENELAB_SIM_LEG_STRIP=<metres> (0: off) with voxel_leg_strip_drop,
// SCENELAB_SIM_LEG_RECESS=<metres> (0: off) with voxel_leg_strip_recess,
// SCENELAB_SIM_SLAB_BAND_OUTLIER=<metres> (0: off) with voxel_slab_band_outlier,
// SCENELAB_SIM_MERGE_ANGLE, SCENELAB_SIM_REGION_ANGLE and SCENELAB_SIM_LOCAL_ANGLE=<degrees> with
// voxel_merge_angle_deg (0: no merge pass), voxel_region_angle_deg and voxel_local_angle_deg,
// SCENELAB_SIM_LEFTOVER_SIZE=<points> (0: off), SCENELAB_SIM_LAYER_OVERLAP=<share> (0: off) and
// SCENELAB_SIM_ABSORB_SCORE=<score> with voxel_leftover_size, voxel_layer_overlap and
// voxel_absorb_score,
// SCENELAB_SIM_COLOUR_DISTANCE, SCENELAB_SIM_REGION_COLOUR and SCENELAB_SIM_MERGE_CHROMA=<distance>
// with voxel_colour_distance, voxel_region_colour_distance and voxel_merge_chroma_distance;
// SCENELAB_SIM_DUMP=2 prints every segment's majority part instead of the impure segments.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>

#include "scenelab/graph/segment_graph.hpp"
#include "scenelab/segmentation/quality.hpp"
#include "scenelab/segmentation/segmentation.hpp"
#include "scenelab/sim/simulate.hpp"
#include "segmentation/segment_dump.hpp"
#include "segmentation/sim_parts.hpp"
#include "segmentation/sim_seeds.hpp"

namespace scenelab {
namespace {

TEST(SimParts, WallsAndFloorAreOnePartPerPlane) {
  const sim::RoomModel room = sim::generate_room("office", 1);
  sim::SimParams sp;
  sp.kind = "office";
  sp.seed = 1;
  sp.single_view = true;
  const Scene s = sim::capture_scene(room, sp);
  const std::vector<std::int32_t> part = testing::sim_parts(room, s);
  ASSERT_EQ(part.size(), s.size());
  // Pieces of one part share one label; every floor piece maps to one part; wall pieces to at
  // most 4 walls plus window panes; fewer parts than pieces.
  std::map<std::int32_t, std::int32_t> label_of_part;
  std::set<std::int32_t> floor_parts, pieces, parts;
  const int floor = room.labels.index_of("floor");
  for (std::size_t p = 0; p < s.size(); ++p) {
    ASSERT_NE(part[p], kNone);
    const auto [it, fresh] = label_of_part.emplace(part[p], s.label[p]);
    EXPECT_EQ(it->second, s.label[p]) << "point " << p;
    if (s.label[p] == floor) floor_parts.insert(part[p]);
    pieces.insert(s.segment[p]);
    parts.insert(part[p]);
  }
  EXPECT_LE(floor_parts.size(), 1u);
  EXPECT_LT(parts.size(), pieces.size());
}

TEST(SlowSimulatedQuality, PureSegmentsAndSegmentCount) {
  double sum_pure = 0.0;
  int scenes = 0;
  // Pooled over the scenes' evaluated points (the target read over all points of the simulated
  // scenes rather than per scene).
  double pooled_pure = 0.0, pooled_points = 0.0;
  bool custom = false;
  const std::vector<std::uint64_t> seeds = testing::sim_seeds(custom);
  // SCENELAB_SIM_<NAME>=<value>: the figures with that parameter at that value (printed; only the
  // structural checks are asserted, as for other seeds).
  SegmentationParams params;
  const auto override_from_env = [&custom](const char* name, auto& field) {
    const char* value = std::getenv(name);
    if (value == nullptr || *value == '\0') return;
    field = static_cast<std::remove_reference_t<decltype(field)>>(std::stod(value));
    custom = true;
  };
  override_from_env("SCENELAB_SIM_REGION_STEP", params.voxel_merge_region_step);   // metres
  override_from_env("SCENELAB_SIM_SPLIT_STEP", params.voxel_split_step);           // metres, 0: off
  override_from_env("SCENELAB_SIM_SPLIT_CUT", params.voxel_split_cut_smoothness);  // weight, 0: off
  override_from_env("SCENELAB_SIM_SPLIT_TILT", params.voxel_split_tilt_deg);      // degrees, 0: off
  override_from_env("SCENELAB_SIM_SPLIT_CREASE", params.voxel_split_crease_deg);  // degrees, 0: off
  override_from_env("SCENELAB_SIM_SLAB_EDGE", params.voxel_slab_edge);            // metres, 0: off
  override_from_env("SCENELAB_SIM_SLAB_BAND", params.voxel_slab_band);            // metres, 0: off
  override_from_env("SCENELAB_SIM_SLAB_BAND_OUTLIER", params.voxel_slab_band_outlier);  // 0: off
  override_from_env("SCENELAB_SIM_BORDER_POINTS", params.voxel_border_points);          // 0: off
  override_from_env("SCENELAB_SIM_BORDER_COLOUR", params.voxel_border_colour_weight);
  override_from_env("SCENELAB_SIM_BORDER_KEEP", params.voxel_border_keep);
  override_from_env("SCENELAB_SIM_LEFTOVER_GAP", params.voxel_leftover_gap);           // metres
  override_from_env("SCENELAB_SIM_LEFTOVER_FLUSH", params.voxel_leftover_flush_size);  // points
  override_from_env("SCENELAB_SIM_MAX_SEGMENTS", params.voxel_max_segments);           // 0: no cap
  override_from_env("SCENELAB_SIM_MIN_SIZE", params.voxel_min_segment_size);
  override_from_env("SCENELAB_SIM_MIN_SIZE_UNDER_CAP", params.voxel_min_segment_size_under_cap);
  override_from_env("SCENELAB_SIM_MAX_SEGMENTS_RISK", params.voxel_max_segments_risk);
  override_from_env("SCENELAB_SIM_LAST_RESORT", params.voxel_max_segments_last_resort);
  override_from_env("SCENELAB_SIM_COLOUR_RATIO", params.voxel_colour_ratio);
  override_from_env("SCENELAB_SIM_MERGE_COLOUR_RATIO", params.voxel_merge_colour_ratio);
  override_from_env("SCENELAB_SIM_COLOUR_SPLIT", params.voxel_colour_split);
  override_from_env("SCENELAB_SIM_COLOUR_SPLIT_CHROMA", params.voxel_colour_split_chroma);
  override_from_env("SCENELAB_SIM_TEXTURE_SPLIT", params.voxel_texture_split);
  override_from_env("SCENELAB_SIM_MERGE_CHROMA", params.voxel_merge_chroma_distance);
  override_from_env("SCENELAB_SIM_MERGE_COLOUR_JUMP", params.voxel_merge_colour_jump);  // 0: off
  override_from_env("SCENELAB_SIM_FRONT_BAND", params.voxel_front_band);                // 0: off
  override_from_env("SCENELAB_SIM_LEG_STRIP", params.voxel_leg_strip_drop);             // 0: off
  override_from_env("SCENELAB_SIM_LEG_RECESS", params.voxel_leg_strip_recess);          // 0: off
  override_from_env("SCENELAB_SIM_COLOUR_DISTANCE", params.voxel_colour_distance);
  override_from_env("SCENELAB_SIM_REGION_COLOUR", params.voxel_region_colour_distance);
  override_from_env("SCENELAB_SIM_MERGE_ANGLE", params.voxel_merge_angle_deg);  // 0: off
  override_from_env("SCENELAB_SIM_LEFTOVER_SIZE", params.voxel_leftover_size);  // 0: off
  override_from_env("SCENELAB_SIM_LAYER_OVERLAP", params.voxel_layer_overlap);  // 0: off
  override_from_env("SCENELAB_SIM_ABSORB_SCORE", params.voxel_absorb_score);
  override_from_env("SCENELAB_SIM_REGION_ANGLE", params.voxel_region_angle_deg);
  override_from_env("SCENELAB_SIM_LOCAL_ANGLE", params.voxel_local_angle_deg);
  for (const char* kind : {"office", "home"})
    for (std::uint64_t seed : seeds) {
      const testing::SimScene sim_scene = testing::capture_sim_scene(kind, seed);
      const sim::RoomModel& room = sim_scene.room;
      const Scene& s = sim_scene.scene;
      ASSERT_TRUE(s.has_segments());
      const auto t0 = std::chrono::steady_clock::now();
      const Segmentation seg = segment_scene(s, params);
      const double sec =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      EXPECT_EQ(seg.method, GrowthMethod::voxels);
      const std::vector<std::int32_t> truth = testing::sim_parts(room, s);
      const SegmentationQuality q = evaluate_segmentation(truth, seg.segment);
      const SegmentationQuality qp = evaluate_segmentation(s.segment, seg.segment);
      const SegmentGraph g = build_segment_graph(s, seg, {default_context_range(kind)});
      std::cout << kind << " seed " << seed << ": points " << s.size() << " voxels " << seg.voxels
                << " segments " << seg.num_segments << " parts " << q.truth_segments
                << " pure-point share " << q.pure_point_fraction << " under-seg error "
                << q.under_segmentation_error << " | pieces " << qp.truth_segments << " pure "
                << qp.pure_point_fraction << " UE " << qp.under_segmentation_error << " | edges "
                << g.num_edges() << " seconds " << sec << "\n";
      // Every valid point in exactly one segment, sizes consistent, the graph symmetric.
      std::vector<int> count(static_cast<std::size_t>(seg.num_segments), 0);
      for (std::size_t p = 0; p < s.size(); ++p) {
        ASSERT_EQ(seg.segment[p] == kNone, !s.xyz[p].allFinite()) << kind << " point " << p;
        if (seg.segment[p] != kNone) ++count[static_cast<std::size_t>(seg.segment[p])];
      }
      EXPECT_EQ(count, seg.segment_size) << kind;
      EXPECT_EQ(g.num_edges() % 2, 0);
      for (std::size_t e = 0; e < g.edges.size(); ++e) {
        EXPECT_NE(g.edges[e].i, g.edges[e].j);
        EXPECT_LT(g.closest_distance[e], default_context_range(kind));
      }
      // SCENELAB_SIM_DUMP=1: the impure segments' part composition (diagnostic output only).
      const char* dump = std::getenv("SCENELAB_SIM_DUMP");
      if (dump != nullptr && *dump == '1') {
        const std::size_t lost = testing::dump_impure_segments(room, s, seg, truth, std::cout);
        std::cout << "  segment sizes:";
        for (int size : seg.segment_size) std::cout << " " << size;
        std::cout << "\n";
        EXPECT_LE(static_cast<double>(lost), (1.0 - q.pure_point_fraction) * s.size() + 1.0);
      }
      if (dump != nullptr && *dump == '2')
        testing::dump_segment_majorities(room, s, seg, truth, std::cout);
      sum_pure += q.pure_point_fraction;
      pooled_pure += q.pure_point_fraction * static_cast<double>(q.points);
      pooled_points += static_cast<double>(q.points);
      ++scenes;
      if (custom) continue;
      // Regression floors, per scene 0.01 below the measured pure-point share (session 25, with
      // the leg strips: office 0.9770, 0.9838, 0.9669; home 0.9340, 0.9613, 0.9445, home 1 0.0034
      // below session 24's: the cap joins a shelf's pieces otherwise and a leg strip takes 105
      // floor points; session 20 office 0.9823,
      // 0.9812, 0.9771, home 0.9458, 0.9611, 0.9392; target 0.95; session 9 office 0.976, 0.967,
      // 0.977, home 0.9415, 0.958, 0.921) and UE
      // (<= 0.047). Segment counts: the target, 30 to 120 (measured 69-118 in session 20;
      // before the last resort home 1 had 136 and office 3 121). With the tilt band
      // (SCENELAB_SIM_SPLIT_TILT=8, off by default) more segments: docs/results.md.
      const bool office = std::string(kind) == "office";
      const double measured[2][3] = {{0.977, 0.984, 0.967}, {0.934, 0.961, 0.944}};
      EXPECT_GE(q.pure_point_fraction, measured[office ? 0 : 1][seed - 1] - 0.01)
          << kind << " seed " << seed;
      EXPECT_LT(q.under_segmentation_error, 0.055) << kind << " seed " << seed;
      EXPECT_GE(seg.num_segments, 30) << kind << " seed " << seed;
      EXPECT_LE(seg.num_segments, 120) << kind << " seed " << seed;
    }
  std::cout << "mean pure-point share " << sum_pure / scenes << ", pooled over the scenes' points "
            << pooled_pure / pooled_points << "\n";
  if (!custom) {
    EXPECT_GE(sum_pure / scenes, 0.955);  // measured 0.9645 (session 20; session 9: 0.9567)
    EXPECT_GE(pooled_pure / pooled_points, 0.955);  // measured 0.9646 (target 0.95)
  }
}

/// The pure-point share of sim/'s `kind` scene `seed` with the default parameters, and with
/// `field` set to `off`.
std::pair<double, double> pure_share_with_and_without(const char* kind, std::uint64_t seed,
                                                      double SegmentationParams::*field,
                                                      double off) {
  const testing::SimScene sim_scene = testing::capture_sim_scene(kind, seed);
  const std::vector<std::int32_t> truth = testing::sim_parts(sim_scene.room, sim_scene.scene);
  SegmentationParams prm;
  const auto pure = [&] {
    return evaluate_segmentation(truth, segment_scene(sim_scene.scene, prm).segment)
        .pure_point_fraction;
  };
  const double with = pure();
  prm.*field = off;
  return {with, pure()};
}

TEST(SlowSimulatedQuality, CreaseSplitFreesASofaBack) {
  // Home 9 (sim/ seed 9): its sofa's two back cushions recline by about 21 and 26 degrees, and the
  // upright frame shows above the second and beside it. The growth's plane test (25 degrees)
  // takes the frame's strips into the cushions' region (40,814 points, 14% of them the frame's,
  // measured before session 21); the crease split cuts them off (pure share measured 0.8801
  // against 0.8485 without it; since session 21's wall-panel fix changed this room, 0.9217
  // against 0.8896).
  const auto [with, without] =
      pure_share_with_and_without("home", 9, &SegmentationParams::voxel_split_crease_deg, 0.0);
  EXPECT_GE(with, without + 0.025);
  EXPECT_GE(with, 0.91);
}

TEST(SlowSimulatedQuality, StepBandsLeaveOutVoxelsOffTheFace) {
  // Home 49 (sim/ seed 49): one sofa's seat cushion fronts stand 1 cm proud of the frame's front
  // below them (sim/'s sofa). Without voxel_slab_band_outlier the frame's front segment (37,604
  // points) holds 1,680 sofaBase and 847 floor points: 93.2% pure. With it no impure segment holds
  // that front (pure share measured 0.9509 against 0.9222). (Until session 21 this test ran on home
  // 6, whose room the simulator's fixes of that session changed.)
  const auto [with, without] =
      pure_share_with_and_without("home", 49, &SegmentationParams::voxel_slab_band_outlier, 0.0);
  EXPECT_GE(with, without + 0.02);
  EXPECT_GE(with, 0.94);
}

}  // namespace
}  // namespace scenelab
