// Gradient-boosted decision trees for multiclass node classification (softmax / log loss,
// second-order leaf values, shallow trees on histogram-quantised raw features, shrinkage and
// seeded row / column subsampling). Written for scenelab; a strong nonlinear node model that
// eval/ uses as a node-only baseline and as stacked node features of the MRF.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace scenelab {

/// Hyperparameters of fit_boosted_trees. Every field is checked (InvalidArgument).
struct BoostedTreesParams {
  int rounds = 200;                 ///< boosting rounds; each adds one tree per class
  int max_depth = 3;                ///< depth of every tree (1: stumps)
  double learning_rate = 0.1;       ///< shrinkage of each tree's leaf values, in (0, 1]
  double row_subsample = 0.8;       ///< fraction of rows each round's trees see, in (0, 1]
  double column_subsample = 0.8;    ///< fraction of features each tree may split on, in (0, 1]
  int min_samples_leaf = 2;         ///< rows in every leaf, >= 1
  double min_child_hessian = 1e-3;  ///< summed p(1-p) in every leaf, >= 0
  double l2 = 1.0;                  ///< L2 penalty on leaf values (lambda), >= 0
  int max_bins = 64;                ///< split candidates per feature (quantiles), 2..65535
  std::uint64_t seed = 1;           ///< subsampling; same seed and data give the same model
};

/// One regression tree over raw feature values: internal node n sends x left when
/// x[feature] <= threshold.
struct RegressionTree {
  struct Node {
    int feature = -1;  ///< -1: leaf
    double threshold = 0.0;
    int left = -1, right = -1;
    double value = 0.0;  ///< leaf value (already multiplied by the learning rate)
  };
  std::vector<Node> nodes;  ///< nodes[0] is the root

  double evaluate(const double* x, Eigen::Index stride) const;
};

/// A fitted multiclass model: init scores plus, per round, one tree per class. Class scores are
/// F_k(x) = init_k + sum_t tree_{t,k}(x); probabilities are softmax(F).
class BoostedTrees {
 public:
  int num_classes() const { return static_cast<int>(init_.size()); }
  int num_features() const { return num_features_; }
  int num_rounds() const { return static_cast<int>(trees_.size()); }

  /// rows x K class scores F after the first `rounds` rounds (-1: all). Throws InvalidArgument
  /// when the column count differs from the training data or rounds exceeds num_rounds().
  Eigen::MatrixXd decision_function(const Eigen::MatrixXd& x, int rounds = -1) const;
  /// rows x K softmax probabilities (every row sums to 1).
  Eigen::MatrixXd predict_proba(const Eigen::MatrixXd& x, int rounds = -1) const;
  /// rows x K log-probabilities (log-softmax of the scores, computed stably).
  Eigen::MatrixXd predict_log_proba(const Eigen::MatrixXd& x, int rounds = -1) const;
  /// Argmax class per row (the first on ties).
  std::vector<int> predict(const Eigen::MatrixXd& x, int rounds = -1) const;

  /// The trees of round t (one per class); for inspection and tests.
  const std::vector<RegressionTree>& round(int t) const {
    return trees_[static_cast<std::size_t>(t)];
  }

 private:
  friend BoostedTrees fit_boosted_trees(const Eigen::MatrixXd&, const std::vector<int>&, int,
                                        const BoostedTreesParams&, const std::vector<double>*);
  int num_features_ = 0;
  Eigen::VectorXd init_;
  std::vector<std::vector<RegressionTree>> trees_;
};

/// Fits on the rows of `x` (n x F, finite) with labels in 0..num_classes-1 (every row labelled).
/// `weights` (optional, n positive values) scale each row's gradient and hessian. Deterministic
/// for a given seed. Throws InvalidArgument for bad params, no rows, a label out of range, a
/// size mismatch, non-finite features or weights.
BoostedTrees fit_boosted_trees(const Eigen::MatrixXd& x, const std::vector<int>& labels,
                               int num_classes, const BoostedTreesParams& params,
                               const std::vector<double>* weights = nullptr);

/// Throws InvalidArgument naming the first field of `params` outside its range.
void check_boosted_trees_params(const BoostedTreesParams& params);

}  // namespace scenelab

#include "scenelab/learning/detail/boosted_trees_impl.hpp"
