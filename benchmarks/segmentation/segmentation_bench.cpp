// Speed of normals + region growing + segment graph (scenelab) against pcl::NormalEstimationOMP +
// pcl::RegionGrowing (PCL tutorial settings) on the same clouds in the same run: a synthetic fused
// room of 1,000,000 points (4 ray-cast 640x480 views) and a real 307,200-point mOSD frame; plus
// scenelab alone on sim/'s fused 9-view office (seed 1, 1,283,495 points; 1,286,203 before session
// 21's wall-panel fix).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <limits>

#include "../../tests/segmentation/pcl_baselines.hpp"
#include "../../tests/segmentation/synthetic_scene.hpp"
#include "scenelab/graph/segment_graph.hpp"
#include "scenelab/segmentation/segmentation.hpp"
#include "scenelab/sim/simulate.hpp"

namespace scenelab {
namespace {

/// The fused room: 4 views of 640x480 with depth noise (sigma 0.0005 z^2 along the ray), fused
/// and thinned by a fixed stride to exactly 1,000,000 points. Not sim/'s simulator (which had
/// not landed when this was written): known boxes seen by ray casting.
const Scene& fused_room_1m() {
  static const Scene scene = [] {
    Scene s = testing::fused_room(4, 640, 480, 0.0005);
    const std::size_t n = s.size(), target = 1000000;
    if (n <= target) return s;
    Scene t;
    t.views = s.views;
    for (std::size_t k = 0; k < target; ++k) {
      const std::size_t p = k * n / target;
      t.xyz.push_back(s.xyz[p]);
      t.rgb.push_back(s.rgb[p]);
      t.view.push_back(s.view[p]);
      t.pixel_u.push_back(s.pixel_u[p]);
      t.pixel_v.push_back(s.pixel_v[p]);
      t.label.push_back(s.label[p]);
    }
    return t;
  }();
  return scene;
}

const Scene& mosd_frame() {
  static const Scene scene = testing::load_mosd(std::string(SCENELAB_SOURCE_DIR) +
                                                "/../shared/data/kinect/mosd-learn/learn0.pcd");
  return scene;
}

Scene sim_scene(const char* kind) {
  sim::SimParams sp;
  sp.kind = kind;
  sp.seed = 1;
  return sim::simulate_scene(sp);
}
const Scene& sim_office() {
  static const Scene scene = sim_scene("office");
  return scene;
}
const Scene& sim_home() {
  static const Scene scene = sim_scene("home");
  return scene;
}

void run_scenelab(benchmark::State& state, const Scene& s, const SegmentationParams& params = {}) {
  SegmentGraphParams gp;
  gp.context_range = 0.3;
  int segments = 0, edges = 0;
  for (auto _ : state) {
    const Segmentation seg = segment_scene(s, params);
    const SegmentGraph g = build_segment_graph(s, seg, gp);
    segments = seg.num_segments;
    edges = g.num_edges();
    benchmark::DoNotOptimize(g.edges.data());
  }
  state.counters["points"] = static_cast<double>(s.size());
  state.counters["segments"] = segments;
  state.counters["edges"] = edges;
}

/// run_scenelab with one parameter at `value` (the rows that measure what one step costs).
template <class T>
void run_with(benchmark::State& state, const Scene& s, T SegmentationParams::*field, T value) {
  SegmentationParams p;
  p.*field = value;
  run_scenelab(state, s, p);
}

void run_pcl(benchmark::State& state, const Scene& s) {
  pcl::PointCloud<pcl::PointXYZRGB>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZRGB>);
  std::vector<std::uint32_t> index;
  testing::to_pcl(s, *cloud, index);
  int segments = 0;
  for (auto _ : state) {
    const std::vector<std::int32_t> seg = testing::pcl_region_growing(cloud, index, s.size(), 2);
    segments = seg.empty() ? 0 : *std::max_element(seg.begin(), seg.end()) + 1;
    benchmark::DoNotOptimize(seg.data());
  }
  state.counters["points"] = static_cast<double>(cloud->size());
  state.counters["segments"] = segments;
}

void BM_Scenelab_FusedRoom1M(benchmark::State& state) { run_scenelab(state, fused_room_1m()); }
void BM_Pcl_FusedRoom1M(benchmark::State& state) { run_pcl(state, fused_room_1m()); }
void BM_Scenelab_MosdFrame(benchmark::State& state) { run_scenelab(state, mosd_frame()); }
void BM_Scenelab_SimOffice(benchmark::State& state) { run_scenelab(state, sim_office()); }
void BM_Scenelab_FusedRoom1M_PaperRule(benchmark::State& state) {
  run_scenelab(state, fused_room_1m(), SegmentationParams::paper());
}
void BM_Pcl_MosdFrame(benchmark::State& state) { run_pcl(state, mosd_frame()); }

void BM_Scenelab_FusedRoom1M_NormalsOnly(benchmark::State& state) {
  std::vector<Eigen::Vector3f> n;
  std::vector<float> c;
  for (auto _ : state) {
    estimate_normals(fused_room_1m(), {}, n, c);
    benchmark::DoNotOptimize(n.data());
  }
}

void BM_Scenelab_FusedRoom1M_GraphOnly(benchmark::State& state) {
  const Segmentation seg = segment_scene(fused_room_1m());
  for (auto _ : state) {
    const SegmentGraph g = build_segment_graph(fused_room_1m(), seg);
    benchmark::DoNotOptimize(g.edges.data());
  }
}

BENCHMARK(BM_Scenelab_FusedRoom1M)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK(BM_Pcl_FusedRoom1M)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK(BM_Scenelab_SimOffice)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK(BM_Scenelab_FusedRoom1M_PaperRule)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);
BENCHMARK(BM_Scenelab_MosdFrame)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);
BENCHMARK(BM_Pcl_MosdFrame)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
BENCHMARK(BM_Scenelab_FusedRoom1M_NormalsOnly)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);
BENCHMARK(BM_Scenelab_FusedRoom1M_GraphOnly)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

