// Inline definitions for binning.hpp.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>

#include "scenelab/core/error.hpp"

namespace scenelab {

inline Binning fit_binning(const std::vector<const Eigen::MatrixXd*>& raw, int bins) {
  if (bins < 1) throw InvalidArgument("bins must be at least 1, got " + std::to_string(bins));
  long rows = 0;
  long cols = -1;
  for (const auto* m : raw) {
    if (cols >= 0 && m->cols() != cols)
      throw InvalidArgument("feature matrices have " + std::to_string(cols) + " and " +
                            std::to_string(m->cols()) + " columns");
    cols = m->cols();
    rows += m->rows();
  }
  if (rows == 0 || cols < 0) throw InvalidArgument("cannot fit binning on zero rows");
  Binning binning;
  binning.bins_per_feature = bins;
  binning.thresholds.resize(static_cast<std::size_t>(cols));
  std::vector<double> values;
  values.reserve(static_cast<std::size_t>(rows));
  for (long f = 0; f < cols; ++f) {
    values.clear();
    for (const auto* m : raw)
      for (long r = 0; r < m->rows(); ++r) {
        const double v = (*m)(r, f);
        if (!std::isfinite(v))
          throw InvalidArgument("value is not finite",
                                "row " + std::to_string(r) + " feature " + std::to_string(f));
        values.push_back(v);
      }
    std::sort(values.begin(), values.end());
    auto& th = binning.thresholds[static_cast<std::size_t>(f)];
    th.resize(static_cast<std::size_t>(bins));
    for (int b = 0; b < bins; ++b) {
      // rank of the (b+1)/bins quantile; since `value <= threshold` is the test, taking a value
      // of the sample as the threshold keeps every tie on one side.
      long rank = static_cast<long>(std::ceil(static_cast<double>(b + 1) * rows / bins)) - 1;
      rank = std::clamp(rank, 0L, rows - 1);
      th[static_cast<std::size_t>(b)] = values[static_cast<std::size_t>(rank)];
    }
  }
  return binning;
}

inline Binning fit_binning(const Eigen::MatrixXd& raw, int bins) {
  return fit_binning(std::vector<const Eigen::MatrixXd*>{&raw}, bins);
}

inline Binning fit_binning(const std::vector<const Eigen::MatrixXd*>& raw,
                           const std::vector<int>& scales) {
  if (scales.empty()) throw InvalidArgument("multi-resolution binning needs at least one scale");
  Binning merged;
  merged.bins_per_feature = 0;
  for (int bins : scales) {
    const Binning one = fit_binning(raw, bins);
    if (merged.thresholds.empty()) merged.thresholds.resize(one.thresholds.size());
    for (std::size_t f = 0; f < one.thresholds.size(); ++f)
      merged.thresholds[f].insert(merged.thresholds[f].end(), one.thresholds[f].begin(),
                                  one.thresholds[f].end());
    merged.bins_per_feature += bins;
  }
  for (auto& th : merged.thresholds) std::sort(th.begin(), th.end());
  return merged;
}

inline Eigen::MatrixXd apply_binning(const Binning& binning, const Eigen::MatrixXd& raw) {
  if (raw.cols() != binning.num_raw_features())
    throw InvalidArgument("binning fitted on " + std::to_string(binning.num_raw_features()) +
                          " features, input has " + std::to_string(raw.cols()));
  const int n = binning.bins_per_feature;
  Eigen::MatrixXd out(raw.rows(), binning.num_binned_features());
  for (long r = 0; r < raw.rows(); ++r)
    for (int f = 0; f < binning.num_raw_features(); ++f) {
      const auto& th = binning.thresholds[static_cast<std::size_t>(f)];
      for (int b = 0; b < n; ++b)
        out(r, f * n + b) = raw(r, f) <= th[static_cast<std::size_t>(b)] ? 1.0 : 0.0;
    }
  return out;
}

}  // namespace scenelab
