// The boosted-tree node model in the k-fold experiments: node rows of the training scenes,
// depth and rounds chosen by inner cross-validation on the training scenes only, the
// node-only fold (`--node-model gbt`) and stacking (`--stack-gbt`): out-of-fold class
// log-probabilities appended to the MRF's raw node features.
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

/// A copy of `dataset` in which the scenes of `fold` get K more raw node columns: the class
/// log-probabilities of the boosted trees (out-of-fold for the training scenes, from the model
/// of all training scenes for the test scenes). The test scenes take no part in any fit.
/// `report` (optional) receives the boosted selection. Throws InvalidArgument when the dataset
/// has no raw node features to extend.
SegmentDataset stack_boosted_scores(const SegmentDataset& dataset, const Fold& fold,
                                    const ExperimentParams& params, FoldReport* report = nullptr);

/// One fold of the boosted-trees node-only model: selection, fit, argmax per test node.
FoldReport run_boosted_node_fold(const SegmentDataset& dataset, const Fold& fold,
                                 const ExperimentParams& params);

/// Throws InvalidArgument when node_model / stack_boosted / the boosted grids do not fit the
/// rest of params (gbt needs node_only over classes; stacking an MRF variant over classes with
/// per-fold binning; grids non-empty and positive).
void check_boosted_options(const ExperimentParams& params);

}  // namespace scenelab