// Session 6: the cost of the split of grown regions (voxel_split_step = 0: off).
void BM_Scenelab_FusedRoom1M_NoSplit(benchmark::State& state) {
  run_with(state, fused_room_1m(), &SegmentationParams::voxel_split_step, 0.0);
}
void BM_Scenelab_SimOffice_NoSplit(benchmark::State& state) {
  run_with(state, sim_office(), &SegmentationParams::voxel_split_step, 0.0);
}
BENCHMARK(BM_Scenelab_FusedRoom1M_NoSplit)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);
BENCHMARK(BM_Scenelab_SimOffice_NoSplit)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

// Session 9: the cost of the border points (voxel_border_points = false: off).
void BM_Scenelab_SimOffice_NoBorderPoints(benchmark::State& state) {
  run_with(state, sim_office(), &SegmentationParams::voxel_border_points, false);
}
BENCHMARK(BM_Scenelab_SimOffice_NoBorderPoints)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

// Session 22: the cost of the texture cut-out (voxel_texture_split = 0: off).
void BM_Scenelab_SimOffice_NoTextureSplit(benchmark::State& state) {
  run_with(state, sim_office(), &SegmentationParams::voxel_texture_split, 0.0);
}
BENCHMARK(BM_Scenelab_SimOffice_NoTextureSplit)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

// Session 10: the segment cap on a scene above it (home seed 1: 138 segments without the cap,
// 132 with the default risk limit in session 10, 120 with none; 136 before session 20's last
// resort, 118 with it).
void BM_Scenelab_SimHome(benchmark::State& state) { run_scenelab(state, sim_home()); }
void BM_Scenelab_SimHome_NoCap(benchmark::State& state) {
  run_with(state, sim_home(), &SegmentationParams::voxel_max_segments, 0);
}
void BM_Scenelab_SimHome_HardCap(benchmark::State& state) {
  run_with(state, sim_home(), &SegmentationParams::voxel_max_segments_risk,
           std::numeric_limits<double>::infinity());
}
BENCHMARK(BM_Scenelab_SimHome)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK(BM_Scenelab_SimHome_NoCap)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);
BENCHMARK(BM_Scenelab_SimHome_HardCap)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

