// Inference benchmarks on two models, each benchmark name ending in the model it uses:
// "Trained" = parsimon trained by BCFW on home fold 1's training scenes (in-process, a few
// passes; or loaded from the model file named by SCENELAB_BENCH_MODEL), "Random" = a
// FIXED-SEED RANDOM parsimonious-like model (bench_energies.hpp). Real: the 28 Cornell home
// scene graphs with their real features; QPBO with both max-flow routines, the exact solver, and
// in one run per scene the tight and the paper's GLPK MIP (30 s cap each) against the exact
// solver. Synthetic: N = 50, 200, 1000 segments at K = 17 with about 8 directed edges per node.
// The weights used are printed on stderr and stored in the benchmark context.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "bench_energies.hpp"
#include "scenelab/eval/experiment.hpp"
#include "scenelab/inference/exact.hpp"
#include "scenelab/inference/mip.hpp"
#include "scenelab/inference/qpbo.hpp"
#include "scenelab/io/cornell.hpp"
#include "scenelab/model/model_file.hpp"

namespace scenelab::bench {
namespace {

constexpr double kMipCapSeconds = 30.0;
constexpr double kTrainC = 100.0;  // the C of the documented BCFW rows (docs/results.md)
constexpr int kTrainPasses = 30;   // fewer than the documented 300, to train in seconds

enum Weights { kTrained = 0, kRandom = 1 };
const char* weights_name(int w) { return w == kTrained ? "Trained" : "Random"; }

struct HomeData {
  SegmentDataset dataset;
  std::vector<BinnedGraph> graphs;
  RandomModelParams random_model;
  Model trained_model;
  std::string trained_description;
  std::vector<Energy> energies[2];  // per Weights, one per home scene
};

// The trained model: loaded from $SCENELAB_BENCH_MODEL, else parsimon trained in-process by
// BCFW on the training scenes of home fold 1 (the published folds).
Model trained_model(const SegmentDataset& dataset, std::string* description) {
  if (const char* path = std::getenv("SCENELAB_BENCH_MODEL"); path && *path) {
    Model m = load_model(path);
    if (m.num_labels() != dataset.label_set.size())
      throw InvalidArgument("model has " + std::to_string(m.num_labels()) + " labels, home has " +
                                std::to_string(dataset.label_set.size()),
                            path);
    *description = std::string(to_string(m.variant)) + " loaded from " + path;
    return m;
  }
  ExperimentParams p;
  p.variant = "parsimon";
  p.trainer = "bcfw";
  p.passes = kTrainPasses;
  const std::vector<Fold> folds = make_folds(dataset, 4);
  const auto start = std::chrono::steady_clock::now();
  Model m = train_on(dataset, folds[0].train, p, kTrainC);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  char text[256];
  std::snprintf(text, sizeof text,
                "parsimon trained in-process by BCFW (C = %g, %d passes) on the %zu training "
                "scenes of home fold 1 in %.1f s",
                kTrainC, kTrainPasses, folds[0].train.size(), s);
  *description = text;
  return m;
}

const HomeData& home() {
  static const HomeData data = [] {
    const std::filesystem::path folder =
        std::filesystem::path(SCENELAB_SOURCE_DIR) / ".." / "shared" / "data" / "cornell" / "home";
    HomeData d;
    d.dataset = read_cornell(folder);
    d.graphs = binned_graphs(d.dataset);
    d.random_model = calibrated(RandomModelParams{}, d.graphs);
    for (const BinnedGraph& g : d.graphs)
      d.energies[kRandom].push_back(random_model_energy(g, d.dataset.label_set, d.random_model));
    d.trained_model = trained_model(d.dataset, &d.trained_description);
    // Every node of every scene (unlabelled segments included), as a deployed labeller sees it.
    for (const SegmentScene& scene : d.dataset.scenes)
      d.energies[kTrained].push_back(
          build_energy(d.trained_model, prepare_scene(d.trained_model, scene)));
    const std::string random = "fixed-seed random parsimonious-like model (seed " +
                               std::to_string(d.random_model.seed) +
                               ", bench_energies.hpp), not trained";
    std::fprintf(stderr, "weights Trained: %s\nweights Random: %s\n", d.trained_description.c_str(),
                 random.c_str());
    benchmark::AddCustomContext("weights_Trained", d.trained_description);
    benchmark::AddCustomContext("weights_Random", random);
    return d;
  }();
  return data;
}

const std::vector<Energy>& home_energies(int weights) { return home().energies[weights]; }

const Energy& synthetic(int n, int weights) {
  static std::map<std::pair<int, int>, Energy> cache;
  auto it = cache.find({n, weights});
  if (it == cache.end()) {
    const HomeData& h = home();
    Energy e;
    if (weights == kRandom) {
      const BinnedGraph g = synthetic_graph(n, 8, 1000 + n, h.graphs);
      e = random_model_energy(g, h.dataset.label_set, h.random_model);
    } else {
      const SegmentScene scene = synthetic_scene(n, 8, 1000 + n, h.dataset);
      e = build_energy(h.trained_model, prepare_scene(h.trained_model, scene));
    }
    it = cache.emplace(std::make_pair(n, weights), std::move(e)).first;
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
  state.counters["fixed_fraction"] =
      static_cast<double>(solver.last_fixed()) / std::max<std::size_t>(1, r.persistent.size());
}

// The timed loop of the QPBO benchmarks, then their counters.
void time_qpbo(benchmark::State& state, const Energy& e, MaxFlowAlgorithm algorithm) {
  QpboSolver solver({algorithm});
  Labeling r = solver.solve(e);  // warm-up: the buffers are sized once, then reused
  for (auto _ : state) {
    r = solver.solve(e);
    benchmark::DoNotOptimize(r.label.data());
  }
  report_qpbo(state, r, e, solver);
}

// Args: max-flow algorithm, scene, weights.
void BM_HomeQpbo(benchmark::State& state) {
  const Energy& e = home_energies(static_cast<int>(state.range(2)))[state.range(1)];
  time_qpbo(state, e, static_cast<MaxFlowAlgorithm>(state.range(0)));
}

// The baseline of the dominance pre-fixing, in the same binary: push-relabel on the plain graph
// (QpboParams::fix_dominated = false). Args: scene, weights.
void BM_HomeQpboPlain(benchmark::State& state) {
  const Energy& e = home_energies(static_cast<int>(state.range(1)))[state.range(0)];
  QpboParams params;
  params.fix_dominated = false;
  QpboSolver solver(params);
  Labeling r = solver.solve(e);
  for (auto _ : state) {
    r = solver.solve(e);
    benchmark::DoNotOptimize(r.label.data());
  }
  report_qpbo(state, r, e, solver);
}

// What the exact solver's reduction leaves: states removed by dead-end elimination, nodes left
// undecided and their components.
void report_reduction(benchmark::State& state, const Energy& e) {
  const ExactReduction red = reduce_for_exact(e);
  int undecided = 0;
  for (int c : red.component) undecided += c >= 0;
  state.counters["dee_removed_fraction"] =
      static_cast<double>(red.removed) / std::max<std::size_t>(1, red.allowed.size());
  state.counters["undecided"] = undecided;
  state.counters["components"] = red.num_components;
}

// Args: scene, weights.
// The timed loop of every exact benchmark and its counters (proof, branch-and-bound nodes,
// value, gap).
void time_exact(benchmark::State& state, const Energy& e, const ExactParams& params) {
  Labeling r;
  for (auto _ : state) {
    r = solve_exact(e, params);
    benchmark::DoNotOptimize(r.label.data());
  }
  state.counters["optimal"] = r.stats.status == SolveStatus::optimal;
  state.counters["bb_nodes"] = static_cast<double>(r.stats.iterations);
  state.counters["value"] = r.stats.objective;
  state.counters["gap"] = r.stats.bound - r.stats.objective;
}

void BM_HomeExact(benchmark::State& state) {
  const Energy& e = home_energies(static_cast<int>(state.range(1)))[state.range(0)];
  time_exact(state, e, ExactParams{});
  state.counters["nodes"] = e.num_nodes;
  report_reduction(state, e);
}

// The reductions' baseline in the same binary. Args: scene, weights, switches (bit 1: no
// dead-end elimination, 2: no component split, 4: no triplet clusters).
void BM_AblationExactHome(benchmark::State& state) {
  const Energy& e = home_energies(static_cast<int>(state.range(1)))[state.range(0)];
  ExactParams params;
  params.eliminate_dead_ends = !(state.range(2) & 1);
  params.split_components = !(state.range(2) & 2);
  if (state.range(2) & 4) params.max_triplets = 0;
  params.time_limit_seconds = 60;
  time_exact(state, e, params);
}

struct Comparison {
  double exact_s, tight_s, paper_s;
  bool tight_optimal, paper_capped;
};
std::vector<Comparison>& comparisons(int weights) {
  static std::vector<Comparison> all[2];
  return all[weights];
}

// One run per scene: exact (median of 5 calls), tight MIP and paper MIP (each capped, both
// warm-started from the QPBO rounding), all on the same energy in the same process.
// Args: scene, weights.
void BM_HomeMipVsExact(benchmark::State& state) {
  const int weights = static_cast<int>(state.range(1));
  const Energy& e = home_energies(weights)[state.range(0)];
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
    comparisons(weights).push_back(c);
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
  for (const Comparison& c : comparisons(static_cast<int>(state.range(0)))) {
    exact.push_back(c.exact_s);
    paper.push_back(c.paper_s);
    tight.push_back(c.tight_s);
    paper_ratio.push_back(c.paper_s / c.exact_s);
    tight_ratio.push_back(c.tight_s / c.exact_s);
    capped += c.paper_capped;
    tight_proved += c.tight_optimal;
  }
  state.counters["scenes"] =
      static_cast<double>(comparisons(static_cast<int>(state.range(0))).size());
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

// Args: max-flow algorithm, N, weights.
void BM_SyntheticQpbo(benchmark::State& state) {
  const Energy& e = synthetic(static_cast<int>(state.range(1)), static_cast<int>(state.range(2)));
  time_qpbo(state, e, static_cast<MaxFlowAlgorithm>(state.range(0)));
}

// Args: N, weights.
void BM_SyntheticExact(benchmark::State& state) {
  const Energy& e = synthetic(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  ExactParams params;
  params.time_limit_seconds = 60;
  time_exact(state, e, params);
  report_reduction(state, e);
}

// Args: formulation, N, weights.
void BM_SyntheticMip(benchmark::State& state) {
  const Energy& e = synthetic(static_cast<int>(state.range(1)), static_cast<int>(state.range(2)));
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
  const int scenes = static_cast<int>(home_energies(kTrained).size());
  auto name = [](const char* base, int w) { return std::string(base) + weights_name(w); };
  for (int w : {kTrained, kRandom}) {
    for (int alg : {0, 1})
      for (int s = 0; s < scenes; ++s)
        benchmark::RegisterBenchmark(name("BM_HomeQpbo", w).c_str(), BM_HomeQpbo)
            ->Args({alg, s, w})
            ->Unit(benchmark::kMillisecond);
    for (int s = 0; s < scenes; ++s)
      benchmark::RegisterBenchmark(name("BM_HomeQpboPlain", w).c_str(), BM_HomeQpboPlain)
          ->Args({s, w})
          ->Unit(benchmark::kMillisecond);
    for (int s = 0; s < scenes; ++s)
      benchmark::RegisterBenchmark(name("BM_HomeExact", w).c_str(), BM_HomeExact)
          ->Args({s, w})
          ->Unit(benchmark::kMillisecond);
    for (int s = 0; s < scenes; ++s)
      for (int v : {0, 1, 2, 4, 7})
        benchmark::RegisterBenchmark(name("BM_AblationExactHome", w).c_str(), BM_AblationExactHome)
            ->Args({s, w, v})
            ->Unit(benchmark::kMillisecond);
    for (int alg : {0, 1})
      for (int n : {50, 200, 1000})
        benchmark::RegisterBenchmark(name("BM_SyntheticQpbo", w).c_str(), BM_SyntheticQpbo)
            ->Args({alg, n, w})
            ->Unit(benchmark::kMillisecond);
    for (int n : {50, 200, 1000})
      benchmark::RegisterBenchmark(name("BM_SyntheticExact", w).c_str(), BM_SyntheticExact)
          ->Args({n, w})
          ->Unit(benchmark::kMillisecond);
    for (int f : {0, 1})
      for (int n : {50, 200, 1000})
        benchmark::RegisterBenchmark(name("BM_SyntheticMip", w).c_str(), BM_SyntheticMip)
            ->Args({f, n, w})
            ->Iterations(1)
            ->Unit(benchmark::kMillisecond);
  }
  for (int w : {kTrained, kRandom}) {
    for (int s = 0; s < scenes; ++s)
      benchmark::RegisterBenchmark(name("BM_HomeMipVsExact", w).c_str(), BM_HomeMipVsExact)
          ->Args({s, w})
          ->Iterations(1)
          ->Unit(benchmark::kSecond);
    benchmark::RegisterBenchmark((name("BM_HomeMipVsExact", w) + "Summary").c_str(),
                                 BM_HomeMipVsExactSummary)
        ->Arg(w)
        ->Iterations(1);
  }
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
