// Inference benchmarks. Real: the 28 Cornell home scene graphs with their real binned features,
// scored by a FIXED-SEED RANDOM parsimonious-like model (no trained weights yet; the scores are
// not a trained model's). QPBO with both max-flow routines, the exact solver, and in one run per
// scene the tight and the paper's GLPK MIP (30 s cap each) against the exact solver. Synthetic:
// N = 50, 200, 1000 segments at K = 17 with about 8 directed edges per node.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "bench_energies.hpp"
#include "scenelab/inference/exact.hpp"
#include "scenelab/inference/mip.hpp"
#include "scenelab/inference/qpbo.hpp"
#include "scenelab/io/cornell.hpp"

namespace scenelab::bench {
namespace {

constexpr double kMipCapSeconds = 30.0;

struct HomeData {
  std::vector<BinnedGraph> graphs;
  LabelSet labels;
  RandomModelParams model;
  std::vector<Energy> energies;
};

const HomeData& home() {
  static const HomeData data = [] {
    const std::filesystem::path folder =
        std::filesystem::path(SCENELAB_SOURCE_DIR) / ".." / "shared" / "data" / "cornell" / "home";
    const SegmentDataset dataset = read_cornell(folder);
    HomeData d;
    d.graphs = binned_graphs(dataset);
    d.labels = dataset.label_set;
    d.model = calibrated(RandomModelParams{}, d.graphs);
    for (const BinnedGraph& g : d.graphs)
      d.energies.push_back(random_model_energy(g, d.labels, d.model));
    return d;
  }();
  return data;
}

const std::vector<Energy>& home_energies() { return home().energies; }

const Energy& synthetic(int n) {
  static std::map<int, Energy> cache;
  auto it = cache.find(n);
  if (it == cache.end()) {
    const BinnedGraph g = synthetic_graph(n, 8, 1000 + n, home().graphs);
    it = cache.emplace(n, random_model_energy(g, home().labels, home().model)).first;
  }
  return it->second;
}

void report_qpbo(benchmark::State& state, const Labeling& r, const Energy& e,
                 const QpboSolver& solver) {
  state.counters["build_fraction"] = solver.last_build_seconds() / r.stats.seconds;
  int half = 0;
  for (auto p : r.persistent) half += p ? 0 : 1;
  state.counters["nodes"] = e.num_nodes;
  state.counters["edges"] = e.num_edges();
  state.counters["half_fraction"] =
      static_cast<double>(half) / std::max<std::size_t>(1, r.persistent.size());
  state.counters["arcs"] = static_cast<double>(r.stats.iterations);
}

void BM_HomeQpbo(benchmark::State& state) {
  const Energy& e = home_energies()[state.range(1)];
  QpboSolver solver({static_cast<MaxFlowAlgorithm>(state.range(0))});
  Labeling r = solver.solve(e);  // warm-up: the buffers are sized once, then reused
  for (auto _ : state) {
    r = solver.solve(e);
    benchmark::DoNotOptimize(r.label.data());
  }
  report_qpbo(state, r, e, solver);
}

void BM_HomeExact(benchmark::State& state) {
  const Energy& e = home_energies()[state.range(0)];
  Labeling r;
  for (auto _ : state) {
    r = solve_exact(e);
    benchmark::DoNotOptimize(r.label.data());
  }
  state.counters["nodes"] = e.num_nodes;
  state.counters["optimal"] = r.stats.status == SolveStatus::optimal;
  state.counters["bb_nodes"] = static_cast<double>(r.stats.iterations);
  state.counters["value"] = r.stats.objective;
  state.counters["gap"] = r.stats.bound - r.stats.objective;
}

struct Comparison {
  double exact_s, tight_s, paper_s;
  bool tight_optimal, paper_capped;
};
std::vector<Comparison>& comparisons() {
  static std::vector<Comparison> all;
  return all;
}

// One run per scene: exact (median of 5 calls), tight MIP and paper MIP (each capped, both
// warm-started from the QPBO rounding), all on the same energy in the same process.
void BM_HomeMipVsExact(benchmark::State& state) {
  const Energy& e = home_energies()[state.range(0)];
  for (auto _ : state) {
    std::vector<double> times;
    Labeling exact;
    for (int r = 0; r < 5; ++r) {
      exact = solve_exact(e);
      times.push_back(exact.stats.seconds);
    }
    std::sort(times.begin(), times.end());
    const Labeling start = solve_qpbo(e);
    MipParams params;
    params.time_limit_seconds = kMipCapSeconds;
    params.warm_start = &start;
    params.formulation = MipFormulation::tight;
    const Labeling tight = solve_mip(e, params);
    params.formulation = MipFormulation::paper;
    const Labeling paper = solve_mip(e, params);
    const double tol = 1e-6 * (1 + std::abs(exact.stats.objective));
    Comparison c{times[2], tight.stats.seconds, paper.stats.seconds,
                 tight.stats.status == SolveStatus::optimal,
                 paper.stats.status != SolveStatus::optimal};
    comparisons().push_back(c);
    state.counters["nodes"] = e.num_nodes;
    state.counters["exact_ms"] = 1e3 * c.exact_s;
    state.counters["exact_optimal"] = exact.stats.status == SolveStatus::optimal;
    state.counters["tight_s"] = c.tight_s;
    state.counters["tight_optimal"] = c.tight_optimal;
    state.counters["paper_s"] = c.paper_s;
    state.counters["paper_capped"] = c.paper_capped;
    state.counters["paper_gap"] = paper.stats.bound - paper.stats.objective;
    state.counters["paper_speedup_lb"] = c.paper_s / c.exact_s;
    state.counters["tight_speedup"] = c.tight_s / c.exact_s;
    // The exact optimum is never beaten by a MIP incumbent, and equals a proved tight optimum.
    state.counters["consistent"] =
        tight.stats.objective <= exact.stats.objective + tol &&
        paper.stats.objective <= exact.stats.objective + tol &&
        (!c.tight_optimal || std::abs(tight.stats.objective - exact.stats.objective) <= tol);
  }
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// Runs last: the medians over the scenes compared above.
void BM_HomeMipVsExactSummary(benchmark::State& state) {
  for (auto _ : state) {
  }
  std::vector<double> exact, paper, tight, paper_ratio, tight_ratio;
  int capped = 0, tight_proved = 0;
  for (const Comparison& c : comparisons()) {
    exact.push_back(c.exact_s);
    paper.push_back(c.paper_s);
    tight.push_back(c.tight_s);
    paper_ratio.push_back(c.paper_s / c.exact_s);
    tight_ratio.push_back(c.tight_s / c.exact_s);
    capped += c.paper_capped;
    tight_proved += c.tight_optimal;
  }
  state.counters["scenes"] = static_cast<double>(comparisons().size());
  state.counters["exact_median_ms"] = 1e3 * median(exact);
  state.counters["exact_max_ms"] =
      exact.empty() ? 0.0 : 1e3 * *std::max_element(exact.begin(), exact.end());
  state.counters["paper_median_s"] = median(paper);
  state.counters["paper_capped"] = capped;
  state.counters["tight_median_s"] = median(tight);
  state.counters["tight_proved"] = tight_proved;
  state.counters["paper_speedup_median_lb"] = median(paper_ratio);
  state.counters["paper_speedup_min_lb"] =
      paper_ratio.empty() ? 0.0 : *std::min_element(paper_ratio.begin(), paper_ratio.end());
  state.counters["tight_speedup_median"] = median(tight_ratio);
}

void BM_SyntheticQpbo(benchmark::State& state) {
  const Energy& e = synthetic(static_cast<int>(state.range(1)));
  QpboSolver solver({static_cast<MaxFlowAlgorithm>(state.range(0))});
  Labeling r = solver.solve(e);  // warm-up: the buffers are sized once, then reused
  for (auto _ : state) {
    r = solver.solve(e);
    benchmark::DoNotOptimize(r.label.data());
  }
  report_qpbo(state, r, e, solver);
}

void BM_SyntheticExact(benchmark::State& state) {
  const Energy& e = synthetic(static_cast<int>(state.range(0)));
  ExactParams params;
  params.time_limit_seconds = 60;
  Labeling r;
  for (auto _ : state) {
    r = solve_exact(e, params);
    benchmark::DoNotOptimize(r.label.data());
  }
  state.counters["optimal"] = r.stats.status == SolveStatus::optimal;
  state.counters["bb_nodes"] = static_cast<double>(r.stats.iterations);
  state.counters["gap"] = r.stats.bound - r.stats.objective;
}

void BM_SyntheticMip(benchmark::State& state) {
  const Energy& e = synthetic(static_cast<int>(state.range(1)));
  const Labeling start = solve_qpbo(e);
  MipParams params;
  params.formulation = static_cast<MipFormulation>(state.range(0));
  params.time_limit_seconds = kMipCapSeconds;
  params.warm_start = &start;
  Labeling r;
  for (auto _ : state) {
    r = solve_mip(e, params);
    benchmark::DoNotOptimize(r.label.data());
  }
  state.counters["optimal"] = r.stats.status == SolveStatus::optimal;
  state.counters["capped"] = r.stats.status == SolveStatus::time_limit;
  state.counters["gap"] = r.stats.bound - r.stats.objective;
}

void register_all() {
  const int scenes = static_cast<int>(home_energies().size());
  for (int alg : {0, 1})
    for (int s = 0; s < scenes; ++s)
      benchmark::RegisterBenchmark("BM_HomeQpbo", BM_HomeQpbo)
          ->Args({alg, s})
          ->Unit(benchmark::kMillisecond);
  for (int s = 0; s < scenes; ++s)
    benchmark::RegisterBenchmark("BM_HomeExact", BM_HomeExact)
        ->Arg(s)
        ->Unit(benchmark::kMillisecond);
  for (int alg : {0, 1})
    for (int n : {50, 200, 1000})
      benchmark::RegisterBenchmark("BM_SyntheticQpbo", BM_SyntheticQpbo)
          ->Args({alg, n})
          ->Unit(benchmark::kMillisecond);
  for (int n : {50, 200, 1000})
    benchmark::RegisterBenchmark("BM_SyntheticExact", BM_SyntheticExact)
        ->Arg(n)
        ->Unit(benchmark::kMillisecond);
  for (int f : {0, 1})
    for (int n : {50, 200, 1000})
      benchmark::RegisterBenchmark("BM_SyntheticMip", BM_SyntheticMip)
          ->Args({f, n})
          ->Iterations(1)
          ->Unit(benchmark::kMillisecond);
  for (int s = 0; s < scenes; ++s)
    benchmark::RegisterBenchmark("BM_HomeMipVsExact", BM_HomeMipVsExact)
        ->Arg(s)
        ->Iterations(1)
        ->Unit(benchmark::kSecond);
  benchmark::RegisterBenchmark("BM_HomeMipVsExactSummary", BM_HomeMipVsExactSummary)->Iterations(1);
}

}  // namespace
}  // namespace scenelab::bench

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  scenelab::bench::register_all();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