// Session 20: the cost of the cap's last resort (voxel_max_segments_last_resort = false: off), on
// the same home (136 segments without it, 118 with it).
void BM_Scenelab_SimHome_NoLastResort(benchmark::State& state) {
  run_with(state, sim_home(), &SegmentationParams::voxel_max_segments_last_resort, false);
}
BENCHMARK(BM_Scenelab_SimHome_NoLastResort)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

// Session 13: the cost of the stepped bands (voxel_slab_band = 0: off), on the same home.
void BM_Scenelab_SimHome_NoSlabBand(benchmark::State& state) {
  run_with(state, sim_home(), &SegmentationParams::voxel_slab_band, 0.0);
}
BENCHMARK(BM_Scenelab_SimHome_NoSlabBand)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

// Session 24: the cost of the front bands (voxel_front_band = 0: off), on the same home.
void BM_Scenelab_SimHome_NoFrontBand(benchmark::State& state) {
  run_with(state, sim_home(), &SegmentationParams::voxel_front_band, 0.0);
}
BENCHMARK(BM_Scenelab_SimHome_NoFrontBand)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

// Session 25: the cost of the leg strips (voxel_leg_strip_drop and voxel_leg_strip_recess = 0:
// off), on the same home.
void BM_Scenelab_SimHome_NoLegStrip(benchmark::State& state) {
  SegmentationParams p;
  p.voxel_leg_strip_drop = 0.0;
  p.voxel_leg_strip_recess = 0.0;
  run_scenelab(state, sim_home(), p);
}
BENCHMARK(BM_Scenelab_SimHome_NoLegStrip)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

// Session 16: the cost of the crease split (voxel_split_crease_deg = 0: off), on the 1M-point room
// and on the home of BM_Scenelab_SimHome.
void BM_Scenelab_FusedRoom1M_NoCrease(benchmark::State& state) {
  run_with(state, fused_room_1m(), &SegmentationParams::voxel_split_crease_deg, 0.0);
}
void BM_Scenelab_SimHome_NoCrease(benchmark::State& state) {
  run_with(state, sim_home(), &SegmentationParams::voxel_split_crease_deg, 0.0);
}
BENCHMARK(BM_Scenelab_FusedRoom1M_NoCrease)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);
BENCHMARK(BM_Scenelab_SimHome_NoCrease)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

// Session 14: the cost of the colour split (voxel_colour_split = 0: off), on the office of
// BM_Scenelab_SimOffice.
void BM_Scenelab_SimOffice_NoColourSplit(benchmark::State& state) {
  run_with(state, sim_office(), &SegmentationParams::voxel_colour_split, 0.0);
}
BENCHMARK(BM_Scenelab_SimOffice_NoColourSplit)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

// Session 19: the cost of the room under the cap (voxel_min_segment_size_under_cap = 0: off): on
// the home of BM_Scenelab_SimHome (136 segments: over the cap, so both runs after the first merge
// pass), on the office of BM_Scenelab_SimOffice and on the 1M-point room.
void BM_Scenelab_SimHome_NoUnderCap(benchmark::State& state) {
  run_with(state, sim_home(), &SegmentationParams::voxel_min_segment_size_under_cap, 0);
}
void BM_Scenelab_SimOffice_NoUnderCap(benchmark::State& state) {
  run_with(state, sim_office(), &SegmentationParams::voxel_min_segment_size_under_cap, 0);
}
void BM_Scenelab_FusedRoom1M_NoUnderCap(benchmark::State& state) {
  run_with(state, fused_room_1m(), &SegmentationParams::voxel_min_segment_size_under_cap, 0);
}
BENCHMARK(BM_Scenelab_SimHome_NoUnderCap)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);
BENCHMARK(BM_Scenelab_SimOffice_NoUnderCap)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);
BENCHMARK(BM_Scenelab_FusedRoom1M_NoUnderCap)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

}  // namespace
}  // namespace scenelab

BENCHMARK_MAIN();
