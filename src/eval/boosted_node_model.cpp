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
#include "tree_inputs.hpp"

namespace scenelab {
namespace {

using detail::run_jobs;

const Eigen::MatrixXd& raw_of(const SegmentDataset& dataset, const SegmentScene& scene) {
  return detail::raw_node_values(dataset, scene, "boosted trees");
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
  return detail::shaped(params.boosted.trees, max_depth, rounds);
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
  if (params.stack_test_scores != "refit" && params.stack_test_scores != "committee")
    throw InvalidArgument("stack test scores must be refit or committee, got '" +
                          params.stack_test_scores + "'");
  // Stacked context on an MRF variant implies stacking.
  const bool stacking =
      params.stack_boosted || (params.stack_context && params.node_model == "mrf");
  if ((params.stack_boosted_real || params.stack_boosted_only) && !stacking)
    throw InvalidArgument("stack_boosted_real and stack_boosted_only need stack_boosted");
  // Committee test scores replace the refitted trees wherever stacked scores are computed.
  if (params.stack_test_scores == "committee" && !stacking && !params.stack_context)
    throw InvalidArgument(
        "stack test scores 'committee' needs stacked scores (stack_boosted or stack_context)");
  if (params.context_vertical_feature < -1 ||
      (params.context_vertical_feature >= 0 && !params.stack_context))
    throw InvalidArgument("context vertical feature must be -1 or, with stack_context, >= 0; got " +
                          std::to_string(params.context_vertical_feature));
  if (params.stack_edge_block != "associative" && params.stack_edge_block != "non_associative")
    throw InvalidArgument("stack edge block must be associative or non_associative, got '" +
                          params.stack_edge_block + "'");
  if (params.stack_edge_block != "associative" && !params.stack_edge_boosted)
    throw InvalidArgument("stack edge block '" + params.stack_edge_block +
                          "' needs stack_edge_boosted");
  if (params.stack_edge_boosted) {
    // Stacked edge scores: extra edge columns of an MRF with edge terms over the classes.
    if (params.node_model != "mrf")
      throw InvalidArgument("stack_edge_boosted stacks edge scores into an MRF (node model mrf)");
    if (params.variant != "assoc" && params.variant != "nonassoc" && params.variant != "parsimon")
      throw InvalidArgument(
          "stack_edge_boosted needs a variant with edge terms (assoc, nonassoc "
          "or parsimon), got '" +
          params.variant + "'");
    if (params.stack_edge_block == "non_associative" && params.variant != "parsimon")
      throw InvalidArgument(
          "stack edge block 'non_associative' needs variant parsimon (the only one with two edge "
          "groups), got '" +
          params.variant + "'");
    if (params.features != "all")
      throw InvalidArgument(
          "stack_edge_boosted feeds all raw node features to the edge trees (features 'all'), "
          "got '" +
          params.features + "'");
    if (params.stack_test_scores != "refit")
      throw InvalidArgument(
          "stack_edge_boosted scores the test edges by refitted trees: stack test scores must be "
          "refit, got '" +
          params.stack_test_scores + "'");
    if (params.label_space != LabelSpace::classes)
      throw InvalidArgument(
          "stack_edge_boosted: the edge trees' target needs classes, not attributes");
    const BoostedNodeParams& e = params.edge_boosted;
    if (e.depth_grid.empty() || e.rounds_grid.empty())
      throw InvalidArgument("edge trees: empty depth or rounds grid");
    for (int d : e.depth_grid) {
      BoostedTreesParams t = e.trees;
      t.max_depth = d;
      t.rounds = 1;
      check_boosted_trees_params(t);
    }
    for (int t : e.rounds_grid)
      if (t < 1)
        throw InvalidArgument("edge trees: rounds must be positive, got " + std::to_string(t));
    if (e.inner_folds < 2)
      throw InvalidArgument("edge trees: inner folds must be at least 2, got " +
                            std::to_string(e.inner_folds));
    check_boosted_trees_params(e.trees);
  }
  const bool used = params.node_model == "gbt" || stacking;
  if (!used) return;
  if (params.label_space != LabelSpace::classes)
    throw InvalidArgument("the boosted-tree node model labels classes, not attributes");
  if (params.node_model == "gbt" && params.variant != "node_only")
    throw InvalidArgument("node model gbt is a node_only model (got variant '" + params.variant +
                          "'); stack it into a context model with stack_boosted");
  if (params.node_model == "gbt" && params.stack_boosted)
    throw InvalidArgument("node model gbt and stack_boosted exclude each other");
  if (stacking && params.init_from_node_only && params.node_only_C <= 0.0)
    throw InvalidArgument(
        "init_from_node_only with stacking needs node_only_C: its own C selection would see "
        "stacked columns that are not nested per inner split");
  if (stacking && params.variant == "max_class")
    throw InvalidArgument("max_class has no node features to stack");
  if (stacking && !params.rebin_nodes)
    throw InvalidArgument("stacked scores are binned per fold: given binning cannot be used");
  if (stacking && params.features != "all")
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

namespace {

// Per scene: every node's inputs (rows) and labels (-1: not in the classes).
struct SceneRows {
  std::vector<Eigen::MatrixXd> x;
  std::vector<std::vector<int>> labels;
};

SceneRows scene_rows_of(const SegmentDataset& dataset, const std::vector<int>& scenes,
                        const ExperimentParams& params) {
  SceneRows out;
  for (int s : scenes) {
    NodeRows r = node_rows(dataset, {s}, params, false);
    out.x.push_back(std::move(r.x));
    out.labels.push_back(std::move(r.labels));
  }
  return out;
}

// The trees fitted on the labelled rows of the scenes `which` (indices into rows), in order.
BoostedTrees fit_on_rows(const SceneRows& rows, const std::vector<int>& which, int K,
                         const ExperimentParams& params, int max_depth, int rounds) {
  long n = 0;
  for (int s : which)
    for (int l : rows.labels[static_cast<std::size_t>(s)]) n += l >= 0;
  const Eigen::Index cols = rows.x[static_cast<std::size_t>(which.at(0))].cols();
  Eigen::MatrixXd x(n, cols);
  std::vector<int> labels;
  Eigen::Index r = 0;
  for (int s : which) {
    const Eigen::MatrixXd& xs = rows.x[static_cast<std::size_t>(s)];
    const std::vector<int>& ls = rows.labels[static_cast<std::size_t>(s)];
    for (Eigen::Index i = 0; i < xs.rows(); ++i) {
      if (ls[static_cast<std::size_t>(i)] < 0) continue;
      x.row(r++) = xs.row(i);
      labels.push_back(ls[static_cast<std::size_t>(i)]);
    }
  }
  return fit_boosted_trees(x, labels, K, tree_params(params, max_depth, rounds));
}

// The inner K-fold selection over depth_grid x rounds_grid on the scenes of `rows`. `members`
// (optional) receives the inner models at the chosen depth, in inner-fold order: the ones whose
// staged predictions at the chosen rounds are the out-of-fold scores.
BoostedSelection select_on_rows(const SceneRows& rows, int K, const ExperimentParams& params,
                                const std::vector<int>& depth_grid, std::vector<int> rounds,
                                const char* level, std::vector<BoostedTrees>* members = nullptr) {
  const int n = static_cast<int>(rows.x.size());
  const int k = std::min(params.boosted.inner_folds, n);
  if (k < 2) throw InvalidArgument("boosted trees: inner cross-validation needs 2 training scenes");
  std::sort(rounds.begin(), rounds.end());
  rounds.erase(std::unique(rounds.begin(), rounds.end()), rounds.end());
  const int D = static_cast<int>(depth_grid.size()), R = static_cast<int>(rounds.size());
  // Per (depth, inner fold) the inner model's log-probabilities at every staged round count for
  // the held-out scenes: oof[(d * R + r) * n + scene].
  std::vector<Eigen::MatrixXd> oof(static_cast<std::size_t>(D * R * n));
  std::vector<BoostedTrees> models(members ? static_cast<std::size_t>(D * k) : 0);
  const int threads = std::max(1, params.train.threads);
  run_jobs(D * k, threads, [&](int job) {
    const int d = job / k, f = job % k;
    std::vector<int> inner_train, held;
    for (int s = 0; s < n; ++s)
      (s >= f * n / k && s < (f + 1) * n / k ? held : inner_train).push_back(s);
    BoostedTrees model = fit_on_rows(rows, inner_train, K, params,
                                     depth_grid[static_cast<std::size_t>(d)], rounds.back());
    for (int s : held)
      for (int r = 0; r < R; ++r)
        oof[static_cast<std::size_t>((d * R + r) * n + s)] = model.predict_log_proba(
            rows.x[static_cast<std::size_t>(s)], rounds[static_cast<std::size_t>(r)]);
    if (members) models[static_cast<std::size_t>(job)] = std::move(model);
  });
  BoostedSelection out;
  double best = -1.0;
  int best_g = 0;
  for (int d = 0; d < D; ++d)
    for (int r = 0; r < R; ++r) {
      long correct = 0, total = 0;
      for (int s = 0; s < n; ++s) {
        const Eigen::MatrixXd& lp = oof[static_cast<std::size_t>((d * R + r) * n + s)];
        const std::vector<int>& labels = rows.labels[static_cast<std::size_t>(s)];
        for (Eigen::Index i = 0; i < lp.rows(); ++i) {
          if (labels[static_cast<std::size_t>(i)] < 0) continue;
          Eigen::Index arg = 0;
          lp.row(i).maxCoeff(&arg);
          correct += arg == labels[static_cast<std::size_t>(i)];
          ++total;
        }
      }
      BoostedSelection::Candidate c;
      c.max_depth = depth_grid[static_cast<std::size_t>(d)];
      c.rounds = rounds[static_cast<std::size_t>(r)];
      c.accuracy = total ? static_cast<double>(correct) / static_cast<double>(total) : 0.0;
      out.candidates.push_back(c);
      if (params.train.progress && D * R > 1)
        std::fprintf(stderr, "boosted trees (%s) depth %d rounds %d inner-CV accuracy %.4f\n",
                     level, c.max_depth, c.rounds, c.accuracy);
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
  if (members) {
    const int d = best_g / R;
    members->clear();
    for (int f = 0; f < k; ++f)
      members->push_back(std::move(models[static_cast<std::size_t>(d * k + f)]));
  }
  return out;
}

}  // namespace

BoostedSelection select_boosted_trees(const SegmentDataset& dataset, const std::vector<int>& train,
                                      const ExperimentParams& params) {
  check_boosted_options(params);
  if (train.size() < 2)
    throw InvalidArgument("boosted trees: inner cross-validation needs 2 training scenes");
  return select_on_rows(scene_rows_of(dataset, train, params), dataset.label_set.size(), params,
                        params.boosted.depth_grid, params.boosted.rounds_grid, "level 1");
}

Eigen::MatrixXd committee_log_proba(const std::vector<BoostedTrees>& models,
                                    const Eigen::MatrixXd& x, int rounds) {
  if (models.empty()) throw InvalidArgument("committee of boosted trees without members");
  for (std::size_t m = 1; m < models.size(); ++m)
    if (models[m].num_classes() != models[0].num_classes())
      throw InvalidArgument("committee of boosted trees: member " + std::to_string(m) + " has " +
                            std::to_string(models[m].num_classes()) + " classes, member 0 has " +
                            std::to_string(models[0].num_classes()));
  std::vector<Eigen::MatrixXd> lp;
  for (const BoostedTrees& m : models) lp.push_back(m.predict_log_proba(x, rounds));
  // log mean_m p_m = max_m l_m + log(mean_m exp(l_m - max_m l_m)), per entry.
  Eigen::MatrixXd mx = lp[0];
  for (std::size_t m = 1; m < lp.size(); ++m) mx = mx.cwiseMax(lp[m]);
  Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(x.rows(), mx.cols());
  for (const Eigen::MatrixXd& l : lp) sum.array() += (l - mx).array().exp();
  return mx.array() + (sum.array() / static_cast<double>(lp.size())).log();
}

Eigen::MatrixXd context_features(const SegmentScene& scene, const Eigen::MatrixXd& x,
                                 const Eigen::MatrixXd& level1_log_proba, int vertical_feature,
                                 int bins) {
  const int N = scene.num_nodes();
  const auto K = level1_log_proba.cols();
  if (x.rows() != N || level1_log_proba.rows() != N)
    throw InvalidArgument("context features: " + std::to_string(x.rows()) + " feature rows and " +
                              std::to_string(level1_log_proba.rows()) + " score rows for " +
                              std::to_string(N) + " nodes",
                          scene.name);
  const bool vertical = vertical_feature >= 0;
  if (vertical && (bins < 1 || scene.edge_features.rows() != scene.num_edges() ||
                   vertical_feature >= scene.edge_features.cols() / bins))
    throw InvalidArgument("context features: vertical edge feature " +
                              std::to_string(vertical_feature) + " (x " + std::to_string(bins) +
                              " bins) is not among the scene's " +
                              std::to_string(scene.edge_features.cols()) + " edge columns",
                          scene.name);
  // Per node its neighbours and, with the vertical split, where each one lies: +1 above,
  // -1 below, 0 same height. An edge (i, j) listed in the scene decides for i; the reverse
  // direction only when (i, j) itself is absent.
  std::vector<std::vector<std::pair<int, int>>> nb(static_cast<std::size_t>(N));
  std::vector<std::vector<bool>> direct(static_cast<std::size_t>(N));
  auto side = [&](int e, bool reverse) {
    if (!vertical) return 0;
    int count = 0;
    for (int b = 0; b < bins; ++b)
      count += scene.edge_features(e, vertical_feature * bins + b) > 0.5 ? 1 : 0;
    if (reverse) count = bins - count;
    return 2 * count > bins ? 1 : (2 * count < bins ? -1 : 0);
  };
  auto add = [&](int i, int j, int where, bool is_direct) {
    auto& list = nb[static_cast<std::size_t>(i)];
    auto& dir = direct[static_cast<std::size_t>(i)];
    for (std::size_t t = 0; t < list.size(); ++t)
      if (list[t].first == j) {
        if (is_direct && !dir[t]) {
          list[t].second = where;
          dir[t] = true;
        }
        return;
      }
    list.emplace_back(j, where);
    dir.push_back(is_direct);
  };
  for (int e = 0; e < scene.num_edges(); ++e) {
    const Edge& edge = scene.edges[static_cast<std::size_t>(e)];
    if (edge.i == edge.j) continue;
    add(edge.i, edge.j, side(e, false), true);
    add(edge.j, edge.i, side(e, true), false);
  }
  const Eigen::MatrixXd p = level1_log_proba.array().exp();
  const int groups = vertical ? 3 : 1;  // all neighbours, above, below
  const Eigen::Index F = x.cols(), agg = 2 * K + 1;
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(N, F + K + groups * agg);
  out.leftCols(F) = x;
  out.middleCols(F, K) = level1_log_proba;
  for (int i = 0; i < N; ++i) {
    for (int g = 0; g < groups; ++g) {
      const Eigen::Index base = F + K + g * agg;
      Eigen::RowVectorXd sum = Eigen::RowVectorXd::Zero(K), mx = Eigen::RowVectorXd::Zero(K);
      int count = 0;
      for (const auto& [j, where] : nb[static_cast<std::size_t>(i)]) {
        if (g == 1 && where != 1) continue;
        if (g == 2 && where != -1) continue;
        sum += p.row(j);
        mx = mx.cwiseMax(p.row(j));
        ++count;
      }
      if (count > 0) out.block(i, base, 1, K) = sum / count;
      out.block(i, base + K, 1, K) = mx;
      out(i, base + 2 * K) = count;
    }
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

StackedScores stacked_scores(const SegmentDataset& dataset, const std::vector<int>& train,
                             const std::vector<int>& test, const ExperimentParams& params,
                             const StackChoice* fixed) {
  check_boosted_options(params);
  if (train.size() < 2)
    throw InvalidArgument("boosted trees: inner cross-validation needs 2 training scenes");
  // The vertical split reads binned edge indicators: check it before any fit, not minutes in.
  if (params.stack_context && params.context_vertical_feature >= 0) {
    const int vf = params.context_vertical_feature, bins = dataset.bins_per_feature;
    if (!dataset.edge_binned)
      throw InvalidArgument("context vertical feature " + std::to_string(vf) +
                                " needs binned edge features (Cornell scene files)",
                            dataset.source);
    for (int s : train) {
      const SegmentScene& scene = dataset.scenes[static_cast<std::size_t>(s)];
      if (bins < 1 || vf >= scene.edge_features.cols() / bins)
        throw InvalidArgument("context vertical feature " + std::to_string(vf) + " (x " +
                                  std::to_string(bins) + " bins) is not among the scene's " +
                                  std::to_string(scene.edge_features.cols()) + " edge columns",
                              scene.name);
    }
  }
  const int K = dataset.label_set.size();
  const BoostedNodeParams& b = params.boosted;
  StackedScores out;
  const SceneRows rows = scene_rows_of(dataset, train, params);
  std::vector<int> all(train.size());
  for (std::size_t t = 0; t < train.size(); ++t) all[t] = static_cast<int>(t);
  // Committee test scores: the test scenes are scored by the inner models of each level's
  // out-of-fold scores (their probabilities averaged), and nothing is refitted on all of train.
  const bool committee = params.stack_test_scores == "committee";
  std::vector<BoostedTrees> members1, members2;
  // Level 1: the selection (or the fixed choice, one candidate) gives the out-of-fold scores.
  out.level1 = fixed ? select_on_rows(rows, K, params, {fixed->depth}, {fixed->rounds}, "level 1",
                                      committee ? &members1 : nullptr)
                     : select_on_rows(rows, K, params, b.depth_grid, b.rounds_grid, "level 1",
                                      committee ? &members1 : nullptr);
  out.choice.depth = out.level1.max_depth;
  out.choice.rounds = out.level1.rounds;
  BoostedTrees model1;
  if (!committee) model1 = fit_on_rows(rows, all, K, params, out.choice.depth, out.choice.rounds);
  std::vector<Eigen::MatrixXd> test_x;
  for (int s : test) {
    NodeRows r = node_rows(dataset, {s}, params, false);
    out.test.push_back(committee ? committee_log_proba(members1, r.x, out.choice.rounds)
                                 : model1.predict_log_proba(r.x));
    test_x.push_back(std::move(r.x));
  }
  if (!params.stack_context) {
    out.train = std::move(out.level1.out_of_fold_log_proba);
    out.level1.out_of_fold_log_proba.clear();
    return out;
  }
  // Level 2: the node's features, its level-1 scores and its neighbours' (out of fold on the
  // training scenes, from level 1's full model on the test scenes).
  const int vf = params.context_vertical_feature, bins = dataset.bins_per_feature;
  SceneRows ctx;
  for (std::size_t t = 0; t < train.size(); ++t) {
    ctx.x.push_back(context_features(dataset.scenes[static_cast<std::size_t>(train[t])], rows.x[t],
                                     out.level1.out_of_fold_log_proba[t], vf, bins));
    ctx.labels.push_back(rows.labels[t]);
  }
  out.level2 = fixed
                   ? select_on_rows(ctx, K, params, {fixed->context_depth}, {fixed->context_rounds},
                                    "level 2", committee ? &members2 : nullptr)
                   : select_on_rows(ctx, K, params, b.depth_grid, b.rounds_grid, "level 2",
                                    committee ? &members2 : nullptr);
  out.choice.context_depth = out.level2.max_depth;
  out.choice.context_rounds = out.level2.rounds;
  BoostedTrees model2;
  if (!committee)
    model2 = fit_on_rows(ctx, all, K, params, out.choice.context_depth, out.choice.context_rounds);
  for (std::size_t t = 0; t < test.size(); ++t) {
    // Level 2's test inputs hold level 1's test scores (full model or committee, as above).
    const Eigen::MatrixXd cx = context_features(dataset.scenes[static_cast<std::size_t>(test[t])],
                                                test_x[t], out.test[t], vf, bins);
    out.test[t] = committee ? committee_log_proba(members2, cx, out.choice.context_rounds)
                            : model2.predict_log_proba(cx);
  }
  out.train = std::move(out.level2.out_of_fold_log_proba);
  out.level2.out_of_fold_log_proba.clear();
  return out;
}

namespace {

void record_context(const StackedScores& st, FoldReport* report) {
  if (!report) return;
  record(st.level1, report);
  report->boosted_depth = st.choice.depth;
  report->boosted_rounds = st.choice.rounds;
  if (st.choice.context_depth == 0) return;
  report->context_depth = st.choice.context_depth;
  report->context_rounds = st.choice.context_rounds;
  report->context_scores.clear();
  for (const auto& c : st.level2.candidates)
    report->context_scores.push_back(
        {static_cast<double>(c.max_depth), static_cast<double>(c.rounds), c.accuracy});
}

}  // namespace

SegmentDataset stack_boosted_scores(const SegmentDataset& dataset, const Fold& fold,
                                    const ExperimentParams& params, FoldReport* report,
                                    const StackChoice* fixed) {
  const StackedScores st = stacked_scores(dataset, fold.train, fold.test, params, fixed);
  record_context(st, report);
  SegmentDataset out = dataset;
  for (std::size_t t = 0; t < fold.train.size(); ++t)
    append_scores(dataset, out.scenes[static_cast<std::size_t>(fold.train[t])], st.train[t],
                  params.stack_boosted_real);
  for (std::size_t t = 0; t < fold.test.size(); ++t)
    append_scores(dataset, out.scenes[static_cast<std::size_t>(fold.test[t])], st.test[t],
                  params.stack_boosted_real);
  // Scenes in neither part (the outer test scenes, in the nested inner splits of the C
  // selection) get the prior scores of the training labels (a zero-round model) so every scene
  // has the same columns; their values never enter a fit or a score.
  std::vector<bool> done(dataset.scenes.size(), false);
  for (int s : fold.train) done[static_cast<std::size_t>(s)] = true;
  for (int s : fold.test) done[static_cast<std::size_t>(s)] = true;
  const int K = dataset.label_set.size();
  Eigen::RowVectorXd prior = Eigen::RowVectorXd::Zero(K);
  {
    std::vector<double> count(static_cast<std::size_t>(K), 1.0);  // smoothed class frequencies
    double total = K;
    for (int s : fold.train)
      for (int l : dataset.scenes[static_cast<std::size_t>(s)].labels)
        if (l >= 0) {
          count[static_cast<std::size_t>(l)] += 1.0;
          total += 1.0;
        }
    for (int k = 0; k < K; ++k) prior(k) = std::log(count[static_cast<std::size_t>(k)] / total);
  }
  for (std::size_t s = 0; s < dataset.scenes.size(); ++s)
    if (!done[s]) {
      const Eigen::MatrixXd scores = prior.replicate(dataset.scenes[s].num_nodes(), 1);
      append_scores(dataset, out.scenes[s], scores, params.stack_boosted_real);
    }
  const std::string prefix = params.stack_context ? "context_log_p_" : "boosted_log_p_";
  for (int k = 0; k < K; ++k)
    out.node_feature_names.push_back(prefix +
                                     (k < static_cast<int>(dataset.label_set.names.size())
                                          ? dataset.label_set.names[static_cast<std::size_t>(k)]
                                          : std::to_string(k)));
  return out;
}

namespace {

// The tail of both node-only folds: per test scene (fold.test order) every node's class scores
// (any per-row monotone scores: log-probabilities or the trees' decision values), the argmax
// of each labelled node against its label, and the fold's metrics (also as the QPBO ones: there
// are no edges). Every scene counts as solved optimally: the per-node argmax is the exact
// optimum of a model without edges.
void score_node_argmax(const SegmentDataset& dataset, const Fold& fold,
                       const std::vector<Eigen::MatrixXd>& scores, FoldReport& fr) {
  std::vector<int> truth, pred;
  for (std::size_t t = 0; t < fold.test.size(); ++t) {
    const SegmentScene& scene = dataset.scenes[static_cast<std::size_t>(fold.test[t])];
    for (int i = 0; i < scene.num_nodes(); ++i) {
      const int l = scene.labels[static_cast<std::size_t>(i)];
      if (l < 0) continue;
      Eigen::Index arg = 0;
      scores[t].row(i).maxCoeff(&arg);
      truth.push_back(l);
      pred.push_back(static_cast<int>(arg));
    }
    ++fr.scenes;
    ++fr.optimal;
  }
  fr.metrics = compute_metrics(truth, pred, dataset.label_set.size());
  fr.metrics_qpbo = fr.metrics;
}

}  // namespace

FoldReport run_boosted_node_fold(const SegmentDataset& dataset, const Fold& fold,
                                 const ExperimentParams& params) {
  FoldReport fr;
  const auto start = std::chrono::steady_clock::now();
  if (params.stack_context) {
    // The context-aware node-only classifier: the argmax of level 2's scores.
    const StackedScores st = stacked_scores(dataset, fold.train, fold.test, params);
    record_context(st, &fr);
    fr.train_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    fr.fit_seconds = fr.train_seconds;  // the fits and the test scores are not timed apart
    fr.iterations = st.choice.context_rounds;
    fr.converged = true;
    fr.inference_ms.assign(fold.test.size(), 0.0);
    score_node_argmax(dataset, fold, st.test, fr);
    if (params.train.progress)
      std::fprintf(stderr, "stacked context fold: level 1 %d x %d, level 2 %d x %d, micro %.2f\n",
                   st.choice.depth, st.choice.rounds, st.choice.context_depth,
                   st.choice.context_rounds, fr.metrics.micro_precision);
    return fr;
  }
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
  // The trees' decision values (argmax = predict) of every node of each test scene, timed.
  std::vector<Eigen::MatrixXd> scores;
  for (int s : fold.test) {
    const NodeRows rows = node_rows(dataset, {s}, params, false);
    const auto t0 = std::chrono::steady_clock::now();
    scores.push_back(model.decision_function(rows.x));
    fr.inference_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  score_node_argmax(dataset, fold, scores, fr);
  if (params.train.progress)
    std::fprintf(stderr, "boosted trees fold: depth %d, %d rounds, train %.1fs, micro %.2f\n",
                 sel.max_depth, sel.rounds, fr.train_seconds, fr.metrics.micro_precision);
  return fr;
}

}  // namespace scenelab
