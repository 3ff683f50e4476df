// Precision and recall as the paper's "Object Labeling Results" section defines them: per class
// precision(k) = |pred(k) and gt(k)| / |pred(k)|, recall(k) = |pred(k) and gt(k)| / |gt(k)|;
// macro = mean over classes, micro = pooled counts. With one label per node, micro P = micro R =
// accuracy. Also the confusion matrix, and the same figures over multi-label indicators.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace scenelab {

struct ClassMetrics {
  int predicted = 0;       ///< |{i : pred_i(k)}|
  int truth = 0;           ///< |{i : gt_i(k)}|
  int correct = 0;         ///< |{i : pred_i(k) and gt_i(k)}|
  double precision = 0.0;  ///< percent; 0 when nothing was predicted as k
  double recall = 0.0;     ///< percent; 0 when k does not occur
};

/// Figures in percent. Macro precision averages over the classes predicted at least once and
/// macro recall over the classes that occur (a class with no prediction has no defined
/// precision; this reproduces the paper's max_class row: macro P = micro P, macro R = 100/K).
struct Metrics {
  double micro_precision = 0.0;
  double micro_recall = 0.0;
  double macro_precision = 0.0;
  double macro_recall = 0.0;
  std::vector<ClassMetrics> per_class;
  Eigen::MatrixXi confusion;  ///< K x K, row = truth, column = prediction (single-label only)
  int num_nodes = 0;
};

/// Single label per node: truth[i] and predicted[i] in 0..K-1 (predicted may be -1: no label;
/// nodes with truth -1 are skipped).
Metrics compute_metrics(const std::vector<int>& truth, const std::vector<int>& predicted, int K);

/// Multi-label: 0/1 indicator matrices N x K (values >= 0.5 count as predicted).
Metrics compute_multilabel_metrics(const Eigen::MatrixXd& truth, const Eigen::MatrixXd& predicted);

/// Mean of each figure over folds (the paper averages across folds); per_class and confusion are
/// pooled counts over folds with precision and recall from the pooled counts.
Metrics average_over_folds(const std::vector<Metrics>& folds);

}  // namespace scenelab

#include "scenelab/eval/detail/metrics_impl.hpp"
