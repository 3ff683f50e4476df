// Stacked pairwise scores (`--stack-edge-gbt`, session 7): a boosted-tree edge model that
// predicts whether the two ends of an edge are parts of one object (LabelSet::same_object, the
// object-associative relation), fitted on the training scenes' edges only; its out-of-fold
// log-odds, binned per fold, become extra object-associative edge columns of the MRF.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "scenelab/eval/experiment.hpp"
#include "scenelab/learning/boosted_trees.hpp"

namespace scenelab {

/// One scene's directed edges as the edge trees see them, one row per edge (scene order): the
/// edge's raw features (binned edge files: per raw feature the number of its cumulative
/// indicators that are set, an ordinal value carrying the same information as the indicators;
/// otherwise the edge columns as they are), then the raw node features of end i, then those of
/// end j. target: 1 when the ends' labels are parts of one object (same_object, same class
/// included), 0 otherwise, -1 when an end is outside the classes.
struct EdgeRows {
  Eigen::MatrixXd x;
  std::vector<int> target;
};

/// The rows of scene `s` of the dataset. Throws InvalidArgument when the scene has no edge
/// features or no raw node features.
EdgeRows edge_rows(const SegmentDataset& dataset, int s);

/// What the inner cross-validation of the edge trees chose on the training scenes.
struct EdgeSelection {
  int max_depth = 0, rounds = 0;
  struct Candidate {
    int max_depth = 0, rounds = 0;
    double log_loss = 0.0;  ///< mean over the out-of-fold predictions of the labelled edges
  };
  std::vector<Candidate> candidates;  ///< depth-major, rounds ascending
  double prior_log_loss = 0.0;        ///< of the training edges' base rate (for reference)
};

/// The depth and rounds of the stacked edge trees.
struct EdgeStackChoice {
  int depth = 0, rounds = 0;
};

/// The edge trees (binary softmax) fitted on every labelled edge of the scenes `train`.
BoostedTrees fit_boosted_edge_model(const SegmentDataset& dataset, const std::vector<int>& train,
                                    const ExperimentParams& params, int max_depth, int rounds);

/// log p(same object) - log p(not) per row of `x` after `rounds` rounds (-1: all).
Eigen::VectorXd edge_log_odds(const BoostedTrees& model, const Eigen::MatrixXd& x, int rounds = -1);

/// The stacked edge scores of one split of the scenes: per scene of `train`, its edges'
/// out-of-fold log-odds (params.edge_boosted.inner_folds contiguous groups of `train`; depth and
/// rounds from params.edge_boosted's grids by the lowest pooled out-of-fold log loss, ties to the
/// first, or `fixed`), per scene of `test` the log-odds of the trees fitted on all of `train`.
/// Nothing of `test` enters any fit.
struct EdgeStackedScores {
  EdgeStackChoice choice;
  EdgeSelection selection;  ///< candidates (one when fixed)
  std::vector<Eigen::VectorXd> train, test;
};
EdgeStackedScores stacked_edge_scores(const SegmentDataset& dataset, const std::vector<int>& train,
                                      const std::vector<int>& test, const ExperimentParams& params,
                                      const EdgeStackChoice* fixed = nullptr);

/// The leading (object-)associative edge columns the MRF gets from `params` on this dataset
/// (default_assoc_edge_columns over the first scene's edge columns).
int assoc_edge_columns_of(const SegmentDataset& dataset, const ExperimentParams& params);

/// `params` for the MRF trained on a dataset from stack_edge_scores: assoc_edge_columns made
/// explicit, and with stack_edge_block "associative" the inserted columns counted among them
/// (+ bins_per_feature).
ExperimentParams edge_stacked_params(const SegmentDataset& dataset, const ExperimentParams& params);

/// A copy of `into` whose scenes get bins_per_feature more edge columns right after the leading
/// assoc_edge_columns_of(inputs, params) ones (stack_edge_block "non_associative": after the
/// last edge column): the cumulative indicators (value <= threshold,
/// thresholds by fit_binning on the training scenes' out-of-fold log-odds) of stacked_edge_scores
/// computed on `inputs` (out of fold for fold.train, from the trees of all fold.train for
/// fold.test). Scenes in neither part get the training edges' prior log-odds (they never enter a
/// fit or a score). `inputs` and `into` have the same scenes and edges (into may carry stacked
/// node columns). `report` receives the selection; `fixed` skips it (nested inner splits).
SegmentDataset stack_edge_scores(const SegmentDataset& inputs, SegmentDataset into,
                                 const Fold& fold, const ExperimentParams& params,
                                 FoldReport* report = nullptr,
                                 const EdgeStackChoice* fixed = nullptr);

}  // namespace scenelab
