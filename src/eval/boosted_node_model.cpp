// The compiled part of eval/boosted_node_model.hpp: node rows, the inner cross-validation of
// the boosted trees over the training scenes (out-of-fold log-probabilities as a by-product),
// the node-only fold and the stacked dataset of one outer fold.
#include "scenelab/eval/boosted_node_model.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <string>
#include <thread>

#include "run_jobs.hpp"
#include "scenelab/core/error.hpp"

namespace scenelab {
namespace {

using detail::run_jobs;

// The matrix holding a scene's raw node values (see make_fold_model).
const Eigen::MatrixXd& raw_of(const SegmentDataset& dataset, const SegmentScene& scene) {
  if (scene.raw_node_features.cols() > 0) return scene.raw_node_features;
  if (dataset.node_binned)
    throw InvalidArgument("boosted trees need raw node features; the scenes hold binned ones only",
                          scene.name);
  return scene.node_features;
}

std::vector<int> selected_columns(const ExperimentParams& params, int available) {
  std::vector<int> cols;
  if (params.features == "all") {
    for (int c = 0; c < available; ++c) cols.push_back(c);
  } else {
    cols = cornell_feature_subset(params.features);
  }
  for (int c : cols)
    if (c >= available)
      throw InvalidArgument("feature set '" + params.features + "' needs column " +
                            std::to_string(c) + " of " + std::to_string(available));
  return cols;
}

BoostedTreesParams tree_params(const ExperimentParams& params, int max_depth, int rounds) {
  BoostedTreesParams p = params.boosted.trees;
  p.max_depth = max_depth;
  p.rounds = rounds;
  return p;
}

}  // namespace

NodeRows node_rows(const SegmentDataset& dataset, const std::vector<int>& scenes,
                   const ExperimentParams& params, bool labelled_only) {
  NodeRows out;
  if (scenes.empty()) throw InvalidArgument("no scenes for the boosted trees");
  const Eigen::MatrixXd& first =
      raw_of(dataset, dataset.scenes[static_cast<std::size_t>(scenes[0])]);
  const std::vector<int> cols = selected_columns(params, static_cast<int>(first.cols()));
  long rows = 0;
  for (int s : scenes) {
    const SegmentScene& scene = dataset.scenes[static_cast<std::size_t>(s)];
    for (int l : scene.labels) rows += (!labelled_only || l >= 0) ? 1 : 0;
  }
  out.x.resize(rows, static_cast<Eigen::Index>(cols.size()));
  Eigen::Index r = 0;
  for (int s : scenes) {
    const SegmentScene& scene = dataset.scenes[static_cast<std::size_t>(s)];
    const Eigen::MatrixXd& raw = raw_of(dataset, scene);
    if (raw.cols() != first.cols() || raw.rows() != scene.num_nodes())
      throw InvalidArgument("scene has " + std::to_string(raw.rows()) + " x " +
                                std::to_string(raw.cols()) + " raw node features, expected " +
                                std::to_string(scene.num_nodes()) + " x " +
                                std::to_string(first.cols()),
                            scene.name);
    out.scene_start.push_back(static_cast<int>(r));
    for (int i = 0; i < scene.num_nodes(); ++i) {
      const int l = scene.labels[static_cast<std::size_t>(i)];
      if (labelled_only && l < 0) continue;
      for (std::size_t c = 0; c < cols.size(); ++c)
        out.x(r, static_cast<Eigen::Index>(c)) = raw(i, cols[c]);
      out.labels.push_back(l);
      ++r;
    }
  }
  out.scene_start.push_back(static_cast<int>(r));
  return out;
}

void check_boosted_options(const ExperimentParams& params) {
  if (params.node_model != "mrf" && params.node_model != "gbt")
    throw InvalidArgument("node model must be mrf or gbt, got '" + params.node_model + "'");
  if ((params.stack_boosted_real || params.stack_boosted_only) && !params.stack_boosted)
    throw InvalidArgument("stack_boosted_real and stack_boosted_only need stack_boosted");
  const bool used = params.node_model == "gbt" || params.stack_boosted;
  if (!used) return;
  if (params.label_space != LabelSpace::classes)
    throw InvalidArgument("the boosted-tree node model labels classes, not attributes");
  if (params.node_model == "gbt" && params.variant != "node_only")
    throw InvalidArgument("node model gbt is a node_only model (got variant '" + params.variant +
                          "'); stack it into a context model with stack_boosted");
  if (params.node_model == "gbt" && params.stack_boosted)
    throw InvalidArgument("node model gbt and stack_boosted exclude each other");
  if (params.stack_boosted && params.variant == "max_class")
    throw InvalidArgument("max_class has no node features to stack");
  if (params.stack_boosted && !params.rebin_nodes)
    throw InvalidArgument("stacked scores are binned per fold: given binning cannot be used");
  if (params.stack_boosted && params.features != "all")
    throw InvalidArgument("stacking extends all node features (features 'all'), got '" +
                          params.features + "'");
  const BoostedNodeParams& b = params.boosted;
  if (b.depth_grid.empty() || b.rounds_grid.empty())
    throw InvalidArgument("boosted trees: empty depth or rounds grid");
  for (int d : b.depth_grid) check_boosted_trees_params(tree_params(params, d, 1));
  for (int t : b.rounds_grid)
    if (t < 1)
      throw InvalidArgument("boosted trees: rounds must be positive, got " + std::to_string(t));
  if (b.inner_folds < 2)
    throw InvalidArgument("boosted trees: inner folds must be at least 2, got " +
                          std::to_string(b.inner_folds));
  check_boosted_trees_params(params.boosted.trees);
}

BoostedTrees fit_boosted_node_model(const SegmentDataset& dataset, const std::vector<int>& train,
                                    const ExperimentParams& params, int max_depth, int rounds) {
  const NodeRows rows = node_rows(dataset, train, params, true);
  return fit_boosted_trees(rows.x, rows.labels, dataset.label_set.size(),
                           tree_params(params, max_depth, rounds));
}

BoostedSelection select_boosted_trees(const SegmentDataset& dataset, const std::vector<int>& train,
                                      const ExperimentParams& params) {
  check_boosted_options(params);
  const BoostedNodeParams& b = params.boosted;
  const int n = static_cast<int>(train.size());
  const int k = std::min(b.inner_folds, n);
  if (k < 2) throw InvalidArgument("boosted trees: inner cross-validation needs 2 training scenes");
  const int K = dataset.label_set.size();
  std::vector<int> rounds = b.rounds_grid;
  std::sort(rounds.begin(), rounds.end());
  rounds.erase(std::unique(rounds.begin(), rounds.end()), rounds.end());
  const int D = static_cast<int>(b.depth_grid.size()), R = static_cast<int>(rounds.size());
  // Every scene's rows (all nodes, labelled or not) and, per (depth, inner fold), the inner
  // model's log-probabilities at every staged round count for the held-out scenes.
  std::vector<NodeRows> scene_rows;
  for (int s : train) scene_rows.push_back(node_rows(dataset, {s}, params, false));
  // oof[(d * R + r) * n + scene]
  std::vector<Eigen::MatrixXd> oof(static_cast<std::size_t>(D * R * n));
  const int threads = std::max(1, params.train.threads);
  run_jobs(D * k, threads, [&](int job) {
    const int d = job / k, f = job % k;
    std::vector<int> inner_train, held;
    for (int s = 0; s < n; ++s)
      (s >= f * n / k && s < (f + 1) * n / k ? held : inner_train).push_back(s);
    std::vector<int> scenes;
    for (int s : inner_train) scenes.push_back(train[static_cast<std::size_t>(s)]);
    const BoostedTrees model = fit_boosted_node_model(
        dataset, scenes, params, b.depth_grid[static_cast<std::size_t>(d)], rounds.back());
    for (int s : held)
      for (int r = 0; r < R; ++r)
        oof[static_cast<std::size_t>((d * R + r) * n + s)] = model.predict_log_proba(
            scene_rows[static_cast<std::size_t>(s)].x, rounds[static_cast<std::size_t>(r)]);
  });
  BoostedSelection out;
  double best = -1.0;
  int best_g = 0;
  for (int d = 0; d < D; ++d)
    for (int r = 0; r < R; ++r) {
      long correct = 0, total = 0;
      for (int s = 0; s < n; ++s) {
        const Eigen::MatrixXd& lp = oof[static_cast<std::size_t>((d * R + r) * n + s)];
        const std::vector<int>& labels = scene_rows[static_cast<std::size_t>(s)].labels;
        for (Eigen::Index i = 0; i < lp.rows(); ++i) {
          if (labels[static_cast<std::size_t>(i)] < 0) continue;
          Eigen::Index arg = 0;
          lp.row(i).maxCoeff(&arg);
          correct += arg == labels[static_cast<std::size_t>(i)];
          ++total;
        }
      }
      BoostedSelection::Candidate c;
      c.max_depth = b.depth_grid[static_cast<std::size_t>(d)];
      c.rounds = rounds[static_cast<std::size_t>(r)];
      c.accuracy = total ? static_cast<double>(correct) / static_cast<double>(total) : 0.0;
      out.candidates.push_back(c);
      if (params.train.progress)
        std::fprintf(stderr, "boosted trees depth %d rounds %d inner-CV accuracy %.4f\n",
                     c.max_depth, c.rounds, c.accuracy);
      if (c.accuracy > best + 1e-12) {
        best = c.accuracy;
        best_g = d * R + r;
      }
    }
  out.max_depth = out.candidates[static_cast<std::size_t>(best_g)].max_depth;
  out.rounds = out.candidates[static_cast<std::size_t>(best_g)].rounds;
  for (int s = 0; s < n; ++s) {
    Eigen::MatrixXd lp = std::move(oof[static_cast<std::size_t>(best_g * n + s)]);
    if (lp.cols() != K) throw InvalidArgument("boosted trees: inner model has the wrong classes");
    out.out_of_fold_log_proba.push_back(std::move(lp));
  }
  return out;
}

namespace {

void record(const BoostedSelection& sel, FoldReport* report) {
  if (!report) return;
  report->boosted_depth = sel.max_depth;
  report->boosted_rounds = sel.rounds;
  report->boosted_scores.clear();
  for (const auto& c : sel.candidates)
    report->boosted_scores.push_back(
        {static_cast<double>(c.max_depth), static_cast<double>(c.rounds), c.accuracy});
}

// Appends the K columns `scores` (one row per node) to the matrix holding the scene's raw
// node values.
void append_scores(const SegmentDataset& dataset, SegmentScene& scene,
                   const Eigen::MatrixXd& log_proba, bool clamp) {
  const Eigen::MatrixXd scores =
      clamp ? Eigen::MatrixXd(log_proba.array().max(std::log(1e-6))) : log_proba;
  if (scene.raw_node_features.cols() == 0 && dataset.node_binned)
    throw InvalidArgument("no raw node features to extend", scene.name);
  Eigen::MatrixXd& raw =
      scene.raw_node_features.cols() > 0 ? scene.raw_node_features : scene.node_features;
  if (scores.rows() != raw.rows())
    throw InvalidArgument("boosted scores have " + std::to_string(scores.rows()) + " rows for " +
                              std::to_string(raw.rows()) + " nodes",
                          scene.name);
  Eigen::MatrixXd extended(raw.rows(), raw.cols() + scores.cols());
  extended << raw, scores;
  raw = std::move(extended);
}

}  // namespace

SegmentDataset stack_boosted_scores(const SegmentDataset& dataset, const Fold& fold,
                                    const ExperimentParams& params, FoldReport* report) {
  const BoostedSelection sel = select_boosted_trees(dataset, fold.train, params);
  record(sel, report);
  const BoostedTrees model =
      fit_boosted_node_model(dataset, fold.train, params, sel.max_depth, sel.rounds);
  SegmentDataset out = dataset;
  for (std::size_t t = 0; t < fold.train.size(); ++t)
    append_scores(dataset, out.scenes[static_cast<std::size_t>(fold.train[t])],
                  sel.out_of_fold_log_proba[t], params.stack_boosted_real);
  for (int s : fold.test) {
    const NodeRows rows = node_rows(dataset, {s}, params, false);
    append_scores(dataset, out.scenes[static_cast<std::size_t>(s)], model.predict_log_proba(rows.x),
                  params.stack_boosted_real);
  }
  // Scenes in neither part get the prior scores (zero rounds) so every scene has the same
  // columns; no fold of the experiments leaves a scene out.
  std::vector<bool> done(dataset.scenes.size(), false);
  for (int s : fold.train) done[static_cast<std::size_t>(s)] = true;
  for (int s : fold.test) done[static_cast<std::size_t>(s)] = true;
  for (std::size_t s = 0; s < dataset.scenes.size(); ++s)
    if (!done[s]) {
      const NodeRows rows = node_rows(dataset, {static_cast<int>(s)}, params, false);
      append_scores(dataset, out.scenes[s], model.predict_log_proba(rows.x, 0),
                    params.stack_boosted_real);
    }
  const int K = dataset.label_set.size();
  for (int k = 0; k < K; ++k)
    out.node_feature_names.push_back("boosted_log_p_" +
                                     (k < static_cast<int>(dataset.label_set.names.size())
                                          ? dataset.label_set.names[static_cast<std::size_t>(k)]
                                          : std::to_string(k)));
  return out;
}

FoldReport run_boosted_node_fold(const SegmentDataset& dataset, const Fold& fold,
                                 const ExperimentParams& params) {
  FoldReport fr;
  const auto start = std::chrono::steady_clock::now();
  const BoostedSelection sel = select_boosted_trees(dataset, fold.train, params);
  record(sel, &fr);
  const auto fit_start = std::chrono::steady_clock::now();
  const BoostedTrees model =
      fit_boosted_node_model(dataset, fold.train, params, sel.max_depth, sel.rounds);
  const auto end = std::chrono::steady_clock::now();
  fr.fit_seconds = std::chrono::duration<double>(end - fit_start).count();
  fr.train_seconds = std::chrono::duration<double>(end - start).count();
  fr.iterations = sel.rounds;
  fr.converged = true;
  std::vector<int> truth, pred;
  for (int s : fold.test) {
    const NodeRows rows = node_rows(dataset, {s}, params, true);
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<int> p = model.predict(rows.x);
    fr.inference_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    truth.insert(truth.end(), rows.labels.begin(), rows.labels.end());
    pred.insert(pred.end(), p.begin(), p.end());
    ++fr.scenes;
    ++fr.optimal;  // the per-node argmax is the exact optimum without edges
  }
  fr.metrics = compute_metrics(truth, pred, dataset.label_set.size());
  fr.metrics_qpbo = fr.metrics;
  if (params.train.progress)
    std::fprintf(stderr, "boosted trees fold: depth %d, %d rounds, train %.1fs, micro %.2f\n",
                 sel.max_depth, sel.rounds, fr.train_seconds, fr.metrics.micro_precision);
  return fr;
}

}  // namespace scenelab
