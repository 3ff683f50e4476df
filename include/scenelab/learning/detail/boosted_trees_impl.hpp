// Inline part of learning/boosted_trees.hpp: tree evaluation, staged class scores and the
// softmax. The fitting (histograms, split search, boosting loop) is in
// src/learning/boosted_trees.cpp.
#pragma once

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "scenelab/core/error.hpp"

namespace scenelab {

inline double RegressionTree::evaluate(const double* x, Eigen::Index stride) const {
  int n = 0;
  while (nodes[static_cast<std::size_t>(n)].feature >= 0) {
    const Node& node = nodes[static_cast<std::size_t>(n)];
    n = x[node.feature * stride] <= node.threshold ? node.left : node.right;
  }
  return nodes[static_cast<std::size_t>(n)].value;
}

inline Eigen::MatrixXd BoostedTrees::decision_function(const Eigen::MatrixXd& x, int rounds) const {
  if (x.cols() != num_features_)
    throw InvalidArgument("boosted trees: input has " + std::to_string(x.cols()) +
                          " features, the model was fitted on " + std::to_string(num_features_));
  if (rounds < 0) rounds = num_rounds();
  if (rounds > num_rounds())
    throw InvalidArgument("boosted trees: " + std::to_string(rounds) +
                          " rounds asked, the model has " + std::to_string(num_rounds()));
  const int K = num_classes();
  Eigen::MatrixXd f(x.rows(), K);
  for (Eigen::Index r = 0; r < x.rows(); ++r) f.row(r) = init_.transpose();
  // Column-major x: feature c of row r is at data()[r + c * rows].
  for (int t = 0; t < rounds; ++t)
    for (int k = 0; k < K; ++k) {
      const RegressionTree& tree = trees_[static_cast<std::size_t>(t)][static_cast<std::size_t>(k)];
      for (Eigen::Index r = 0; r < x.rows(); ++r) f(r, k) += tree.evaluate(x.data() + r, x.rows());
    }
  return f;
}

inline Eigen::MatrixXd BoostedTrees::predict_log_proba(const Eigen::MatrixXd& x, int rounds) const {
  Eigen::MatrixXd f = decision_function(x, rounds);
  for (Eigen::Index r = 0; r < f.rows(); ++r) {
    const double m = f.row(r).maxCoeff();
    const double lse = m + std::log((f.row(r).array() - m).exp().sum());
    f.row(r).array() -= lse;
  }
  return f;
}

inline Eigen::MatrixXd BoostedTrees::predict_proba(const Eigen::MatrixXd& x, int rounds) const {
  Eigen::MatrixXd p = predict_log_proba(x, rounds).array().exp().matrix();
  for (Eigen::Index r = 0; r < p.rows(); ++r) p.row(r) /= p.row(r).sum();
  return p;
}

inline std::vector<int> BoostedTrees::predict(const Eigen::MatrixXd& x, int rounds) const {
  const Eigen::MatrixXd f = decision_function(x, rounds);
  std::vector<int> out(static_cast<std::size_t>(f.rows()));
  for (Eigen::Index r = 0; r < f.rows(); ++r) {
    Eigen::Index k = 0;
    f.row(r).maxCoeff(&k);
    out[static_cast<std::size_t>(r)] = static_cast<int>(k);
  }
  return out;
}

inline void check_boosted_trees_params(const BoostedTreesParams& p) {
  auto bad = [](const std::string& field, const std::string& range, double v) {
    std::ostringstream value;
    value << v;
    throw InvalidArgument("boosted trees: " + field + " = " + value.str() + " outside " + range);
  };
  if (p.rounds < 1) bad("rounds", ">= 1", p.rounds);
  if (p.max_depth < 1 || p.max_depth > 16) bad("max_depth", "1..16", p.max_depth);
  if (!(p.learning_rate > 0.0 && p.learning_rate <= 1.0))
    bad("learning_rate", "(0, 1]", p.learning_rate);
  if (!(p.row_subsample > 0.0 && p.row_subsample <= 1.0))
    bad("row_subsample", "(0, 1]", p.row_subsample);
  if (!(p.column_subsample > 0.0 && p.column_subsample <= 1.0))
    bad("column_subsample", "(0, 1]", p.column_subsample);
  if (p.min_samples_leaf < 1) bad("min_samples_leaf", ">= 1", p.min_samples_leaf);
  if (!(p.min_child_hessian >= 0.0) || !std::isfinite(p.min_child_hessian))
    bad("min_child_hessian", ">= 0", p.min_child_hessian);
  if (!(p.l2 >= 0.0) || !std::isfinite(p.l2)) bad("l2", ">= 0", p.l2);
  if (p.max_bins < 2 || p.max_bins > 65535) bad("max_bins", "2..65535", p.max_bins);
}

}  // namespace scenelab
