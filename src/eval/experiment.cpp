// The compiled part of eval/experiment.hpp: fold set-up, per-fold binning and C selection
// inside the training scenes, training, test-time inference and the fold-averaged figures.
#include "scenelab/eval/experiment.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <map>
#include <numeric>
#include <random>
#include <thread>

#include "scenelab/core/error.hpp"
#include "scenelab/eval/boosted_edge_model.hpp"
#include "scenelab/eval/boosted_node_model.hpp"

#include "scenelab/inference/mip.hpp"
#include "scenelab/inference/qpbo.hpp"
#include "scenelab/learning/bcfw.hpp"
#if __has_include("scenelab/inference/exact.hpp")
#include "scenelab/inference/exact.hpp"
#define SCENELAB_HAVE_EXACT 1
#endif
#include "run_jobs.hpp"

namespace scenelab {

SegmentScene drop_unlabelled(const SegmentScene& scene) {
  SegmentScene out;
  out.name = scene.name;
  std::vector<int> index(static_cast<std::size_t>(scene.num_nodes()), -1);
  std::vector<int> kept;
  for (int i = 0; i < scene.num_nodes(); ++i)
    if (scene.labels[static_cast<std::size_t>(i)] >= 0) {
      index[static_cast<std::size_t>(i)] = static_cast<int>(kept.size());
      kept.push_back(i);
    }
  const auto n = static_cast<Eigen::Index>(kept.size());
  out.node_features.resize(n, scene.node_features.cols());
  out.raw_node_features.resize(scene.raw_node_features.cols() ? n : 0,
                               scene.raw_node_features.cols());
  for (Eigen::Index r = 0; r < n; ++r) {
    const int i = kept[static_cast<std::size_t>(r)];
    out.segment_ids.push_back(scene.segment_ids[static_cast<std::size_t>(i)]);
    out.labels.push_back(scene.labels[static_cast<std::size_t>(i)]);
    out.node_features.row(r) = scene.node_features.row(i);
    if (scene.raw_node_features.cols())
      out.raw_node_features.row(r) = scene.raw_node_features.row(i);
  }
  std::vector<int> kept_edges;
  for (int e = 0; e < scene.num_edges(); ++e) {
    const Edge& edge = scene.edges[static_cast<std::size_t>(e)];
    const int a = index[static_cast<std::size_t>(edge.i)],
              b = index[static_cast<std::size_t>(edge.j)];
    if (a >= 0 && b >= 0) {
      out.edges.push_back({a, b});
      kept_edges.push_back(e);
    }
  }
  out.edge_features.resize(static_cast<Eigen::Index>(kept_edges.size()),
                           scene.edge_features.cols());
  if (scene.edge_features.rows() == scene.num_edges())
    for (std::size_t r = 0; r < kept_edges.size(); ++r)
      out.edge_features.row(static_cast<Eigen::Index>(r)) = scene.edge_features.row(kept_edges[r]);
  return out;
}

std::vector<Fold> make_folds(const SegmentDataset& dataset, int k) {
  if (static_cast<int>(dataset.folds.size()) == k) return dataset.folds;
  const int n = static_cast<int>(dataset.scenes.size());
  if (k < 2 || k > n)
    throw InvalidArgument("cannot make " + std::to_string(k) + " folds of " + std::to_string(n) +
                          " scenes");
  std::vector<Fold> folds(static_cast<std::size_t>(k));
  for (int f = 0; f < k; ++f) {
    const int lo = f * n / k, hi = (f + 1) * n / k;
    for (int s = 0; s < n; ++s) (s >= lo && s < hi ? folds[f].test : folds[f].train).push_back(s);
  }
  return folds;
}

Model make_fold_model(const SegmentDataset& dataset, const std::vector<int>& train,
                      const ExperimentParams& params) {
  if (train.empty()) throw InvalidArgument("no training scenes");
  const Variant variant = parse_variant(params.variant);
  FeatureSpec fs;
  // "all": every raw node feature of the dataset; image / shape: Cornell column subsets.
  if (params.features != "all") fs.node_features = cornell_feature_subset(params.features);
  const SegmentScene& first = dataset.scenes[static_cast<std::size_t>(train[0])];
  const bool have_raw = first.raw_node_features.cols() > 0 || !dataset.node_binned;
  fs.num_raw_node_features =
      dataset.node_binned ? static_cast<int>(first.node_features.cols()) / dataset.bins_per_feature
                          : static_cast<int>(first.node_features.cols());
  if (first.raw_node_features.cols() > 0)
    fs.num_raw_node_features = static_cast<int>(first.raw_node_features.cols());
  for (int f : fs.node_features)
    if (f >= fs.num_raw_node_features)
      throw InvalidArgument("feature set '" + params.features + "' needs 52 Cornell node features",
                            dataset.source);
  if (fs.node_features.empty())
    for (int f = 0; f < fs.num_raw_node_features; ++f) fs.node_features.push_back(f);
  if (params.stack_boosted && (params.stack_boosted_real || params.stack_boosted_only)) {
    // The last K raw columns are the stacked log-probabilities: real-valued inputs (not binned),
    // and with stack_boosted_only the only binned ones.
    const int K = dataset.label_set.size();
    const int first_score = std::max(0, fs.num_raw_node_features - K);
    fs.node_features.resize(static_cast<std::size_t>(first_score));
    if (params.stack_boosted_only) {
      fs.node_features.clear();
      for (int k = 0; k < K; ++k) fs.node_features.push_back(first_score + k);
    }
    if (params.stack_boosted_real)
      for (int k = 0; k < K; ++k) fs.node_real_features.push_back(first_score + k);
  }
  fs.bins_per_feature = dataset.bins_per_feature;
  fs.node_given_binned = dataset.node_binned && !(params.rebin_nodes && have_raw);
  std::vector<SegmentScene> kept;
  for (int s : train) kept.push_back(drop_unlabelled(dataset.scenes[static_cast<std::size_t>(s)]));
  if (!fs.node_given_binned) {
    std::vector<Eigen::MatrixXd> cols;
    for (const auto& s : kept) {
      const Eigen::MatrixXd& raw =
          s.raw_node_features.cols() ? s.raw_node_features : s.node_features;
      Eigen::MatrixXd sel(raw.rows(), static_cast<Eigen::Index>(fs.node_features.size()));
      for (std::size_t c = 0; c < fs.node_features.size(); ++c)
        sel.col(static_cast<Eigen::Index>(c)) = raw.col(fs.node_features[c]);
      cols.push_back(std::move(sel));
    }
    std::vector<const Eigen::MatrixXd*> ptrs;
    for (const auto& c : cols) ptrs.push_back(&c);
    fs.node_binning = params.node_bins.empty() ? fit_binning(ptrs, dataset.bins_per_feature)
                                               : fit_binning(ptrs, params.node_bins);
  }
  fs.num_edge_columns = static_cast<int>(first.edge_features.cols());
  fs.num_assoc_edge_columns = default_assoc_edge_columns(dataset, params, fs.num_edge_columns);
  if (fs.num_assoc_edge_columns > fs.num_edge_columns)
    throw InvalidArgument("assoc_edge_columns " + std::to_string(fs.num_assoc_edge_columns) +
                          " exceeds the " + std::to_string(fs.num_edge_columns) +
                          " edge columns of the dataset");
  long nodes = 0, edges = 0;
  for (const auto& s : kept) {
    nodes += s.num_nodes();
    edges += s.num_edges();
  }
  const double edge_scale = params.edge_scale > 0.0 ? params.edge_scale
                            : edges > 0             ? static_cast<double>(nodes) / edges
                                                    : 1.0;
  return make_model(variant, params.label_space, dataset.label_set, fs, true, edge_scale);
}

Model train_on(const SegmentDataset& dataset, const std::vector<int>& train,
               const ExperimentParams& params, double C, TrainResult* record, const BcfwState* warm,
               BcfwState* state) {
  Model model = make_fold_model(dataset, train, params);
  std::vector<SegmentScene> kept;
  for (int s : train) kept.push_back(drop_unlabelled(dataset.scenes[static_cast<std::size_t>(s)]));
  std::vector<const SegmentScene*> ptrs;
  for (const auto& s : kept) ptrs.push_back(&s);
  const auto examples = make_examples(model, ptrs, params.train.loss);
  TrainParams tp = params.train;
  tp.C = C;
  if (params.init_from_node_only && !model.groups.empty()) {
    ExperimentParams np = params;
    np.variant = "node_only";
    np.init_from_node_only = false;
    const double nc =
        params.node_only_C > 0.0 ? params.node_only_C : select_C(dataset, train, np, nullptr);
    const Model node = train_on(dataset, train, np, nc);
    if (node.num_node_inputs() != model.num_node_inputs())
      throw InvalidArgument("node-only and context models differ in their node inputs");
    tp.prior = Eigen::VectorXd::Zero(model.num_weights());
    tp.prior.head(node.w.size()) = node.w;
    if (params.train.progress)
      std::fprintf(stderr, "context model starts from node_only at C %.4g\n", nc);
  }
  TrainResult r;
  if (params.trainer == "bcfw") {
    BcfwParams bp;
    bp.C = C;
    bp.passes = params.passes;
    bp.cache_size = params.cache_size;
    bp.exact_oracle = params.exact_oracle;
    bp.exact_time_limit = params.oracle_time_limit;
    bp.exact_max_nodes = params.oracle_max_nodes;
    bp.cache_passes = params.cache_passes;
    bp.gap_tolerance = tp.epsilon;
    bp.round_oracle = tp.round_oracle;
    bp.node_only_constraint = tp.node_only_constraint;
    bp.progress = tp.progress;
    bp.prior = tp.prior;
    bp.warm_start = warm;
    bp.final_state = state;
    r = train_bcfw(model, examples, bp);
  } else if (params.trainer == "ssvm") {
    r = train_ssvm(model, examples, tp);
  } else {
    throw InvalidArgument("unknown trainer '" + params.trainer + "' (expected ssvm or bcfw)");
  }
  if (record) *record = std::move(r);
  return model;
}

std::vector<int> predict_labels(const Model& model, const SegmentScene& scene,
                                const std::string& method, double mip_time_limit, double* ms,
                                bool* optimal) {
  const PreparedScene prepared = prepare_scene(model, scene);
  const Energy energy = build_energy(model, prepared);
  const auto start = std::chrono::steady_clock::now();
  std::vector<int> labels;
  bool opt = true;
  if (model.groups.empty() || energy.num_edges() == 0) {
    // Without edges every solver's optimum is the per-node argmax (exact).
    labels = solve_without_edges(energy, LabelConstraint::exactly_one).label;
  } else {
    if (method == "qpbo") {
      const Labeling lab = solve_qpbo(energy);
      labels = round_to_one_label(lab, energy);
      // An integral roof-dual solution with exactly one label per node is feasible for the
      // one-label problem and optimal for its relaxation, hence optimal.
      opt = true;
      for (Eigen::Index i = 0; i < lab.y.rows() && opt; ++i) {
        double sum = 0.0;
        for (Eigen::Index k = 0; k < lab.y.cols(); ++k) {
          if (lab.y(i, k) != 0.0 && lab.y(i, k) != 1.0) opt = false;
          sum += lab.y(i, k);
        }
        if (sum != 1.0) opt = false;
      }
    } else {
      Labeling lab;
      if (method == "mip") {
        MipParams mp;
        mp.constraint = LabelConstraint::exactly_one;
        mp.time_limit_seconds = mip_time_limit;
        lab = solve_mip(energy, mp);
      } else if (method == "exact") {
#ifdef SCENELAB_HAVE_EXACT
        ExactParams ep;
        ep.constraint = LabelConstraint::exactly_one;
        ep.time_limit_seconds = mip_time_limit;
        lab = solve_exact(energy, ep);
#else
        throw SolverError("the exact solver is not available in this build");
#endif
      } else {
        throw InvalidArgument("unknown inference method '" + method + "' (qpbo, mip, exact)");
      }
      labels = lab.label;
      opt = lab.stats.status == SolveStatus::optimal;
    }
  }
  if (ms)
    *ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (optimal) *optimal = opt;
  return labels;
}

Eigen::MatrixXd predict_multilabel(const Model& model, const SegmentScene& scene) {
  const PreparedScene prepared = prepare_scene(model, scene);
  const Energy energy = build_energy(model, prepared);
  if (model.groups.empty() || energy.num_edges() == 0)
    return solve_without_edges(energy, LabelConstraint::any).y;
  Eigen::MatrixXd y = solve_qpbo(energy).y;
  // A half-integral indicator is undecided by the relaxation; count it as not predicted.
  return (y.array() >= 0.75).cast<double>().matrix();
}

int default_assoc_edge_columns(const SegmentDataset& dataset, const ExperimentParams& params,
                               int edge_columns) {
  if (params.assoc_edge_columns >= 0) return params.assoc_edge_columns;
  return std::min(edge_columns, dataset.num_assoc_edge_features * params.assoc_columns_per_feature);
}

namespace {

using detail::run_jobs;

// Correct and total over the test scenes (nodes; attribute indicators for attribute models).
struct Counts {
  long correct = 0, total = 0;
};

Counts count_correct(const Model& model, const SegmentDataset& dataset,
                     const std::vector<int>& test, const ExperimentParams& params,
                     const std::string& method) {
  Counts c;
  for (int s : test) {
    const SegmentScene scene = drop_unlabelled(dataset.scenes[static_cast<std::size_t>(s)]);
    if (params.label_space == LabelSpace::attributes) {
      const Eigen::MatrixXd pred = predict_multilabel(model, scene);
      const Eigen::MatrixXd truth = target_matrix(model, scene);
      // Agreement over indicators for choosing C.
      c.correct += static_cast<long>(((pred.array() >= 0.5) == (truth.array() >= 0.5)).count());
      c.total += truth.size();
      continue;
    }
    const auto labels = predict_labels(model, scene, method, params.mip_time_limit_seconds);
    for (std::size_t i = 0; i < labels.size(); ++i) {
      c.correct += labels[i] == scene.labels[i];
      ++c.total;
    }
  }
  return c;
}

}  // namespace

std::vector<Fold> inner_splits(const std::vector<int>& train, int k, int repeats) {
  const int n = static_cast<int>(train.size());
  if (k < 2 || k > n)
    throw InvalidArgument("cannot make " + std::to_string(k) + " inner folds of " +
                          std::to_string(n) + " training scenes");
  if (repeats < 1)
    throw InvalidArgument("inner repeats must be at least 1, got " + std::to_string(repeats));
  std::vector<Fold> out;
  for (int r = 0; r < repeats; ++r) {
    std::vector<int> order = train;
    if (r > 0) {
      // Fisher-Yates with explicit modulo draws: std::shuffle and the standard distributions
      // may differ between library implementations, mt19937_64's sequence does not.
      std::mt19937_64 rng(static_cast<std::uint64_t>(r));
      for (int i = n - 1; i > 0; --i) {
        const auto j = static_cast<int>(rng() % static_cast<std::uint64_t>(i + 1));
        std::swap(order[static_cast<std::size_t>(i)], order[static_cast<std::size_t>(j)]);
      }
    }
    for (int f = 0; f < k; ++f) {
      Fold fold;
      for (int s = 0; s < n; ++s)
        (s >= f * n / k && s < (f + 1) * n / k ? fold.test : fold.train)
            .push_back(order[static_cast<std::size_t>(s)]);
      out.push_back(std::move(fold));
    }
  }
  return out;
}

Selection select_hyperparameters(const SegmentDataset& outer_dataset, const std::vector<int>& train,
                                 const ExperimentParams& params,
                                 const std::function<SegmentDataset(const Fold&)>& split_dataset) {
  std::vector<double> Cs = params.C > 0.0 ? std::vector<double>{params.C} : params.C_grid;
  if (Cs.empty()) throw InvalidArgument("empty C grid");
  // 0 stands for params.node_bins (no grid); a one-value grid is that binning without a choice.
  for (int b : params.node_bins_grid)
    if (b < 1) throw InvalidArgument("node bins must be positive, got " + std::to_string(b));
  const std::vector<int> bins =
      params.node_bins_grid.empty() ? std::vector<int>{0} : params.node_bins_grid;
  Selection out;
  out.C = Cs[0];
  if (bins[0] > 0) out.node_bins = {bins[0]};
  if (params.selection_score != "mean" && params.selection_score != "pooled")
    throw InvalidArgument("selection score must be mean or pooled, got '" + params.selection_score +
                          "'");
  const int k = std::min<int>(params.inner_folds, static_cast<int>(train.size()));
  const int G = static_cast<int>(Cs.size() * bins.size());
  if (G == 1 || k < 2) return out;
  const std::vector<Fold> splits = inner_splits(train, k, params.inner_repeats);
  const int S = static_cast<int>(splits.size());
  // Nested stacking: every split gets its own dataset, built from its training scenes only.
  std::vector<SegmentDataset> split_datasets;
  if (split_dataset)
    for (const Fold& split : splits) split_datasets.push_back(split_dataset(split));
  auto data_of = [&](int split) -> const SegmentDataset& {
    return split_dataset ? split_datasets[static_cast<std::size_t>(split)] : outer_dataset;
  };
  // Inner inference: the test-time solver's optimum (exact for mip and exact: both return the
  // one-label MAP), or QPBO-rounded when the test folds use QPBO.
  const std::string method = params.inference == "qpbo" ? "qpbo" : "exact";
  const int jobs = G * S;
  // The (candidate, inner split) trainings are independent: run them on params.train.threads
  // threads, each training single-threaded. Results are written by job index, so the choice
  // does not depend on the thread schedule.
  const int threads = std::max(1, std::min(params.train.threads, jobs));
  ExperimentParams inner = params;
  if (threads > 1) inner.train.threads = 1;
  if (params.inner_passes > 0) inner.passes = params.inner_passes;
  inner.node_bins_grid.clear();
  auto candidate = [&](int g) {
    Selection::Candidate c;
    c.node_bins = bins[static_cast<std::size_t>(g) / Cs.size()];
    c.C = Cs[static_cast<std::size_t>(g) % Cs.size()];
    return c;
  };
  const int B = static_cast<int>(bins.size());
  const bool with_average = params.average_candidate && Cs.size() > 1;
  const int A = with_average ? B : 0;  // average candidates g = G + b
  std::vector<Counts> counts(static_cast<std::size_t>((G + A) * S));
  std::vector<Eigen::VectorXd> weights(with_average ? static_cast<std::size_t>(jobs) : 0);
  std::vector<Model> first_models(with_average ? static_cast<std::size_t>(B * S) : 0);
  auto keep = [&](int g, int split, const Model& model) {
    if (!with_average) return;
    weights[static_cast<std::size_t>(g * S + split)] = model.w;
    if (g % static_cast<int>(Cs.size()) == 0)
      first_models[static_cast<std::size_t>(g / static_cast<int>(Cs.size()) * S + split)] = model;
  };
  if (params.warm_path && params.trainer == "bcfw") {
    // One job per (bins, split): the C grid in ascending order, each C warm-started from the
    // previous one's dual point.
    std::vector<int> ascending(Cs.size());
    std::iota(ascending.begin(), ascending.end(), 0);
    std::stable_sort(ascending.begin(), ascending.end(), [&](int a, int b) {
      return Cs[static_cast<std::size_t>(a)] < Cs[static_cast<std::size_t>(b)];
    });
    const int path_jobs = B * S;
    run_jobs(path_jobs, std::max(1, std::min(params.train.threads, path_jobs)), [&](int job) {
      const int b = job / S;
      const Fold& split = splits[static_cast<std::size_t>(job % S)];
      ExperimentParams p = inner;
      if (bins[static_cast<std::size_t>(b)] > 0) p.node_bins = {bins[static_cast<std::size_t>(b)]};
      BcfwState state;
      bool first = true;
      for (int ci : ascending) {
        const int g = b * static_cast<int>(Cs.size()) + ci;
        BcfwState next;
        ExperimentParams q = p;
        if (!first && params.path_passes > 0) q.passes = params.path_passes;
        const Model model =
            train_on(data_of(job % S), split.train, q, Cs[static_cast<std::size_t>(ci)], nullptr,
                     first ? nullptr : &state, &next);
        counts[static_cast<std::size_t>(g * S + job % S)] =
            count_correct(model, data_of(job % S), split.test, q, method);
        keep(g, job % S, model);
        state = std::move(next);
        first = false;
      }
    });
  } else
    run_jobs(jobs, threads, [&](int job) {
      const Selection::Candidate c = candidate(job / S);
      const Fold& split = splits[static_cast<std::size_t>(job % S)];
      ExperimentParams p = inner;
      if (c.node_bins > 0) p.node_bins = {c.node_bins};
      const Model model = train_on(data_of(job % S), split.train, p, c.C);
      counts[static_cast<std::size_t>(job)] =
          count_correct(model, data_of(job % S), split.test, p, method);
      keep(job / S, job % S, model);
    });
  if (with_average)
    // Per (bins, split): the mean of the grid's weights, scored on the same inner test scenes.
    run_jobs(B * S, threads, [&](int job) {
      const int b = job / S, split = job % S;
      Model model = first_models[static_cast<std::size_t>(job)];
      model.w.setZero();
      for (std::size_t c = 0; c < Cs.size(); ++c)
        model.w += weights[static_cast<std::size_t>(
            (b * static_cast<int>(Cs.size()) + static_cast<int>(c)) * S + split)];
      model.w /= static_cast<double>(Cs.size());
      ExperimentParams p = inner;
      if (bins[static_cast<std::size_t>(b)] > 0) p.node_bins = {bins[static_cast<std::size_t>(b)]};
      counts[static_cast<std::size_t>((G + b) * S + split)] = count_correct(
          model, data_of(split), splits[static_cast<std::size_t>(split)].test, p, method);
    });
  double best = -1.0;
  for (int g = 0; g < G + A; ++g) {
    double mean = 0.0;
    long correct = 0, total = 0;
    for (int f = 0; f < S; ++f) {
      const Counts& n = counts[static_cast<std::size_t>(g * S + f)];
      mean += n.total ? static_cast<double>(n.correct) / n.total : 0.0;
      correct += n.correct;
      total += n.total;
    }
    Selection::Candidate c = g < G ? candidate(g) : Selection::Candidate{};
    if (g >= G) {
      c.C = 0.0;  // the average of the grid's models
      c.node_bins = bins[static_cast<std::size_t>(g - G)];
    }
    c.accuracy = params.selection_score == "pooled"
                     ? (total ? static_cast<double>(correct) / total : 0.0)
                     : mean / S;
    out.candidates.push_back(c);
    if (params.train.progress)
      std::fprintf(stderr, "C %.4g node bins %d inner-CV %s accuracy %.4f\n", c.C, c.node_bins,
                   params.selection_score.c_str(), c.accuracy);
    if (c.accuracy > best + 1e-12) {
      best = c.accuracy;
      out.C = c.C;
      out.node_bins.clear();
      if (c.node_bins > 0) out.node_bins = {c.node_bins};
    }
  }
  return out;
}

double select_C(const SegmentDataset& dataset, const std::vector<int>& train,
                const ExperimentParams& params, std::vector<std::pair<double, double>>* scores) {
  if (params.C_grid.empty()) throw InvalidArgument("empty C grid");
  ExperimentParams p = params;
  p.C = 0.0;
  p.node_bins_grid.clear();
  p.average_candidate = false;
  const Selection sel = select_hyperparameters(dataset, train, p);
  if (scores)
    for (const auto& c : sel.candidates) scores->emplace_back(c.C, c.accuracy);
  return sel.C;
}

ExperimentReport run_experiment(const SegmentDataset& dataset, const ExperimentParams& params) {
  ExperimentReport report;
  report.variant = params.variant;
  report.features = params.features;
  report.inference_method = params.inference;
  const std::vector<Fold> folds = make_folds(dataset, params.folds);
  const int K = params.label_space == LabelSpace::classes
                    ? dataset.label_set.size()
                    : static_cast<int>(dataset.label_set.attribute_names.size());
  const bool max_class = params.variant == "max_class";
  if (!max_class) (void)parse_variant(params.variant);
  if (params.final_model != "selected" && params.final_model != "average")
    throw InvalidArgument("final model must be selected or average, got '" + params.final_model +
                          "'");
  if (params.final_model == "average" && params.C <= 0.0 && params.C_grid.empty())
    throw InvalidArgument("empty C grid");
  std::vector<Metrics> per_fold, per_fold_qpbo;
  std::vector<double> all_ms;
  const int nfolds = params.max_folds > 0
                         ? std::min<int>(params.max_folds, static_cast<int>(folds.size()))
                         : static_cast<int>(folds.size());
  // Folds are independent: with fold_threads > 1 they run concurrently (each fold's C selection
  // then single-threaded). GLPK is not re-entrant, so MIP test inference keeps folds serial.
  const int fold_threads =
      params.inference == "mip" ? 1 : std::max(1, std::min(params.fold_threads, nfolds));
  ExperimentParams fold_params = params;
  if (fold_threads > 1) fold_params.train.threads = 1;
  // Stacked context implies stacking for the MRF variants (eval/boosted_node_model.hpp).
  if (params.stack_context && params.node_model == "mrf") fold_params.stack_boosted = true;
  std::vector<FoldReport> reports(static_cast<std::size_t>(nfolds));
  check_boosted_options(params);
  const SegmentDataset& outer_dataset = dataset;
  const auto wall_start = std::chrono::steady_clock::now();
  auto run_fold = [&](int f) {
    const ExperimentParams& params = fold_params;
    const Fold& fold = folds[static_cast<std::size_t>(f)];
    FoldReport fr;
    fr.fold = f + 1;
    if (params.node_model == "gbt") {  // boosted trees alone (eval/boosted_node_model.hpp)
      fr = run_boosted_node_fold(outer_dataset, fold, params);
      fr.fold = f + 1;
      reports[static_cast<std::size_t>(f)] = std::move(fr);
      return;
    }
    std::vector<int> truth, pred, pred_qpbo;
    Eigen::MatrixXd mtruth(0, K), mpred(0, K);
    const auto start = std::chrono::steady_clock::now();
    // Stacking: this fold's scenes with the boosted trees' class log-probabilities appended to
    // their raw node features (out-of-fold on the training scenes); every step below uses it.
    SegmentDataset stacked;
    if (params.stack_boosted) stacked = stack_boosted_scores(outer_dataset, fold, params, &fr);
    // Stacked edge scores: the edge trees read the outer dataset's features (never stacked
    // node columns); their binned log-odds join the (object-)associative edge columns.
    if (params.stack_edge_boosted)
      stacked = stack_edge_scores(outer_dataset,
                                  params.stack_boosted ? std::move(stacked) : outer_dataset, fold,
                                  params, &fr);
    const bool any_stack = params.stack_boosted || params.stack_edge_boosted;
    const SegmentDataset& dataset = any_stack ? stacked : outer_dataset;
    // The MRF's parameters: with stacked edge scores the inserted columns are associative.
    const ExperimentParams mrf_params =
        params.stack_edge_boosted ? edge_stacked_params(outer_dataset, params) : params;
    Model model;
    int majority = 0;
    if (max_class) {
      std::vector<int> count(static_cast<std::size_t>(dataset.label_set.size()), 0);
      for (int s : fold.train)
        for (int l : dataset.scenes[static_cast<std::size_t>(s)].labels)
          if (l >= 0) ++count[static_cast<std::size_t>(l)];
      majority = static_cast<int>(std::max_element(count.begin(), count.end()) - count.begin());
    } else {
      // final_model "average": the grid's models averaged without inner CV; otherwise the inner
      // CV chooses C (0: the average of the grid's models, when params.average_candidate).
      const bool forced_average = params.final_model == "average" && params.C <= 0.0;
      Selection sel;
      if (!forced_average) {
        // Nested stacking: inside every inner split of the C selection the stacked columns are
        // recomputed from that split's training scenes alone (out of fold on them; the split's
        // test scenes scored by the trees of all its training scenes), at the depth and rounds
        // the outer fold's boosted selection chose.
        std::function<SegmentDataset(const Fold&)> nested;
        if (params.stack_boosted && !params.stack_edge_boosted) {
          const StackChoice choice{fr.boosted_depth, fr.boosted_rounds, fr.context_depth,
                                   fr.context_rounds};
          nested = [&outer_dataset, &params, choice](const Fold& split) {
            return stack_boosted_scores(outer_dataset, split, params, nullptr, &choice);
          };
        } else if (params.stack_edge_boosted) {
          // Both kinds of stacked columns recomputed from the split's training scenes alone, at
          // the outer fold's depth and rounds.
          const StackChoice choice{fr.boosted_depth, fr.boosted_rounds, fr.context_depth,
                                   fr.context_rounds};
          const EdgeStackChoice edge_choice{fr.edge_depth, fr.edge_rounds};
          nested = [&outer_dataset, &params, choice, edge_choice](const Fold& split) {
            return stack_edge_scores(
                outer_dataset,
                params.stack_boosted
                    ? stack_boosted_scores(outer_dataset, split, params, nullptr, &choice)
                    : outer_dataset,
                split, params, nullptr, &edge_choice);
          };
        }
        sel = select_hyperparameters(dataset, fold.train, mrf_params, nested);
        for (const auto& c : sel.candidates) {
          fr.c_scores.emplace_back(c.C, c.accuracy);
          fr.c_scores_bins.push_back(c.node_bins);
        }
      } else if (!params.node_bins_grid.empty()) {
        sel.node_bins = {params.node_bins_grid[0]};
      }
      fr.C = sel.C;
      ExperimentParams chosen = mrf_params;
      chosen.node_bins_grid.clear();
      if (!sel.node_bins.empty()) chosen.node_bins = sel.node_bins;
      fr.node_bins = chosen.node_bins;
      const auto fit_start = std::chrono::steady_clock::now();
      if (forced_average || sel.C == 0.0) {
        // The same layout and binning for every C, so the mean of the weights is one model.
        Eigen::VectorXd sum;
        fr.converged = true;
        for (double C : params.C_grid) {
          TrainResult rec;
          model = train_on(dataset, fold.train, chosen, C, &rec);
          sum = sum.size() ? Eigen::VectorXd(sum + model.w) : model.w;
          fr.iterations += static_cast<int>(rec.history.size());
          fr.converged = fr.converged && rec.converged;
        }
        model.w = sum / static_cast<double>(params.C_grid.size());
      } else {
        TrainResult rec;
        model = train_on(dataset, fold.train, chosen, fr.C, &rec);
        fr.iterations = static_cast<int>(rec.history.size());
        fr.converged = rec.converged;
      }
      fr.fit_seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - fit_start).count();
    }
    fr.train_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    for (int s : fold.test) {
      const SegmentScene scene = drop_unlabelled(dataset.scenes[static_cast<std::size_t>(s)]);
      ++fr.scenes;
      if (params.label_space == LabelSpace::attributes) {
        if (max_class) throw InvalidArgument("max_class has no attribute variant");
        const Eigen::MatrixXd t = target_matrix(model, scene);
        const Eigen::MatrixXd p = predict_multilabel(model, scene);
        Eigen::MatrixXd t2(mtruth.rows() + t.rows(), K), p2(mpred.rows() + p.rows(), K);
        t2 << mtruth, t;
        p2 << mpred, p;
        mtruth = t2;
        mpred = p2;
        continue;
      }
      truth.insert(truth.end(), scene.labels.begin(), scene.labels.end());
      if (max_class) {
        pred.insert(pred.end(), scene.labels.size(), majority);
        pred_qpbo.insert(pred_qpbo.end(), scene.labels.size(), majority);
        continue;
      }
      double ms = 0.0;
      bool opt = false;
      const auto p =
          predict_labels(model, scene, params.inference, params.mip_time_limit_seconds, &ms, &opt);
      pred.insert(pred.end(), p.begin(), p.end());
      fr.inference_ms.push_back(ms);
      fr.optimal += opt ? 1 : 0;
      if (params.inference == "qpbo" || model.groups.empty()) {
        pred_qpbo.insert(pred_qpbo.end(), p.begin(), p.end());
      } else {
        const auto q = predict_labels(model, scene, "qpbo", params.mip_time_limit_seconds);
        pred_qpbo.insert(pred_qpbo.end(), q.begin(), q.end());
      }
    }
    if (params.label_space == LabelSpace::attributes) {
      fr.metrics = compute_multilabel_metrics(mtruth, mpred);
      fr.metrics_qpbo = fr.metrics;
    } else {
      fr.metrics = compute_metrics(truth, pred, K);
      fr.metrics_qpbo = compute_metrics(truth, pred_qpbo, K);
    }
    if (params.train.progress)
      std::fprintf(stderr, "fold %d: C %.4g, %d iterations, train %.1fs, micro %.2f (qpbo %.2f)\n",
                   fr.fold, fr.C, fr.iterations, fr.train_seconds, fr.metrics.micro_precision,
                   fr.metrics_qpbo.micro_precision);
    reports[static_cast<std::size_t>(f)] = std::move(fr);
  };
  run_jobs(nfolds, fold_threads, run_fold);
  report.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  for (FoldReport& fr : reports) {
    report.train_seconds += fr.train_seconds;
    if (!max_class && fr.optimal < fr.scenes && params.label_space == LabelSpace::classes)
      report.all_optimal = false;
    all_ms.insert(all_ms.end(), fr.inference_ms.begin(), fr.inference_ms.end());
    per_fold.push_back(fr.metrics);
    per_fold_qpbo.push_back(fr.metrics_qpbo);
    report.folds.push_back(std::move(fr));
  }
  report.metrics = average_over_folds(per_fold);
  report.metrics_qpbo = average_over_folds(per_fold_qpbo);
  if (!all_ms.empty()) {
    std::sort(all_ms.begin(), all_ms.end());
    report.median_ms = all_ms[all_ms.size() / 2];
    report.max_ms = all_ms.back();
  }
  return report;
}

}  // namespace scenelab
