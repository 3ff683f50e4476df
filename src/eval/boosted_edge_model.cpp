// The compiled part of eval/boosted_edge_model.hpp: edge rows, the inner cross-validation of
// the edge trees over the training scenes (out-of-fold log-odds as a by-product, log loss as the
// score), and the dataset with the binned stacked edge columns of one fold or inner split.
#include "scenelab/eval/boosted_edge_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "run_jobs.hpp"
#include "scenelab/binning/binning.hpp"
#include "scenelab/core/error.hpp"
#include "scenelab/eval/boosted_node_model.hpp"
#include "tree_inputs.hpp"

namespace scenelab {
namespace {

using detail::run_jobs;

BoostedTreesParams edge_tree_params(const ExperimentParams& params, int max_depth, int rounds) {
  return detail::shaped(params.edge_boosted.trees, max_depth, rounds);
}

// Per scene of a split: its edge rows.
std::vector<EdgeRows> rows_of(const SegmentDataset& dataset, const std::vector<int>& scenes) {
  std::vector<EdgeRows> out;
  for (int s : scenes) out.push_back(edge_rows(dataset, s));
  return out;
}

// The trees fitted on the labelled rows of rows[which].
BoostedTrees fit_on(const std::vector<EdgeRows>& rows, const std::vector<int>& which,
                    const ExperimentParams& params, int max_depth, int rounds) {
  long n = 0;
  Eigen::Index cols = 0;
  for (int s : which) {
    const EdgeRows& r = rows[static_cast<std::size_t>(s)];
    for (int t : r.target) n += t >= 0;
    cols = r.x.cols();
  }
  if (n == 0) throw InvalidArgument("edge trees: no labelled training edges");
  Eigen::MatrixXd x(n, cols);
  std::vector<int> labels;
  Eigen::Index i = 0;
  for (int s : which) {
    const EdgeRows& r = rows[static_cast<std::size_t>(s)];
    for (Eigen::Index e = 0; e < r.x.rows(); ++e) {
      if (r.target[static_cast<std::size_t>(e)] < 0) continue;
      x.row(i++) = r.x.row(e);
      labels.push_back(r.target[static_cast<std::size_t>(e)]);
    }
  }
  return fit_boosted_trees(x, labels, 2, edge_tree_params(params, max_depth, rounds));
}

void check_edge_stacking(const SegmentDataset& dataset, const std::vector<int>& train) {
  if (train.size() < 2)
    throw InvalidArgument("edge trees: inner cross-validation needs 2 training scenes");
  if (dataset.label_set.size() < 1) throw InvalidArgument("edge trees: empty label set");
}

}  // namespace

EdgeRows edge_rows(const SegmentDataset& dataset, int s) {
  if (s < 0 || s >= static_cast<int>(dataset.scenes.size()))
    throw InvalidArgument("edge rows: scene index " + std::to_string(s) + " out of range");
  const SegmentScene& scene = dataset.scenes[static_cast<std::size_t>(s)];
  const Eigen::MatrixXd& nodes = detail::raw_node_values(dataset, scene, "edge trees");
  const int E = scene.num_edges();
  if (scene.edge_features.rows() != E || (E > 0 && scene.edge_features.cols() == 0))
    throw InvalidArgument("edge trees need edge features: the scene has " +
                              std::to_string(scene.edge_features.rows()) + " x " +
                              std::to_string(scene.edge_features.cols()) + " for " +
                              std::to_string(E) + " edges",
                          scene.name);
  if (nodes.rows() != scene.num_nodes())
    throw InvalidArgument("scene has " + std::to_string(nodes.rows()) + " raw node rows for " +
                              std::to_string(scene.num_nodes()) + " nodes",
                          scene.name);
  const auto C = scene.edge_features.cols();
  const int bins = dataset.bins_per_feature;
  if (dataset.edge_binned && bins > 1 && C % bins != 0)
    throw InvalidArgument("edge trees: " + std::to_string(C) +
                              " binned edge columns are not a whole number of features of " +
                              std::to_string(bins) + " bins",
                          scene.name);
  const bool counts = dataset.edge_binned && bins > 1;
  const Eigen::Index fe = counts ? C / bins : C, fn = nodes.cols();
  EdgeRows out;
  out.x.resize(E, fe + 2 * fn);
  out.target.resize(static_cast<std::size_t>(E), -1);
  for (int e = 0; e < E; ++e) {
    const Edge& edge = scene.edges[static_cast<std::size_t>(e)];
    if (counts) {
      for (Eigen::Index f = 0; f < fe; ++f) {
        int c = 0;
        for (int b = 0; b < bins; ++b) c += scene.edge_features(e, f * bins + b) > 0.5 ? 1 : 0;
        out.x(e, f) = c;
      }
    } else {
      out.x.row(e).head(fe) = scene.edge_features.row(e);
    }
    out.x.row(e).segment(fe, fn) = nodes.row(edge.i);
    out.x.row(e).segment(fe + fn, fn) = nodes.row(edge.j);
    const int li = scene.labels[static_cast<std::size_t>(edge.i)];
    const int lj = scene.labels[static_cast<std::size_t>(edge.j)];
    if (li >= 0 && lj >= 0)
      out.target[static_cast<std::size_t>(e)] = dataset.label_set.same_object(li, lj) ? 1 : 0;
  }
  return out;
}

BoostedTrees fit_boosted_edge_model(const SegmentDataset& dataset, const std::vector<int>& train,
                                    const ExperimentParams& params, int max_depth, int rounds) {
  const std::vector<EdgeRows> rows = rows_of(dataset, train);
  std::vector<int> all(train.size());
  for (std::size_t t = 0; t < all.size(); ++t) all[t] = static_cast<int>(t);
  return fit_on(rows, all, params, max_depth, rounds);
}

Eigen::VectorXd edge_log_odds(const BoostedTrees& model, const Eigen::MatrixXd& x, int rounds) {
  if (model.num_classes() != 2)
    throw InvalidArgument("edge log-odds need a two-class model, got " +
                          std::to_string(model.num_classes()) + " classes");
  const Eigen::MatrixXd f = model.decision_function(x, rounds);
  return f.col(1) - f.col(0);
}

EdgeStackedScores stacked_edge_scores(const SegmentDataset& dataset, const std::vector<int>& train,
                                      const std::vector<int>& test, const ExperimentParams& params,
                                      const EdgeStackChoice* fixed) {
  check_boosted_options(params);
  check_edge_stacking(dataset, train);
  const std::vector<EdgeRows> rows = rows_of(dataset, train);
  const int n = static_cast<int>(rows.size());
  const int k = std::min(params.edge_boosted.inner_folds, n);
  std::vector<int> depths = fixed ? std::vector<int>{fixed->depth} : params.edge_boosted.depth_grid;
  std::vector<int> rounds =
      fixed ? std::vector<int>{fixed->rounds} : params.edge_boosted.rounds_grid;
  std::sort(rounds.begin(), rounds.end());
  rounds.erase(std::unique(rounds.begin(), rounds.end()), rounds.end());
  const int D = static_cast<int>(depths.size()), R = static_cast<int>(rounds.size());
  // Per (depth, inner fold): one fit at the largest rounds, its staged log-odds of the held-out
  // scenes at every rounds value: oof[(d * R + r) * n + scene].
  std::vector<Eigen::VectorXd> oof(static_cast<std::size_t>(D * R * n));
  run_jobs(D * k, std::max(1, params.train.threads), [&](int job) {
    const int d = job / k, f = job % k;
    std::vector<int> inner_train, held;
    for (int s = 0; s < n; ++s)
      (s >= f * n / k && s < (f + 1) * n / k ? held : inner_train).push_back(s);
    const BoostedTrees model =
        fit_on(rows, inner_train, params, depths[static_cast<std::size_t>(d)], rounds.back());
    for (int s : held)
      for (int r = 0; r < R; ++r)
        oof[static_cast<std::size_t>((d * R + r) * n + s)] = edge_log_odds(
            model, rows[static_cast<std::size_t>(s)].x, rounds[static_cast<std::size_t>(r)]);
  });
  EdgeStackedScores out;
  // The base rate of the training edges and its log loss (reference for the candidates).
  long pos = 0, total = 0;
  for (const EdgeRows& r : rows)
    for (int t : r.target)
      if (t >= 0) {
        pos += t;
        ++total;
      }
  const double rate = (pos + 1.0) / (total + 2.0);
  out.selection.prior_log_loss =
      total ? -(pos * std::log(rate) + (total - pos) * std::log(1.0 - rate)) / total : 0.0;
  double best = 0.0;
  int best_g = -1;
  for (int d = 0; d < D; ++d)
    for (int r = 0; r < R; ++r) {
      double loss = 0.0;
      long count = 0;
      for (int s = 0; s < n; ++s) {
        const Eigen::VectorXd& z = oof[static_cast<std::size_t>((d * R + r) * n + s)];
        const std::vector<int>& t = rows[static_cast<std::size_t>(s)].target;
        for (Eigen::Index e = 0; e < z.size(); ++e) {
          if (t[static_cast<std::size_t>(e)] < 0) continue;
          // -log sigmoid(+-z), stably.
          const double m = t[static_cast<std::size_t>(e)] == 1 ? -z(e) : z(e);
          loss += m > 0.0 ? m + std::log1p(std::exp(-m)) : std::log1p(std::exp(m));
          ++count;
        }
      }
      EdgeSelection::Candidate c;
      c.max_depth = depths[static_cast<std::size_t>(d)];
      c.rounds = rounds[static_cast<std::size_t>(r)];
      c.log_loss = count ? loss / static_cast<double>(count) : 0.0;
      out.selection.candidates.push_back(c);
      if (params.train.progress && D * R > 1)
        std::fprintf(stderr,
                     "edge trees depth %d rounds %d out-of-fold log loss %.4f (prior %.4f)\n",
                     c.max_depth, c.rounds, c.log_loss, out.selection.prior_log_loss);
      if (best_g < 0 || c.log_loss < best - 1e-12) {
        best = c.log_loss;
        best_g = d * R + r;
      }
    }
  out.selection.max_depth = out.selection.candidates[static_cast<std::size_t>(best_g)].max_depth;
  out.selection.rounds = out.selection.candidates[static_cast<std::size_t>(best_g)].rounds;
  out.choice = {out.selection.max_depth, out.selection.rounds};
  for (int s = 0; s < n; ++s)
    out.train.push_back(std::move(oof[static_cast<std::size_t>(best_g * n + s)]));
  if (!test.empty()) {
    const BoostedTrees full =
        fit_boosted_edge_model(dataset, train, params, out.choice.depth, out.choice.rounds);
    for (int s : test) out.test.push_back(edge_log_odds(full, edge_rows(dataset, s).x));
  }
  return out;
}

int assoc_edge_columns_of(const SegmentDataset& dataset, const ExperimentParams& params) {
  const int F =
      dataset.scenes.empty() ? 0 : static_cast<int>(dataset.scenes[0].edge_features.cols());
  return default_assoc_edge_columns(dataset, params, F);
}

ExperimentParams edge_stacked_params(const SegmentDataset& dataset,
                                     const ExperimentParams& params) {
  ExperimentParams p = params;
  p.assoc_edge_columns = assoc_edge_columns_of(dataset, params);
  if (params.stack_edge_block == "associative") p.assoc_edge_columns += dataset.bins_per_feature;
  return p;
}

SegmentDataset stack_edge_scores(const SegmentDataset& inputs, SegmentDataset into,
                                 const Fold& fold, const ExperimentParams& params,
                                 FoldReport* report, const EdgeStackChoice* fixed) {
  if (into.scenes.size() != inputs.scenes.size())
    throw InvalidArgument("stacked edge scores: the datasets differ in their scenes");
  const int bins = inputs.bins_per_feature;
  if (bins < 1)
    throw InvalidArgument("stacked edge scores need bins_per_feature >= 1, got " +
                          std::to_string(bins));
  const int A = assoc_edge_columns_of(inputs, params);
  const bool at_end = params.stack_edge_block == "non_associative";
  const EdgeStackedScores st = stacked_edge_scores(inputs, fold.train, fold.test, params, fixed);
  if (report) {
    report->edge_depth = st.choice.depth;
    report->edge_rounds = st.choice.rounds;
    report->edge_prior_log_loss = st.selection.prior_log_loss;
    report->edge_scores.clear();
    for (const auto& c : st.selection.candidates)
      report->edge_scores.push_back(
          {static_cast<double>(c.max_depth), static_cast<double>(c.rounds), c.log_loss});
  }
  // Thresholds from the training scenes' out-of-fold log-odds only.
  std::vector<Eigen::MatrixXd> train_cols;
  for (const Eigen::VectorXd& z : st.train) train_cols.emplace_back(z);
  std::vector<const Eigen::MatrixXd*> ptrs;
  for (const auto& c : train_cols) ptrs.push_back(&c);
  const Binning binning = fit_binning(ptrs, bins);
  // The prior log-odds of the training edges, for the scenes in neither part.
  long pos = 0, total = 0;
  for (int s : fold.train) {
    const std::vector<int>& t = edge_rows(inputs, s).target;
    for (int v : t)
      if (v >= 0) {
        pos += v;
        ++total;
      }
  }
  const double prior = std::log((pos + 1.0) / (total - pos + 1.0));
  if (static_cast<int>(into.edge_feature_names.size()) > 0 &&
      static_cast<int>(into.edge_feature_names.size()) < A)
    throw InvalidArgument("stacked edge scores: " + std::to_string(into.edge_feature_names.size()) +
                          " edge feature names for " + std::to_string(A) + " associative columns");
  std::vector<const Eigen::VectorXd*> score(inputs.scenes.size(), nullptr);
  for (std::size_t t = 0; t < fold.train.size(); ++t)
    score[static_cast<std::size_t>(fold.train[t])] = &st.train[t];
  for (std::size_t t = 0; t < fold.test.size(); ++t)
    score[static_cast<std::size_t>(fold.test[t])] = &st.test[t];
  for (std::size_t s = 0; s < into.scenes.size(); ++s) {
    SegmentScene& scene = into.scenes[s];
    const int E = scene.num_edges();
    if (E != inputs.scenes[s].num_edges() || scene.edge_features.rows() != E ||
        scene.edge_features.cols() < A)
      throw InvalidArgument("stacked edge scores: the scene's edges do not match (" +
                                std::to_string(scene.edge_features.cols()) + " edge columns, " +
                                std::to_string(A) + " associative)",
                            scene.name);
    const Eigen::MatrixXd z =
        score[s] ? Eigen::MatrixXd(*score[s]) : Eigen::MatrixXd::Constant(E, 1, prior);
    const Eigen::MatrixXd ind = apply_binning(binning, z);
    const Eigen::MatrixXd& old = scene.edge_features;
    Eigen::MatrixXd extended(E, old.cols() + bins);
    const Eigen::Index at = at_end ? old.cols() : A;  // where the new columns go
    extended << old.leftCols(at), ind, old.rightCols(old.cols() - at);
    scene.edge_features = std::move(extended);
  }
  std::vector<std::string> names;
  const int at = at_end ? static_cast<int>(into.edge_feature_names.size()) : A;
  if (static_cast<int>(into.edge_feature_names.size()) >= A) {
    names.assign(into.edge_feature_names.begin(), into.edge_feature_names.begin() + at);
    for (int b = 0; b < bins; ++b)
      names.push_back("edge_same_object_log_odds_" + std::to_string(b));
    names.insert(names.end(), into.edge_feature_names.begin() + at, into.edge_feature_names.end());
    into.edge_feature_names = std::move(names);
  }
  return into;
}

}  // namespace scenelab
