// io benchmarks: reading the 28 Cornell home scene files (target: under 1 s), the whole Cornell
// folders, and a 640x480 mOSD PCD frame, each against a baseline in the same binary (the bare
// file bytes; PCL's own loader without scenelab's checks and conversion).
#include <benchmark/benchmark.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "scenelab/io/cornell.hpp"
#include "scenelab/io/point_cloud.hpp"
#include "scenelab/io/scene_bundle.hpp"

namespace {

namespace fs = std::filesystem;
const fs::path kData = fs::path(SCENELAB_SOURCE_DIR) / ".." / "shared" / "data";
const fs::path kHome = kData / "cornell" / "home";
const fs::path kOffice = kData / "cornell" / "office";
const fs::path kMosd = kData / "kinect" / "mosd-learn" / "learn0.pcd";

std::vector<fs::path> home_scene_files() {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(kHome / "scenes")) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return std::move(s).str();
}

// Baseline: only the bytes of the 28 files.
void BM_HomeSceneFilesBytesOnly(benchmark::State& state) {
  const auto files = home_scene_files();
  for (auto _ : state) {
    std::size_t bytes = 0;
    for (const auto& f : files) bytes += slurp(f).size();
    benchmark::DoNotOptimize(bytes);
  }
}
BENCHMARK(BM_HomeSceneFilesBytesOnly)->Unit(benchmark::kMillisecond);

// All 28 home/scenes/datas_<n>.txt through read_cornell_scene.
void BM_ReadHomeSceneFiles(benchmark::State& state) {
  const auto files = home_scene_files();
  const scenelab::LabelSet labels = scenelab::LabelSet::home();
  for (auto _ : state) {
    int edges = 0;
    for (const auto& f : files) edges += scenelab::read_cornell_scene(f, labels).num_edges();
    if (edges != 6330) state.SkipWithError("wrong edge count");
    benchmark::DoNotOptimize(edges);
  }
}
BENCHMARK(BM_ReadHomeSceneFiles)->Unit(benchmark::kMillisecond);

// The whole home folder: scenes, nodefeats.tsv join, label maps, folds.
void BM_ReadCornellHome(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(scenelab::read_cornell(kHome).num_nodes());
}
BENCHMARK(BM_ReadCornellHome)->Unit(benchmark::kMillisecond);

void BM_ReadCornellOffice(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(scenelab::read_cornell(kOffice).num_nodes());
}
BENCHMARK(BM_ReadCornellOffice)->Unit(benchmark::kMillisecond);

// Baseline: PCL's loader into a PCLPointCloud2, no checks, no conversion.
void BM_MosdPcdPclLoadOnly(benchmark::State& state) {
  for (auto _ : state) {
    pcl::PCLPointCloud2 cloud;
    if (pcl::io::loadPCDFile(kMosd.string(), cloud) < 0) state.SkipWithError("PCL failed");
    benchmark::DoNotOptimize(cloud.data.data());
  }
}
BENCHMARK(BM_MosdPcdPclLoadOnly)->Unit(benchmark::kMillisecond);

// read_point_cloud: our header/size checks, PCL's decoder, conversion to a Scene.
void BM_ReadMosdPcd(benchmark::State& state) {
  for (auto _ : state) {
    const scenelab::Scene s = scenelab::read_point_cloud(kMosd);
    if (s.size() != 307200) state.SkipWithError("wrong point count");
    benchmark::DoNotOptimize(s.xyz.data());
  }
}
BENCHMARK(BM_ReadMosdPcd)->Unit(benchmark::kMillisecond);

// A scene bundle of the mOSD frame (compressed cloud.pcd + views.json), written and read.
void BM_WriteReadSceneBundle(benchmark::State& state) {
  const scenelab::Scene s = scenelab::read_point_cloud(kMosd);
  const fs::path dir = fs::temp_directory_path() / "scenelab_bench_bundle";
  for (auto _ : state) {
    scenelab::write_scene_bundle(s, dir);
    benchmark::DoNotOptimize(scenelab::read_scene_bundle(dir).size());
  }
  fs::remove_all(dir);
}
BENCHMARK(BM_WriteReadSceneBundle)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
