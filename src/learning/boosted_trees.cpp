// Fitting of learning/boosted_trees.hpp: features quantised once into at most max_bins quantile
// bins (thresholds are training values, so a split "bin <= b" is "x <= threshold"), then per
// round the softmax gradients p - y and hessians p(1 - p), one depth-limited tree per class
// grown greedily on gradient/hessian histograms, leaves set to the Newton step -G / (H + l2).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>
#include <string>

#include "scenelab/core/error.hpp"
#include "scenelab/learning/boosted_trees.hpp"

namespace scenelab {
namespace {

// k distinct indices of 0..n-1 (sorted), by a partial Fisher-Yates shuffle on raw 64-bit draws
// (std distributions are implementation-defined; this keeps the model the same everywhere).
std::vector<int> sample_indices(int n, int k, std::mt19937_64& rng) {
  std::vector<int> all(static_cast<std::size_t>(n));
  std::iota(all.begin(), all.end(), 0);
  if (k >= n) return all;
  for (int i = 0; i < k; ++i) {
    const auto span = static_cast<std::uint64_t>(n - i);
    const int j = i + static_cast<int>(rng() % span);
    std::swap(all[static_cast<std::size_t>(i)], all[static_cast<std::size_t>(j)]);
  }
  all.resize(static_cast<std::size_t>(k));
  std::sort(all.begin(), all.end());
  return all;
}

struct Quantised {
  int rows = 0, features = 0;
  std::vector<std::vector<double>> cuts;  // per feature, ascending training values
  std::vector<int> offset;                // first histogram slot of each feature
  std::vector<std::uint16_t> bin;         // row-major rows x features
  int slots = 0;
};

Quantised quantise(const Eigen::MatrixXd& x, int max_bins) {
  Quantised q;
  q.rows = static_cast<int>(x.rows());
  q.features = static_cast<int>(x.cols());
  q.cuts.resize(static_cast<std::size_t>(q.features));
  q.bin.resize(static_cast<std::size_t>(q.rows) * static_cast<std::size_t>(q.features));
  std::vector<double> col(static_cast<std::size_t>(q.rows));
  for (int f = 0; f < q.features; ++f) {
    for (int r = 0; r < q.rows; ++r) col[static_cast<std::size_t>(r)] = x(r, f);
    std::sort(col.begin(), col.end());
    std::vector<double> distinct = col;
    distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
    std::vector<double>& cuts = q.cuts[static_cast<std::size_t>(f)];
    if (static_cast<int>(distinct.size()) <= max_bins) {
      cuts = distinct;
    } else {
      for (int b = 0; b < max_bins; ++b) {
        const long rank = (static_cast<long>(b + 1) * q.rows + max_bins - 1) / max_bins - 1;
        cuts.push_back(col[static_cast<std::size_t>(rank)]);
      }
      cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
    }
    for (int r = 0; r < q.rows; ++r)
      q.bin[static_cast<std::size_t>(r) * static_cast<std::size_t>(q.features) +
            static_cast<std::size_t>(f)] =
          static_cast<std::uint16_t>(std::lower_bound(cuts.begin(), cuts.end(), x(r, f)) -
                                     cuts.begin());
  }
  q.offset.resize(static_cast<std::size_t>(q.features));
  for (int f = 0; f < q.features; ++f) {
    q.offset[static_cast<std::size_t>(f)] = q.slots;
    q.slots += static_cast<int>(q.cuts[static_cast<std::size_t>(f)].size());
  }
  return q;
}

class TreeBuilder {
 public:
  TreeBuilder(const Quantised& q, const std::vector<double>& g, const std::vector<double>& h,
              const std::vector<int>& features, const BoostedTreesParams& p)
      : q_(q), g_(g), h_(h), features_(features), p_(p) {}

  RegressionTree build(std::vector<int> rows) {
    tree_.nodes.clear();
    grow(rows, 0);
    return std::move(tree_);
  }

