// Benchmarks of the simulator: one million-point office scene (9 views, 640x480) generated and
// captured end to end (the 5 s budget on 2 cores), and its stages (room layout, one view).
#include <benchmark/benchmark.h>

#include "scenelab/sim/renderer.hpp"
#include "scenelab/sim/simulate.hpp"

namespace {

using namespace scenelab::sim;

void BM_SimulateOfficeScene(benchmark::State& state) {
  SimParams p;
  p.kind = "office";
  p.threads = static_cast<int>(state.range(0));
  std::uint64_t seed = 1;
  std::size_t points = 0;
  for (auto _ : state) {
    p.seed = seed++ % 8 + 1;
    const scenelab::Scene s = simulate_scene(p);
    points = s.size();
    benchmark::DoNotOptimize(s.xyz.data());
  }
  state.counters["points"] = static_cast<double>(points);
}
BENCHMARK(BM_SimulateOfficeScene)->Arg(2)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_GenerateOfficeRoom(benchmark::State& state) {
  std::uint64_t seed = 1;
  for (auto _ : state)
    benchmark::DoNotOptimize(generate_room("office", seed++ % 8 + 1).boxes.size());
}
BENCHMARK(BM_GenerateOfficeRoom)->Unit(benchmark::kMicrosecond);

void BM_RenderOneView(benchmark::State& state) {
  const RoomModel room = generate_room("office", 1);
  SimParams p;
  const auto plans = plan_views(room, p);
  const Renderer r(room);
  for (auto _ : state)
    benchmark::DoNotOptimize(r.render(plans[0].true_pose, p.kinect, 1).depth.data());
}
BENCHMARK(BM_RenderOneView)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
