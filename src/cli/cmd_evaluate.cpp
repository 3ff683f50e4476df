// `scenelab evaluate` (k-fold experiment, the paper's table rows) and `scenelab train` (one
// model on every scene of a dataset, saved as a model file). DATASET is a Cornell folder
// (../shared/data/cornell/home or office).
#include <cmath>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "command.hpp"
#include "scenelab/core/error.hpp"
#include "scenelab/eval/boosted_node_model.hpp"
#include "scenelab/eval/experiment.hpp"
#include "scenelab/io/cornell.hpp"
#include "scenelab/model/model_file.hpp"

namespace scenelab::cli {
namespace {

// The options of `evaluate` and `train`. Options with the library's form and meaning bind
// straight to `params` (whose defaults are the library's, but for the cutting plane's iteration
// cap); the few whose command-line form differs are kept here and mapped by checked_params.
struct CommonOptions {
  std::string dataset;
  ExperimentParams params = [] {
    ExperimentParams p;
    p.train.max_iterations = 300;
    return p;
  }();
  std::string loss = "micro";        // -> params.train.loss
  std::string oracle = "qpbo";       // -> params.exact_oracle, params.train.round_oracle
  bool given_binning = false;        // -> !params.rebin_nodes
  bool attributes = false;           // -> params.label_space
  bool round_oracle = false;         // -> params.train.round_oracle
  bool one_label_node_only = false;  // -> params.train.node_only_constraint
};

void add_common(CLI::App* cmd, CommonOptions& o) {
  ExperimentParams& p = o.params;
  cmd->add_option("DATASET", o.dataset, "Cornell folder (e.g. ../shared/data/cornell/home)")
      ->required();
  cmd->add_option("--variant", p.variant, "node_only, assoc, nonassoc, parsimon (or max_class)");
  cmd->add_option("--features", p.features, "node features: image, shape or all");
  cmd->add_option("--loss", o.loss, "micro or macro (class-weighted) Hamming loss");
  cmd->add_option("--C", p.C, "fixed C (default: chosen by cross-validation inside training)");
  cmd->add_option("--C-grid", p.C_grid, "C values tried by the inner cross-validation");
  cmd->add_option("--inner-folds", p.inner_folds, "folds of the inner C cross-validation");
  cmd->add_option("--inner-repeats", p.inner_repeats,
                  "repeats of the inner cross-validation (repeat r >= 1: scenes permuted, seed r)");
  cmd->add_option("--inner-passes", p.inner_passes,
                  "bcfw passes of the inner cross-validation's trainings (0: --passes)");
  cmd->add_option("--selection-score", p.selection_score,
                  "inner-CV score: mean (of the inner folds' accuracies) or pooled (correct over "
                  "all inner test nodes)");
  cmd->add_flag("--warm-path", p.warm_path,
                "bcfw inner CV: each split's C grid ascending, warm-started from the previous C");
  cmd->add_option("--path-passes", p.path_passes,
                  "bcfw passes of each warm-started C after the first (0: the inner passes)");
  cmd->add_option("--final-model", p.final_model,
                  "selected (trained at the C chosen by inner CV) or average (mean weights of the "
                  "models at every C of the grid, no inner CV)");
  cmd->add_flag("--average-candidate", p.average_candidate,
                "inner CV also scores the average of the grid's models (C 0 when it wins)");
  cmd->add_option("--max-iterations", p.train.max_iterations, "cutting-plane iteration cap");
  cmd->add_option("--epsilon", p.train.epsilon, "cutting-plane stopping tolerance");
  cmd->add_option("--threads", p.train.threads, "separation-oracle threads");
  cmd->add_flag("--given-binning", o.given_binning,
                "use the dataset's binned node columns instead of binning per fold");
  cmd->add_option("--node-bins-grid", p.node_bins_grid,
                  "node bins tried by the inner cross-validation, jointly with C");
  cmd->add_option("--node-bins", p.node_bins,
                  "bins per raw node feature when binning per fold; several values: merged\n"
                  "multi-resolution thresholds (default: 10)");
  cmd->add_flag("--attributes", o.attributes,
                "multi-label training and prediction over the class attributes");
  cmd->add_flag("--progress", p.train.progress, "per-iteration progress on stderr");
  cmd->add_flag("--round-oracle", o.round_oracle,
                "training oracle: QPBO rounded to one label per node instead of the relaxation");
  cmd->add_flag("--init-node-only", p.init_from_node_only,
                "context models: start from (and regularise towards) a node-only solution");
  cmd->add_option(
      "--trainer", p.trainer,
      "ssvm (1-slack cutting plane, the paper's) or bcfw (block-coordinate Frank-Wolfe)");
  cmd->add_option("--passes", p.passes, "bcfw: passes over the training scenes");
  cmd->add_option("--fold-threads", p.fold_threads,
                  "folds run concurrently (MIP test inference runs them serially)");
  cmd->add_option(
      "--edge-scale", p.edge_scale,
      "weight of edge terms relative to node terms (default 1, the paper's; 0: nodes / edges)");
  cmd->add_option("--oracle", o.oracle,
                  "bcfw loss-augmented inference: qpbo (the paper's relaxation), qpbo_rounded or "
                  "exact (one label per node)");
  cmd->add_option("--oracle-time-limit", p.oracle_time_limit,
                  "bcfw: seconds per exact oracle call (the incumbent is used when hit)");
  cmd->add_option("--oracle-max-nodes", p.oracle_max_nodes,
                  "bcfw: branch-and-bound nodes per exact oracle call (0: no limit)");
  cmd->add_option("--cache-size", p.cache_size, "bcfw: cached oracle corners per scene (0: off)");
  cmd->add_option("--cache-passes", p.cache_passes,
                  "bcfw: passes over cached corners after each oracle pass (0: off)");
  cmd->add_option("--assoc-edge-columns", p.assoc_edge_columns,
                  "leading binned edge columns that are (object-)associative (default: the "
                  "file's A times 10)");
  cmd->add_option("--node-C", p.node_only_C, "C of that node-only model (default: inner CV)");
  cmd->add_flag("--one-label-node-only", o.one_label_node_only,
                "node_only training oracle with one label per node (multi-class SVM)");
  cmd->add_option("--node-model", p.node_model,
                  "node_only model: mrf (the structural SVM, default) or gbt (gradient-boosted\n"
                  "trees on the raw node features; evaluate only)");
  cmd->add_flag("--stack-gbt", p.stack_boosted,
                "append the boosted trees' out-of-fold class log-probabilities to the MRF's\n"
                "raw node features (binned per fold; evaluate only)");
  cmd->add_flag("--stack-gbt-real", p.stack_boosted_real,
                "with --stack-gbt: the log-probabilities enter the MRF as real values, unbinned");
  cmd->add_flag("--stack-gbt-only", p.stack_boosted_only,
                "with --stack-gbt: the MRF's node inputs are the stacked scores only");
  cmd->add_flag("--stack-context", p.stack_context,
                "stacked context (implies --stack-gbt with an MRF variant; with --variant\n"
                "node_only --node-model gbt the context-aware classifier alone): a level-2\n"
                "boosted-tree model on the node features, its level-1 scores and its graph\n"
                "neighbours' level-1 class probabilities (mean, max, count; evaluate only)");
  cmd->add_option("--context-vertical-feature", p.context_vertical_feature,
                  "with --stack-context: the raw edge feature holding the signed vertical\n"
                  "displacement (home: 37, the paper's E4); the neighbour aggregates are also\n"
                  "split into neighbours above and below (default -1: no split)");
  cmd->add_option("--stack-test-scores", p.stack_test_scores,
                  "with --stack-gbt or --stack-context: the test scenes' stacked columns from\n"
                  "the trees refitted on all training scenes (refit, default) or the mean of\n"
                  "the probabilities of the inner-fold trees that scored the training scenes\n"
                  "(committee)");
  cmd->add_flag("--stack-edge-gbt", p.stack_edge_boosted,
                "stacked edge scores: boosted trees on the training scenes' edges predict\n"
                "whether the ends are parts of one object; their out-of-fold log-odds, binned\n"
                "per fold, become more object-associative edge columns (an MRF variant with\n"
                "edges; combinable with --stack-gbt; evaluate only)");
  cmd->add_option("--stack-edge-block", p.stack_edge_block,
                  "with --stack-edge-gbt: associative (after the leading associative edge\n"
                  "columns, counted among them; default) or non_associative (after all edge\n"
                  "columns)");
  cmd->add_option("--edge-gbt-depth-grid", p.edge_boosted.depth_grid,
                  "with --stack-edge-gbt: the edge trees' depths (default 2 4)");
  cmd->add_option("--edge-gbt-rounds-grid", p.edge_boosted.rounds_grid,
                  "with --stack-edge-gbt: the edge trees' rounds (default 25 50 100 200)");
  cmd->add_option("--gbt-depth-grid", p.boosted.depth_grid,
                  "boosted trees: depths tried by the inner cross-validation (default 2 4)");
  cmd->add_option(
      "--gbt-rounds-grid", p.boosted.rounds_grid,
      "boosted trees: rounds tried by the inner cross-validation (default 100 200 400)");
  cmd->add_option("--gbt-learning-rate", p.boosted.trees.learning_rate,
                  "boosted trees: shrinkage (0.1)");
  cmd->add_option("--gbt-inner-folds", p.boosted.inner_folds,
                  "boosted trees: inner folds of the training scenes (4)");
}

// The parameters the options give, with the command-line forms mapped and every value checked.
ExperimentParams checked_params(const CommonOptions& o) {
  ExperimentParams p = o.params;
  if (o.loss != "micro" && o.loss != "macro")
    throw InvalidArgument("--loss must be micro or macro, got '" + o.loss + "'");
  p.train.loss = o.loss == "micro" ? LossKind::micro : LossKind::macro;
  if (p.train.max_iterations < 1) throw InvalidArgument("--max-iterations must be at least 1");
  if (p.trainer != "ssvm" && p.trainer != "bcfw")
    throw InvalidArgument("--trainer must be ssvm or bcfw, got '" + p.trainer + "'");
  if (p.passes < 1) throw InvalidArgument("--passes must be at least 1");
  if (p.cache_size < 0 || p.cache_passes < 0)
    throw InvalidArgument("--cache-size and --cache-passes must be at least 0");
  if (o.oracle != "qpbo" && o.oracle != "qpbo_rounded" && o.oracle != "exact")
    throw InvalidArgument("--oracle must be qpbo, qpbo_rounded or exact, got '" + o.oracle + "'");
  p.exact_oracle = o.oracle == "exact";
  if (!(p.oracle_time_limit > 0.0)) throw InvalidArgument("--oracle-time-limit must be positive");
  if (p.oracle_max_nodes < 0) throw InvalidArgument("--oracle-max-nodes must be at least 0");
  if (p.edge_scale < 0.0) throw InvalidArgument("--edge-scale must be at least 0");
  if (p.fold_threads < 1) throw InvalidArgument("--fold-threads must be at least 1");
  if (p.inner_folds < 2) throw InvalidArgument("--inner-folds must be at least 2");
  if (p.inner_repeats < 1) throw InvalidArgument("--inner-repeats must be at least 1");
  if (p.inner_passes < 0) throw InvalidArgument("--inner-passes must be at least 0");
  if (p.selection_score != "mean" && p.selection_score != "pooled")
    throw InvalidArgument("--selection-score must be mean or pooled, got '" + p.selection_score +
                          "'");
  if (p.path_passes < 0) throw InvalidArgument("--path-passes must be at least 0");
  if (p.final_model != "selected" && p.final_model != "average")
    throw InvalidArgument("--final-model must be selected or average, got '" + p.final_model + "'");
  p.train.threads = std::max(1, p.train.threads);
  p.train.round_oracle = o.round_oracle || o.oracle == "qpbo_rounded";
  if (o.one_label_node_only) p.train.node_only_constraint = LabelConstraint::exactly_one;
  p.rebin_nodes = !o.given_binning;
  for (int b : p.node_bins)
    if (b < 1) throw InvalidArgument("--node-bins values must be positive");
  for (int b : p.node_bins_grid)
    if (b < 1) throw InvalidArgument("--node-bins-grid values must be positive");
  p.label_space = o.attributes ? LabelSpace::attributes : LabelSpace::classes;
  check_boosted_options(p);
  (void)cornell_feature_subset(p.features);
  if (p.variant != "max_class") (void)parse_variant(p.variant);
  return p;
}

nlohmann::json metrics_json(const Metrics& m) {
  auto r2 = [](double v) { return std::round(v * 100.0) / 100.0; };
  return {{"micro_precision", r2(m.micro_precision)},
          {"micro_recall", r2(m.micro_recall)},
          {"macro_precision", r2(m.macro_precision)},
          {"macro_recall", r2(m.macro_recall)}};
}

void run_evaluate(const CommonOptions& o, bool json) {
  const ExperimentParams p = checked_params(o);
  if (p.inference != "mip" && p.inference != "exact" && p.inference != "qpbo")
    throw InvalidArgument("--inference must be qpbo, mip or exact, got '" + p.inference + "'");
  const SegmentDataset dataset = read_cornell(o.dataset);
  const ExperimentReport r = run_experiment(dataset, p);
  const bool attr = p.label_space == LabelSpace::attributes;
  const auto& names = attr ? dataset.label_set.attribute_names : dataset.label_set.names;
  nlohmann::json out = metrics_json(r.metrics);
  out["dataset"] = o.dataset;
  out["variant"] = p.variant;
  out["node_model"] = p.node_model;
  out["stack_gbt"] = p.stack_boosted;
  out["stack_gbt_real"] = p.stack_boosted_real;
  out["stack_gbt_only"] = p.stack_boosted_only;
  out["stack_context"] = p.stack_context;
  out["context_vertical_feature"] = p.context_vertical_feature;
  out["stack_test_scores"] = p.stack_test_scores;
  if (p.stack_edge_boosted) {  // absent without the option: outputs as before
    out["stack_edge_gbt"] = true;
    out["stack_edge_block"] = p.stack_edge_block;
  }
  out["features"] = p.features;
  out["label_space"] = attr ? "attributes" : "classes";
  out["folds"] = static_cast<int>(r.folds.size());
  out["train_seconds"] = std::round(r.train_seconds * 100.0) / 100.0;
  out["wall_seconds"] = std::round(r.wall_seconds * 100.0) / 100.0;
  out["qpbo_rounded"] = metrics_json(r.metrics_qpbo);
  nlohmann::json per_class = nlohmann::json::array();
  for (std::size_t k = 0; k < r.metrics.per_class.size(); ++k) {
    const auto& c = r.metrics.per_class[k];
    per_class.push_back({{"class", k < names.size() ? names[k] : std::to_string(k)},
                         {"precision", std::round(c.precision * 100.0) / 100.0},
                         {"recall", std::round(c.recall * 100.0) / 100.0},
                         {"predicted", c.predicted},
                         {"truth", c.truth},
                         {"correct", c.correct}});
  }
  out["per_class"] = per_class;
  nlohmann::json confusion = nlohmann::json::array();
  for (Eigen::Index t = 0; t < r.metrics.confusion.rows(); ++t) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index c = 0; c < r.metrics.confusion.cols(); ++c)
      row.push_back(r.metrics.confusion(t, c));
    confusion.push_back(row);
  }
  out["confusion"] = confusion;
  out["inference"] = {{"method", p.variant == "max_class" ? "none" : p.inference},
                      {"median_ms", r.median_ms},
                      {"max_ms", r.max_ms},
                      {"optimal", r.all_optimal}};
  nlohmann::json fold_list = nlohmann::json::array();
  for (const auto& f : r.folds) {
    nlohmann::json cs = nlohmann::json::array();
    for (std::size_t c = 0; c < f.c_scores.size(); ++c) {
      nlohmann::json entry = {f.c_scores[c].first, f.c_scores[c].second};
      if (c < f.c_scores_bins.size() && f.c_scores_bins[c] > 0) entry.push_back(f.c_scores_bins[c]);
      cs.push_back(entry);
    }
    fold_list.push_back({{"fold", f.fold},
                         {"C", f.C},
                         {"inner_cv", cs},
                         {"node_bins", f.node_bins},
                         {"iterations", f.iterations},
                         {"converged", f.converged},
                         {"train_seconds", f.train_seconds},
                         {"fit_seconds", f.fit_seconds},
                         {"test_scenes", f.scenes},
                         {"optimal_scenes", f.optimal},
                         {"micro_precision", f.metrics.micro_precision},
                         {"macro_precision", f.metrics.macro_precision},
                         {"macro_recall", f.metrics.macro_recall},
                         {"qpbo_micro_precision", f.metrics_qpbo.micro_precision}});
    if (f.boosted_depth > 0) {
      nlohmann::json bs = nlohmann::json::array();
      for (const auto& c : f.boosted_scores) bs.push_back({c[0], c[1], c[2]});
      fold_list.back()["boosted"] = {
          {"depth", f.boosted_depth}, {"rounds", f.boosted_rounds}, {"inner_cv", bs}};
    }
    if (f.edge_depth > 0) {
      nlohmann::json es = nlohmann::json::array();
      for (const auto& c : f.edge_scores) es.push_back({c[0], c[1], c[2]});
      fold_list.back()["edge_boosted"] = {{"depth", f.edge_depth},
                                          {"rounds", f.edge_rounds},
                                          {"prior_log_loss", f.edge_prior_log_loss},
                                          {"inner_cv_log_loss", es}};
    }
    if (f.context_depth > 0) {
      nlohmann::json cs2 = nlohmann::json::array();
      for (const auto& c : f.context_scores) cs2.push_back({c[0], c[1], c[2]});
      fold_list.back()["context"] = {
          {"depth", f.context_depth}, {"rounds", f.context_rounds}, {"inner_cv", cs2}};
    }
  }
  out["fold_details"] = fold_list;
  if (json) {
    std::cout << out.dump() << "\n";
    return;
  }
  std::cout << std::fixed << std::setprecision(2) << p.variant << " (" << p.features << ") on "
            << o.dataset << ", " << r.folds.size() << " folds\n"
            << "  micro P/R " << r.metrics.micro_precision << " / " << r.metrics.micro_recall
            << ", macro P " << r.metrics.macro_precision << ", macro R " << r.metrics.macro_recall
            << "\n  QPBO-rounded: micro " << r.metrics_qpbo.micro_precision << ", macro P "
            << r.metrics_qpbo.macro_precision << ", macro R " << r.metrics_qpbo.macro_recall
            << "\n  training " << r.train_seconds << " s; inference median " << r.median_ms
            << " ms, max " << r.max_ms << " ms\n";
}

