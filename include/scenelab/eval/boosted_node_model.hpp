// The boosted-tree node model in the k-fold experiments: node rows of the training scenes,
// depth and rounds chosen by inner cross-validation on the training scenes only, the
// node-only fold (`--node-model gbt`), stacking (`--stack-gbt`: out-of-fold class
// log-probabilities appended to the MRF's raw node features) and stacked context
// (`--stack-context`: a level-2 model on the neighbours' level-1 probabilities).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "scenelab/eval/experiment.hpp"
#include "scenelab/learning/boosted_trees.hpp"

namespace scenelab {

/// Node rows of some scenes as the boosted trees see them: the selected raw node features
/// (params.features), labels, and where each scene's rows start.
struct NodeRows {
  Eigen::MatrixXd x;
  std::vector<int> labels;       ///< -1 for nodes outside the classes (only with all_nodes)
  std::vector<int> scene_start;  ///< scenes.size() + 1 offsets into the rows
};

/// The rows of `scenes` (indices into dataset.scenes). labelled_only: drop nodes with label -1
/// (training and scoring the test metrics); otherwise every node, in scene order (the rows a
/// stacked scene needs). Raw features: raw_node_features when present, else node_features.
NodeRows node_rows(const SegmentDataset& dataset, const std::vector<int>& scenes,
                   const ExperimentParams& params, bool labelled_only);

/// What the inner cross-validation of the boosted trees chose on the training scenes.
struct BoostedSelection {
  int max_depth = 0, rounds = 0;
  struct Candidate {
    int max_depth = 0, rounds = 0;
    double accuracy = 0.0;  ///< pooled over the out-of-fold predictions of the training nodes
  };
  std::vector<Candidate> candidates;  ///< depth-major, rounds ascending
  /// Per training scene (in `train` order), every node's class log-probabilities from the inner
  /// model that did not see that scene, at the chosen depth and rounds.
  std::vector<Eigen::MatrixXd> out_of_fold_log_proba;
};

/// Inner K-fold (params.boosted.inner_folds contiguous groups of `train`) over the grid of
/// params.boosted; ties go to the first candidate in grid order. Uses the training scenes only.
BoostedSelection select_boosted_trees(const SegmentDataset& dataset, const std::vector<int>& train,
                                      const ExperimentParams& params);

/// The boosted trees trained on every labelled node of `train` at the given depth and rounds.
BoostedTrees fit_boosted_node_model(const SegmentDataset& dataset, const std::vector<int>& train,
                                    const ExperimentParams& params, int max_depth, int rounds);

/// The depth and rounds of the stacked trees: level 1, and level 2 (context_*; 0 without
/// stack_context).
struct StackChoice {
  int depth = 0, rounds = 0, context_depth = 0, context_rounds = 0;
};

/// The committee's class log-probabilities of the rows `x`: per entry, the log of the mean over
/// `models` of their class probabilities after `rounds` rounds (a log-mean-exp of their
/// log-probabilities, computed stably, so every row's probabilities still sum to 1). The mean is
/// over probabilities, not log-probabilities: the mixture is itself a distribution like each
/// member's, and one member's near-zero probability does not veto a class. Throws
/// InvalidArgument for an empty committee.
Eigen::MatrixXd committee_log_proba(const std::vector<BoostedTrees>& models,
                                    const Eigen::MatrixXd& x, int rounds);

/// The level-2 (stacked context) inputs of one scene's nodes, one row per node: `x` (the node's
/// own raw features), its level-1 log-probabilities `level1_log_proba` (N x K), then over its
/// graph neighbours j (the other endpoint of any edge of the scene, each neighbour once) the
/// per-class mean and the per-class max of exp(level-1 log-probability of j) (0 without
/// neighbours), and the neighbour count. With vertical_feature v >= 0 (binned edge features:
/// raw feature v = columns v * bins .. v * bins + bins - 1, cumulative indicators of the signed
/// vertical displacement c_iz - c_jz): the same mean, max and count again over the neighbours
/// above (indicator count of edge (i, j) > bins / 2, i.e. c_iz < c_jz) and below (< bins / 2);
/// an edge listed only as (j, i) counts bins - its count. Columns: F + K + 2K + 1 (+ 2 (2K + 1)).
Eigen::MatrixXd context_features(const SegmentScene& scene, const Eigen::MatrixXd& x,
                                 const Eigen::MatrixXd& level1_log_proba, int vertical_feature,
                                 int bins);

/// The stacked scores of one split of the scenes: per scene of `train` (out of fold) and of
/// `test` (the models of all of `train`; with params.stack_test_scores "committee" the
/// committee_log_proba of the inner-fold models that scored `train`), every node's K class
/// log-probabilities: level 1's, or with params.stack_context level 2's (its inputs: level 1's
/// out-of-fold scores on `train`, level 1's full model, or committee, on `test`). Depth and
/// rounds by the inner CV of each level on `train`, or `fixed` (then no selection). Nothing of
/// `test` enters any fit.
struct StackedScores {
  StackChoice choice;
  BoostedSelection level1, level2;  ///< candidates of the selections (empty when fixed)
  std::vector<Eigen::MatrixXd> train, test;
};
StackedScores stacked_scores(const SegmentDataset& dataset, const std::vector<int>& train,
                             const std::vector<int>& test, const ExperimentParams& params,
                             const StackChoice* fixed = nullptr);

/// A copy of `dataset` in which the scenes of `fold` get K more raw node columns: the class
/// log-probabilities of stacked_scores (out-of-fold for the training scenes, from the models
/// of all training scenes, or their committee, for the test scenes). The test scenes take no part
/// in any fit. `report` (optional) receives the boosted selections; `fixed` skips them (the nested
/// inner folds of the C selection reuse the outer fold's choice). Throws InvalidArgument when the
/// dataset has no raw node features to extend.
SegmentDataset stack_boosted_scores(const SegmentDataset& dataset, const Fold& fold,
                                    const ExperimentParams& params, FoldReport* report = nullptr,
                                    const StackChoice* fixed = nullptr);

/// One fold of the boosted-trees node-only model: selection, fit, argmax per test node (with
/// params.stack_context: the argmax of the level-2 model's scores).
FoldReport run_boosted_node_fold(const SegmentDataset& dataset, const Fold& fold,
                                 const ExperimentParams& params);

/// Throws InvalidArgument when node_model / stack_boosted / the boosted grids do not fit the
/// rest of params (gbt needs node_only over classes; stacking an MRF variant over classes with
/// per-fold binning; grids non-empty and positive; stack_test_scores refit or committee, and
/// committee only where stacked scores are computed: stacking, or stack_context).
void check_boosted_options(const ExperimentParams& params);

}  // namespace scenelab