 private:
  int grow(std::vector<int>& rows, int depth) {
    const int id = static_cast<int>(tree_.nodes.size());
    tree_.nodes.emplace_back();
    double G = 0.0, H = 0.0;
    for (int r : rows) {
      G += g_[static_cast<std::size_t>(r)];
      H += h_[static_cast<std::size_t>(r)];
    }
    const double leaf = -p_.learning_rate * G / (H + p_.l2);
    const int n = static_cast<int>(rows.size());
    if (depth >= p_.max_depth || n < 2 * p_.min_samples_leaf) {
      tree_.nodes[static_cast<std::size_t>(id)].value = leaf;
      return id;
    }
    // Gradient / hessian / count histograms of the node's rows over the sampled features.
    hg_.assign(static_cast<std::size_t>(q_.slots), 0.0);
    hh_.assign(static_cast<std::size_t>(q_.slots), 0.0);
    hc_.assign(static_cast<std::size_t>(q_.slots), 0);
    for (int r : rows) {
      const std::uint16_t* b =
          q_.bin.data() + static_cast<std::size_t>(r) * static_cast<std::size_t>(q_.features);
      const double gr = g_[static_cast<std::size_t>(r)], hr = h_[static_cast<std::size_t>(r)];
      for (int f : features_) {
        const auto s = static_cast<std::size_t>(q_.offset[static_cast<std::size_t>(f)] + b[f]);
        hg_[s] += gr;
        hh_[s] += hr;
        ++hc_[s];
      }
    }
    const double parent = G * G / (H + p_.l2);
    double best_gain = 1e-12;
    int best_f = -1, best_b = -1;
    for (int f : features_) {
      const int nb = static_cast<int>(q_.cuts[static_cast<std::size_t>(f)].size());
      const int off = q_.offset[static_cast<std::size_t>(f)];
      double gl = 0.0, hl = 0.0;
      int cl = 0;
      for (int b = 0; b + 1 < nb; ++b) {
        gl += hg_[static_cast<std::size_t>(off + b)];
        hl += hh_[static_cast<std::size_t>(off + b)];
        cl += hc_[static_cast<std::size_t>(off + b)];
        const int cr = n - cl;
        if (cl < p_.min_samples_leaf) continue;
        if (cr < p_.min_samples_leaf) break;
        const double gr = G - gl, hr = H - hl;
        if (hl < p_.min_child_hessian || hr < p_.min_child_hessian) continue;
        const double gain = gl * gl / (hl + p_.l2) + gr * gr / (hr + p_.l2) - parent;
        if (gain > best_gain) {
          best_gain = gain;
          best_f = f;
          best_b = b;
        }
      }
    }
    if (best_f < 0) {
      tree_.nodes[static_cast<std::size_t>(id)].value = leaf;
      return id;
    }
    std::vector<int> left, right;
    for (int r : rows)
      (q_.bin[static_cast<std::size_t>(r) * static_cast<std::size_t>(q_.features) +
              static_cast<std::size_t>(best_f)] <= best_b
           ? left
           : right)
          .push_back(r);
    rows.clear();
    rows.shrink_to_fit();
    const int l = grow(left, depth + 1);
    const int rt = grow(right, depth + 1);
    RegressionTree::Node& node = tree_.nodes[static_cast<std::size_t>(id)];
    node.feature = best_f;
    node.threshold = q_.cuts[static_cast<std::size_t>(best_f)][static_cast<std::size_t>(best_b)];
    node.left = l;
    node.right = rt;
    return id;
  }

