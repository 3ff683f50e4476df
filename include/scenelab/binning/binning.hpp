// Cumulative percentile binning (the paper's feature section): per raw feature, n thresholds at the
// 100i/n-th percentiles of the training values; a value becomes n indicators, indicator b = 1 when
// value <= threshold_b. Thresholds are fitted on training scenes only and saved with the model.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace scenelab {

/// Thresholds of every raw feature, fitted on training data.
struct Binning {
  int bins_per_feature = 10;
  /// thresholds[f][b], nondecreasing in b; the last one is the training maximum.
  std::vector<std::vector<double>> thresholds;

  int num_raw_features() const { return static_cast<int>(thresholds.size()); }
  int num_binned_features() const { return num_raw_features() * bins_per_feature; }
  bool empty() const { return thresholds.empty(); }
};

/// Fits thresholds on the rows of `raw` (training rows only). Threshold b of feature f is the
/// value at rank ceil((b+1) * n / bins) - 1 of the sorted column (the (100(b+1)/bins)-th
/// percentile). Ties: a threshold is never placed between equal values, so an indicator flips only
/// between distinct values; repeated thresholds make identical indicator columns (harmless, and
/// unavoidable for e.g. binary features) rather than bins that split a tie arbitrarily.
/// Throws InvalidArgument when `raw` has no rows, bins < 1, or a value is not finite.
Binning fit_binning(const Eigen::MatrixXd& raw, int bins = 10);

/// Same as fit_binning over the row-wise concatenation of several matrices (e.g. training scenes).
Binning fit_binning(const std::vector<const Eigen::MatrixXd*>& raw, int bins = 10);

/// Multi-resolution binning: the thresholds of fit_binning at every scale in `scales` (e.g. 10,
/// 20 and 40 bins), merged in nondecreasing order per feature (bins_per_feature = their sum). A
/// threshold shared by several scales appears once per scale, so coarse steps carry more
/// indicators: under an L2 penalty the learnt per-feature functions are smoother than with the
/// finest scale alone. Throws InvalidArgument for an empty `scales` or a scale below 1.
Binning fit_binning(const std::vector<const Eigen::MatrixXd*>& raw, const std::vector<int>& scales);

/// rows x (features * bins) 0/1 matrix; column f*bins + b = (raw(r,f) <= thresholds[f][b]).
/// Throws InvalidArgument when the column count does not match.
Eigen::MatrixXd apply_binning(const Binning& binning, const Eigen::MatrixXd& raw);

}  // namespace scenelab

#include "scenelab/binning/detail/binning_impl.hpp"