const Registration kEvaluate{
    "evaluate", [](CLI::App& app) {
      auto* cmd = app.add_subcommand("evaluate", "k-fold experiment on a Cornell dataset folder");
      auto o = std::make_shared<CommonOptions>();
      auto json = std::make_shared<bool>(false);
      add_common(cmd, *o);
      cmd->add_option("--folds", o->params.folds,
                      "number of folds (the published ones when they match)");
      cmd->add_option("--max-folds", o->params.max_folds, "run only the first N folds");
      cmd->add_option("--inference", o->params.inference,
                      "test-time inference: qpbo, mip or exact");
      cmd->add_option("--mip-time-limit", o->params.mip_time_limit_seconds,
                      "seconds per scene for the MIP");
      cmd->add_flag("--json", *json, "one JSON object on stdout");
      cmd->callback([=] { run_evaluate(*o, *json); });
    }};

const Registration kTrain{
    "train", [](CLI::App& app) {
      auto* cmd = app.add_subcommand("train", "train a model on every scene of a Cornell dataset");
      auto o = std::make_shared<CommonOptions>();
      auto out = std::make_shared<std::string>();
      add_common(cmd, *o);
      cmd->add_option("--out", *out, "model file to write")->required();
      cmd->callback([=] {
        ExperimentParams p = checked_params(*o);
        if (p.variant == "max_class") throw InvalidArgument("max_class is not a trainable model");
        if (p.node_model != "mrf" || p.stack_boosted || p.stack_context || p.stack_edge_boosted)
          throw InvalidArgument(
              "--node-model gbt, --stack-gbt, --stack-context and --stack-edge-gbt are evaluate "
              "options");
        if (p.average_candidate || p.final_model != "selected")
          throw InvalidArgument(
              "--average-candidate and --final-model average are evaluate options");
        const SegmentDataset dataset = read_cornell(o->dataset);
        std::vector<int> all(dataset.scenes.size());
        for (std::size_t s = 0; s < all.size(); ++s) all[s] = static_cast<int>(s);
        const Selection sel = select_hyperparameters(dataset, all, p);
        const double C = sel.C;
        p.node_bins_grid.clear();
        if (!sel.node_bins.empty()) p.node_bins = sel.node_bins;
        TrainResult rec;
        const Model model = train_on(dataset, all, p, C, &rec);
        save_model(model, *out);
        std::cerr << "trained " << p.variant << " at C " << C;
        if (!sel.node_bins.empty()) std::cerr << " with " << sel.node_bins[0] << " node bins";
        std::cerr << " in " << rec.history.size() << " iterations, " << rec.seconds << " s; wrote "
                  << *out << "\n";
      });
    }};

}  // namespace
}  // namespace scenelab::cli
