// k-fold experiments that produce the paper's table: per fold, binning fitted on the training
// scenes, C chosen by cross-validation inside the training scenes only, the structural SVM
// trained at that C, and the test scenes labelled one label per node (MIP or exact, and
// QPBO-rounded). Also the max_class baseline and multi-label attribute experiments.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "scenelab/core/dataset.hpp"
#include "scenelab/eval/metrics.hpp"
#include "scenelab/learning/bcfw.hpp"
#include "scenelab/learning/boosted_trees.hpp"
#include "scenelab/learning/ssvm.hpp"
#include "scenelab/model/model.hpp"

namespace scenelab {

/// The boosted-tree node model of eval/boosted_node_model.hpp: base parameters and the tiny grid
/// the inner cross-validation chooses from (depth x rounds; rounds are staged predictions of one
/// fit with the largest value).
struct BoostedNodeParams {
  BoostedTreesParams trees;  ///< rounds and max_depth are taken from the grids
  std::vector<int> depth_grid = {2, 4};
  std::vector<int> rounds_grid = {100, 200, 400};
  int inner_folds = 4;  ///< contiguous groups of training scenes (selection and out-of-fold scores)
};

struct ExperimentParams {
  std::string variant = "parsimon";  ///< node_only, assoc, nonassoc, parsimon or max_class
  std::string features = "all";      ///< image, shape or all (node features)
  LabelSpace label_space = LabelSpace::classes;
  int folds = 4;  ///< the published folds when the dataset has this many, else contiguous groups
  int max_folds = 0;              ///< run only the first max_folds folds (0: all)
  std::string inference = "mip";  ///< test-time one-label inference: mip, exact or qpbo
  double C = 0.0;                 ///< > 0: use this C; 0: choose from C_grid by inner CV
  std::vector<double> C_grid = {0.3, 3.0, 30.0};
  int inner_folds = 3;
  /// Repeats of the inner k-fold cross-validation (inner_splits): repeat 0 is the contiguous
  /// split, every further repeat a seeded permutation of the training scenes first.
  int inner_repeats = 1;
  /// Passes of the bcfw trainings inside the inner cross-validation (0: `passes`).
  int inner_passes = 0;
  /// Inner-CV score of a candidate: "mean" (the mean over inner test sets of their accuracy)
  /// or "pooled" (correct / total over every inner test node of every repeat).
  std::string selection_score = "mean";
  /// bcfw: the inner CV trains each split's C grid in ascending order, every C after the first
  /// warm-started from the previous C's dual point (BcfwState, rescaled) and trained for
  /// `path_passes` passes (0: the inner passes). Cheaper C paths for larger grids.
  bool warm_path = false;
  int path_passes = 0;
  /// Final model of a fold: "selected" (trained at the C chosen by the inner CV) or "average"
  /// (no inner CV: the models trained at every C of C_grid on all training scenes, their
  /// weights averaged; the scores are linear in w, so this is one linear model whose energy
  /// is the mean of the candidates' energies).
  std::string final_model = "selected";
  /// The inner CV also scores, per split, the average of the grid's models (their weights'
  /// mean: no extra training); when it wins, Selection::C and FoldReport::C are 0 and the
  /// fold's final model is the average of the grid's models trained on all training scenes.
  bool average_candidate = false;
  /// Folds trained and tested concurrently (each then selects C on one thread); 1: serial.
  /// MIP test inference always runs the folds serially (GLPK is not re-entrant).
  int fold_threads = 2;
  /// Bin raw node features per fold on the training scenes (when the dataset has raw node
  /// features); false: use the dataset's given binned columns.
  bool rebin_nodes = true;
  /// Scales of the node binning when re-binning (fit_binning with several scales: merged
  /// thresholds); empty: the dataset's single scale (10 for Cornell, the paper's).
  std::vector<int> node_bins;
  /// Non-empty: the node binning is one scale from this list, chosen by the inner
  /// cross-validation jointly with C when there are several (the pair with the best inner
  /// accuracy wins, the first in grid order on ties). Overrides node_bins.
  std::vector<int> node_bins_grid;
  /// Associative edge columns = dataset.num_assoc_edge_features * this (the Cornell files give A
  /// in raw edge features; each is 10 binned columns).
  int assoc_columns_per_feature = 10;
  /// >= 0: the number of leading binned edge columns that are (object-)associative, overriding
  /// the dataset's A * assoc_columns_per_feature (see docs/learning.md, "Edge columns").
  int assoc_edge_columns = -1;
  /// > 0: Model::edge_scale (1: the paper's Psi, node and edge features on the same scale);
  /// 0: nodes / edges of the training scenes (session 1's default).
  double edge_scale = 1.0;
  double mip_time_limit_seconds = 60.0;
  /// Context models: first train node_only (C = node_only_C, or chosen from C_grid by inner CV
  /// on the same training scenes), then train the context model regularised towards that
  /// solution (TrainParams::prior) and starting from it. Not the paper's objective: a named
  /// option that lets the cutting plane spend its iterations on the edge weights.
  bool init_from_node_only = false;
  double node_only_C = 0.0;
  /// "ssvm": 1-slack cutting plane (train_ssvm, the paper's); "bcfw": block-coordinate
  /// Frank-Wolfe on the same objective (train_bcfw), `passes` passes over the examples.
  std::string trainer = "ssvm";
  int passes = 100;
  bool exact_oracle = false;       ///< bcfw: exact one-label loss-augmented inference
  double oracle_time_limit = 2.0;  ///< bcfw: seconds per exact oracle call
  long long oracle_max_nodes = 0;  ///< bcfw: branch-and-bound nodes per exact oracle call
  int cache_size = 8;              ///< bcfw: cached corners per example (BcfwParams::cache_size)
  int cache_passes = 5;            ///< bcfw: cached-corner passes after each oracle pass
  TrainParams train;
  /// "mrf": the structural-SVM model of `variant`; "gbt": node_only by boosted trees on the raw
  /// node features (eval/boosted_node_model.hpp), depth and rounds by inner CV.
  std::string node_model = "mrf";
  /// Stacking: the MRF's raw node features are extended with the boosted trees' K class
  /// log-probabilities (out-of-fold on the training scenes, from the model of all training
  /// scenes on the test scenes), then binned per fold like the other raw features.
  bool stack_boosted = false;
  /// With stack_boosted: the K log-probabilities (clamped at log 1e-6) enter the MRF as
  /// real-valued node inputs (FeatureSpec::node_real_features) instead of being binned.
  bool stack_boosted_real = false;
  /// With stack_boosted: the MRF's node inputs are the K stacked scores only (binned, and also
  /// real-valued with stack_boosted_real); the raw node features enter only through the trees.
  bool stack_boosted_only = false;
  /// Stacked context (Kou & Cohen 2007; implies stack_boosted for MRF variants, and with
  /// node_model gbt gives the context-aware node-only classifier): a level-2 boosted-tree node
  /// model on the raw node features, the node's level-1 out-of-fold log-probabilities and the
  /// mean / max over its graph neighbours of their level-1 class probabilities (and the
  /// neighbour count); its out-of-fold log-probabilities are the stacked columns.
  bool stack_context = false;
  /// >= 0: the raw edge feature (block of bins_per_feature binned columns) holding the signed
  /// vertical displacement c_iz - c_jz (home: 37, the paper's E4); the neighbour aggregates are
  /// then also split into neighbours above and below. -1: no split.
  int context_vertical_feature = -1;
  /// Stacking (and stacked context): how the scenes outside the training set (the test scenes,
  /// and each nested inner split's test scenes) get their stacked columns. "refit": the trees
  /// refitted on all the training scenes at the chosen depth and rounds (sessions 4-5).
  /// "committee": no refit; the mean of the class probabilities of the inner-fold trees that
  /// produced the training scenes' out-of-fold columns (then the log, as for the training
  /// columns), so training and test columns come from the same models.
  std::string stack_test_scores = "refit";
  /// Stacked pairwise scores (eval/boosted_edge_model.hpp; an MRF variant with edges, refit test
  /// scores): boosted trees on the training scenes' edges predict whether the ends are parts of
  /// one object; their out-of-fold log-odds, binned per fold, become bins_per_feature more
  /// object-associative edge columns (after the leading assoc_edge_columns). The trees' grid,
  /// base parameters and inner folds are `edge_boosted`'s (not `boosted`'s). Nested like
  /// stack_boosted inside the C selection.
  bool stack_edge_boosted = false;
  /// The edge trees of stack_edge_boosted: the node trees' base parameters and inner folds, a
  /// grid of smaller round counts (chosen on training scenes only: docs/learning.md, "Stacked
  /// edge scores").
  BoostedNodeParams edge_boosted = [] {
    BoostedNodeParams b;
    b.rounds_grid = {25, 50, 100, 200};
    return b;
  }();
  /// With stack_edge_boosted: where the stacked edge columns go. "associative": right after the
  /// leading assoc_edge_columns, counted among them (parsimon: object-associative);
  /// "non_associative": after every edge column (parsimon: the non-associative group).
  std::string stack_edge_block = "associative";
  BoostedNodeParams boosted;
};

struct FoldReport {
  int fold = 0;
  double C = 0.0;
  std::vector<std::pair<double, double>> c_scores;  ///< (C, inner-CV accuracy)
  std::vector<int> c_scores_bins;  ///< node bins of each c_scores entry (0: the default)
  std::vector<int> node_bins;      ///< node binning scales used by the final model
  double train_seconds = 0.0;      ///< C selection plus the final training
  double fit_seconds = 0.0;        ///< the final training at the chosen C alone
  int iterations = 0;
  bool converged = false;
  Metrics metrics;       ///< with params.inference
  Metrics metrics_qpbo;  ///< QPBO, rounded to one label per node
  std::vector<double> inference_ms;
  int optimal = 0;  ///< test scenes solved to proven optimality
  int scenes = 0;
  /// Boosted trees (node_model gbt or stack_boosted): the chosen depth and rounds, and the
  /// inner-CV accuracy of every candidate as (depth, rounds, accuracy).
  int boosted_depth = 0, boosted_rounds = 0;
  std::vector<std::array<double, 3>> boosted_scores;
  /// stack_context: the level-2 model's chosen depth and rounds and its inner-CV candidates.
  int context_depth = 0, context_rounds = 0;
  std::vector<std::array<double, 3>> context_scores;
  /// stack_edge_boosted: the edge trees' chosen depth and rounds, every candidate's pooled
  /// out-of-fold log loss as (depth, rounds, log loss), and the base rate's log loss.
  int edge_depth = 0, edge_rounds = 0;
  std::vector<std::array<double, 3>> edge_scores;
  double edge_prior_log_loss = 0.0;
};

struct ExperimentReport {
  std::string variant, features, inference_method;
  Metrics metrics;       ///< averaged over folds
  Metrics metrics_qpbo;  ///< averaged over folds
  std::vector<FoldReport> folds;
  double train_seconds = 0.0;  ///< total over folds, including C selection
  double wall_seconds = 0.0;   ///< wall time of the whole run (folds may run concurrently)
  double median_ms = 0.0, max_ms = 0.0;
  bool all_optimal = true;
};

/// A copy of the scene without nodes whose label is -1 (and the edges touching them).
SegmentScene drop_unlabelled(const SegmentScene& scene);

/// The number of leading (object-)associative edge columns of a dataset with `edge_columns`
/// edge columns: params.assoc_edge_columns when >= 0, else the dataset's A times
/// params.assoc_columns_per_feature, at most edge_columns. The one place this rule is written.
int default_assoc_edge_columns(const SegmentDataset& dataset, const ExperimentParams& params,
                               int edge_columns);

/// The published folds when there are `k` of them, else k contiguous groups in scene order.
std::vector<Fold> make_folds(const SegmentDataset& dataset, int k);

/// An untrained model for training on `train` scenes of the dataset: feature subset, node
/// binning fitted on those scenes only, clique layout, edge_scale from params.edge_scale.
Model make_fold_model(const SegmentDataset& dataset, const std::vector<int>& train,
                      const ExperimentParams& params);

/// Trains on `train` scenes (unlabelled nodes removed) at C.
/// bcfw only: starts from `warm` (see BcfwParams::warm_start) and stores the final dual point
/// in `state` when they are set.
Model train_on(const SegmentDataset& dataset, const std::vector<int>& train,
               const ExperimentParams& params, double C, TrainResult* record = nullptr,
               const BcfwState* warm = nullptr, BcfwState* state = nullptr);

/// One label per node by `method` ("mip", "exact", "qpbo" = QPBO then rounded). Sets the
/// solver's milliseconds and whether it proved optimality.
std::vector<int> predict_labels(const Model& model, const SegmentScene& scene,
                                const std::string& method, double mip_time_limit,
                                double* ms = nullptr, bool* optimal = nullptr);

/// N x K attribute (or class) indicators by QPBO without the one-label constraint.
Eigen::MatrixXd predict_multilabel(const Model& model, const SegmentScene& scene);

/// What the inner cross-validation chose, and the inner accuracy of every candidate.
struct Selection {
  double C = 0.0;
  std::vector<int> node_bins;  ///< empty: params.node_bins
  struct Candidate {
    double C = 0.0;     ///< 0: the average of the grid's models (average_candidate)
    int node_bins = 0;  ///< 0: params.node_bins
    double accuracy = 0.0;
  };
  std::vector<Candidate> candidates;
};

/// The inner cross-validation's splits of `train` (scene indices): `repeats` times `k` folds,
/// repeat-major. Repeat 0 is k contiguous groups in the given order; repeat r >= 1 permutes the
/// scenes first by a Fisher-Yates shuffle driven by std::mt19937_64 seeded with r (the same on
/// every platform). Each repeat puts every scene in exactly one inner test set. Depends on
/// `train` alone (never on other scenes of the dataset).
std::vector<Fold> inner_splits(const std::vector<int>& train, int k, int repeats);

/// Chooses C (from params.C_grid, or params.C when > 0) and, when params.node_bins_grid has
/// several values, the node binning scale, by inner cross-validation on `train` only.
/// split_dataset (optional): the dataset each inner split trains and scores on, built from the
/// split (nested stacking: the stacked columns recomputed from the split's training scenes);
/// unset, every split uses `dataset`.
Selection select_hyperparameters(
    const SegmentDataset& dataset, const std::vector<int>& train, const ExperimentParams& params,
    const std::function<SegmentDataset(const Fold&)>& split_dataset = {});

/// Chooses C from params.C_grid by inner cross-validation on `train` only (node binning as
/// params.node_bins).
double select_C(const SegmentDataset& dataset, const std::vector<int>& train,
                const ExperimentParams& params, std::vector<std::pair<double, double>>* scores);

/// The whole k-fold experiment.
ExperimentReport run_experiment(const SegmentDataset& dataset, const ExperimentParams& params);

}  // namespace scenelab