  const Quantised& q_;
  const std::vector<double>& g_;
  const std::vector<double>& h_;
  const std::vector<int>& features_;
  const BoostedTreesParams& p_;
  RegressionTree tree_;
  std::vector<double> hg_, hh_;
  std::vector<int> hc_;
};

}  // namespace

BoostedTrees fit_boosted_trees(const Eigen::MatrixXd& x, const std::vector<int>& labels,
                               int num_classes, const BoostedTreesParams& params,
                               const std::vector<double>* weights) {
  check_boosted_trees_params(params);
  const int n = static_cast<int>(x.rows()), F = static_cast<int>(x.cols());
  if (n == 0 || F == 0)
    throw InvalidArgument("boosted trees: no training rows or no features (" + std::to_string(n) +
                          " x " + std::to_string(F) + ")");
  if (num_classes < 2)
    throw InvalidArgument("boosted trees: num_classes = " + std::to_string(num_classes) +
                          ", need at least 2");
  if (static_cast<int>(labels.size()) != n)
    throw InvalidArgument("boosted trees: " + std::to_string(labels.size()) + " labels for " +
                          std::to_string(n) + " rows");
  if (weights && static_cast<int>(weights->size()) != n)
    throw InvalidArgument("boosted trees: " + std::to_string(weights->size()) + " weights for " +
                          std::to_string(n) + " rows");
  for (int r = 0; r < n; ++r) {
    const int y = labels[static_cast<std::size_t>(r)];
    if (y < 0 || y >= num_classes)
      throw InvalidArgument("boosted trees: label " + std::to_string(y) + " outside 0.." +
                                std::to_string(num_classes - 1),
                            "row " + std::to_string(r));
    for (int f = 0; f < F; ++f)
      if (!std::isfinite(x(r, f)))
        throw InvalidArgument("boosted trees: non-finite feature",
                              "row " + std::to_string(r) + ", feature " + std::to_string(f));
    if (weights) {
      const double w = (*weights)[static_cast<std::size_t>(r)];
      if (!(w > 0.0) || !std::isfinite(w))
        throw InvalidArgument("boosted trees: weight must be positive and finite",
                              "row " + std::to_string(r));
    }
  }
  const Quantised q = quantise(x, params.max_bins);
  BoostedTrees model;
  model.num_features_ = F;
  // Initial scores: smoothed log class priors.
  std::vector<double> count(static_cast<std::size_t>(num_classes), 0.0);
  double total = 0.0;
  for (int r = 0; r < n; ++r) {
    const double w = weights ? (*weights)[static_cast<std::size_t>(r)] : 1.0;
    count[static_cast<std::size_t>(labels[static_cast<std::size_t>(r)])] += w;
    total += w;
  }
  model.init_.resize(num_classes);
  for (int k = 0; k < num_classes; ++k)
    model.init_[k] = std::log((count[static_cast<std::size_t>(k)] + 1.0) / (total + num_classes));
  Eigen::MatrixXd score(n, num_classes);
  for (int r = 0; r < n; ++r) score.row(r) = model.init_.transpose();
  std::mt19937_64 rng(params.seed);
  const int sample_rows = std::max(1, static_cast<int>(std::lround(params.row_subsample * n)));
  const int sample_cols = std::max(1, static_cast<int>(std::lround(params.column_subsample * F)));
  std::vector<double> g(static_cast<std::size_t>(n)), h(static_cast<std::size_t>(n));
  Eigen::MatrixXd prob(n, num_classes);
  for (int t = 0; t < params.rounds; ++t) {
    for (int r = 0; r < n; ++r) {
      const double m = score.row(r).maxCoeff();
      prob.row(r) = (score.row(r).array() - m).exp().matrix();
      prob.row(r) /= prob.row(r).sum();
    }
    const std::vector<int> rows = sample_indices(n, sample_rows, rng);
    std::vector<RegressionTree> trees;
    for (int k = 0; k < num_classes; ++k) {
      for (int r = 0; r < n; ++r) {
        const double w = weights ? (*weights)[static_cast<std::size_t>(r)] : 1.0;
        const double p = prob(r, k);
        const double y = labels[static_cast<std::size_t>(r)] == k ? 1.0 : 0.0;
        g[static_cast<std::size_t>(r)] = w * (p - y);
        h[static_cast<std::size_t>(r)] = w * std::max(p * (1.0 - p), 1e-16);
      }
      const std::vector<int> features = sample_indices(F, sample_cols, rng);
      TreeBuilder builder(q, g, h, features, params);
      trees.push_back(builder.build(rows));
      const RegressionTree& tree = trees.back();
      for (int r = 0; r < n; ++r) score(r, k) += tree.evaluate(x.data() + r, x.rows());
    }
    model.trees_.push_back(std::move(trees));
  }
  return model;
}

}  // namespace scenelab
