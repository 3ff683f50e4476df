// Inline definitions for metrics.hpp.
#pragma once

#include <string>

#include "scenelab/core/error.hpp"

namespace scenelab {
namespace detail {

inline void finish_metrics(Metrics& m) {
  long pred = 0, truth = 0, correct = 0;
  double mp = 0.0, mr = 0.0;
  int np = 0, nr = 0;
  for (auto& c : m.per_class) {
    c.precision = c.predicted ? 100.0 * c.correct / c.predicted : 0.0;
    c.recall = c.truth ? 100.0 * c.correct / c.truth : 0.0;
    pred += c.predicted;
    truth += c.truth;
    correct += c.correct;
    if (c.predicted) {
      mp += c.precision;
      ++np;
    }
    if (c.truth) {
      mr += c.recall;
      ++nr;
    }
  }
  m.micro_precision = pred ? 100.0 * correct / pred : 0.0;
  m.micro_recall = truth ? 100.0 * correct / truth : 0.0;
  m.macro_precision = np ? mp / np : 0.0;
  m.macro_recall = nr ? mr / nr : 0.0;
}

}  // namespace detail

inline Metrics compute_metrics(const std::vector<int>& truth, const std::vector<int>& predicted,
                               int K) {
  if (truth.size() != predicted.size())
    throw InvalidArgument("truth has " + std::to_string(truth.size()) + " nodes, prediction " +
                          std::to_string(predicted.size()));
  Metrics m;
  m.per_class.resize(static_cast<std::size_t>(K));
  m.confusion = Eigen::MatrixXi::Zero(K, K);
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const int t = truth[i], p = predicted[i];
    if (t < 0) continue;
    if (t >= K || p >= K || p < -1)
      throw InvalidArgument("label outside 0.." + std::to_string(K - 1),
                            "node " + std::to_string(i));
    ++m.num_nodes;
    ++m.per_class[static_cast<std::size_t>(t)].truth;
    if (p >= 0) {
      ++m.per_class[static_cast<std::size_t>(p)].predicted;
      ++m.confusion(t, p);
      if (p == t) ++m.per_class[static_cast<std::size_t>(t)].correct;
    }
  }
  detail::finish_metrics(m);
  return m;
}

inline Metrics compute_multilabel_metrics(const Eigen::MatrixXd& truth,
                                          const Eigen::MatrixXd& predicted) {
  if (truth.rows() != predicted.rows() || truth.cols() != predicted.cols())
    throw InvalidArgument("truth and prediction differ in size");
  Metrics m;
  const Eigen::Index K = truth.cols();
  m.per_class.resize(static_cast<std::size_t>(K));
  m.num_nodes = static_cast<int>(truth.rows());
  for (Eigen::Index i = 0; i < truth.rows(); ++i)
    for (Eigen::Index k = 0; k < K; ++k) {
      const bool t = truth(i, k) >= 0.5, p = predicted(i, k) >= 0.5;
      auto& c = m.per_class[static_cast<std::size_t>(k)];
      c.truth += t;
      c.predicted += p;
      c.correct += t && p;
    }
  detail::finish_metrics(m);
  return m;
}

inline Metrics average_over_folds(const std::vector<Metrics>& folds) {
  Metrics out;
  if (folds.empty()) return out;
  const std::size_t K = folds[0].per_class.size();
  out.per_class.resize(K);
  if (folds[0].confusion.size())
    out.confusion = Eigen::MatrixXi::Zero(folds[0].confusion.rows(), folds[0].confusion.cols());
  for (const auto& f : folds) {
    out.micro_precision += f.micro_precision / folds.size();
    out.micro_recall += f.micro_recall / folds.size();
    out.macro_precision += f.macro_precision / folds.size();
    out.macro_recall += f.macro_recall / folds.size();
    out.num_nodes += f.num_nodes;
    for (std::size_t k = 0; k < K && k < f.per_class.size(); ++k) {
      out.per_class[k].predicted += f.per_class[k].predicted;
      out.per_class[k].truth += f.per_class[k].truth;
      out.per_class[k].correct += f.per_class[k].correct;
    }
    if (out.confusion.size() && f.confusion.size() == out.confusion.size())
      out.confusion += f.confusion;
  }
  for (auto& c : out.per_class) {
    c.precision = c.predicted ? 100.0 * c.correct / c.predicted : 0.0;
    c.recall = c.truth ? 100.0 * c.correct / c.truth : 0.0;
  }
  return out;
}

}  // namespace scenelab
