// The exact one-label solver. The dual of the local-polytope LP over merged node-pair tables is
//   U(lambda) = sum_a max_l phi_a(l) + sum_ab max_lk phi_ab(l,k),
//   phi_a(l) = u_a(l) + sum_{ab} lambda_ab->a(l),  phi_ab(l,k) = t_ab(l,k) - lambda_ab->a(l)
//   - lambda_ab->b(k),
// an upper bound for every lambda. MPLP edge updates decrease it monotonically; the labels
// maximizing phi_a give incumbents (improved by ICM). When the bound stalls above the incumbent,
// we branch on the most ambiguous node: first fixed to its best label, then that label excluded.
// Each subproblem restricts the allowed labels per node and restarts from its parent's messages.
#include "scenelab/inference/exact.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include "scenelab/core/error.hpp"
#include "scenelab/inference/qpbo.hpp"

namespace scenelab {

namespace {

constexpr double kMinusInf = -std::numeric_limits<double>::infinity();

struct Pair {
  int a, b;
  std::vector<double> table;  // K x K, row = a's label
};

class BranchAndBound {
 public:
  BranchAndBound(const Energy& energy, bool with_none, const ExactParams& params)
      : params_(params), start_(std::chrono::steady_clock::now()) {
    N_ = energy.num_nodes;
    K_ = energy.num_labels + (with_none ? 1 : 0);
    const int K0 = energy.num_labels;
    unary_.assign(static_cast<std::size_t>(N_) * K_, 0.0);
    for (int i = 0; i < N_; ++i)
      for (int k = 0; k < K0; ++k) unary_[i * K_ + k] = energy.unary(i, k);
    std::vector<int> order;
    std::vector<double> table;
    inference_detail::for_each_merged_pair(
        energy, order, table, [&](int a, int b, const double* t) {
          Pair p{a, b, std::vector<double>(static_cast<std::size_t>(K_) * K_, 0.0)};
          bool any = false;
          for (int l = 0; l < K0; ++l)
            for (int k = 0; k < K0; ++k) {
              p.table[l * K_ + k] = t[l * K0 + k];
              any = any || t[l * K0 + k] != 0.0;
            }
          if (any) pairs_.push_back(std::move(p));
        });
    incident_.assign(N_, {});
    for (int e = 0; e < static_cast<int>(pairs_.size()); ++e) {
      incident_[pairs_[e].a].push_back(e);
      incident_[pairs_[e].b].push_back(e);
    }
    m_a_.resize(K_);
    m_b_.resize(K_);
    best_a_.resize(K_);
    best_b_.resize(K_);
  }

  Labeling run() {
    Node root;
    root.allowed.assign(static_cast<std::size_t>(N_) * K_, 1);
    root.messages.assign(pairs_.size() * 2 * K_, 0.0);
    root.bound = std::numeric_limits<double>::infinity();
    labels_.assign(N_, 0);
    incumbent_labels_.assign(N_, 0);
    // A first incumbent: the best unary label of every node, improved by ICM.
    for (int i = 0; i < N_; ++i)
      labels_[i] = static_cast<int>(std::max_element(&unary_[i * K_], &unary_[i * K_] + K_) -
                                    &unary_[i * K_]);
    improve_and_offer();
    std::vector<Node> stack;
    stack.push_back(std::move(root));
    bool stopped = false, node_limit = false;
    while (!stack.empty()) {
      if (out_of_time()) {
        stopped = true;
        break;
      }
      if (params_.max_nodes > 0 && nodes_ >= params_.max_nodes) {
        stopped = node_limit = true;
        break;
      }
      Node node = std::move(stack.back());
      stack.pop_back();
      if (node.bound <= incumbent_ + tolerance()) {
        proven_ = std::max(proven_, node.bound);
        continue;
      }
      ++nodes_;
      const double bound = optimize(node);
      node.bound = bound;
      if (bound <= incumbent_ + tolerance()) {
        proven_ = std::max(proven_, bound);
        continue;
      }
      if (out_of_time()) {
        stack.push_back(std::move(node));
        stopped = true;
        break;
      }
      // Branch on the undecided node whose two best labels are closest.
      int branch_node = -1, branch_label = -1;
      double smallest_gap = std::numeric_limits<double>::infinity();
      for (int i = 0; i < N_; ++i) {
        int count = 0, first = -1;
        double top = kMinusInf, second = kMinusInf;
        for (int l = 0; l < K_; ++l) {
          if (!node.allowed[i * K_ + l]) continue;
          ++count;
          const double v = phi_[i * K_ + l];
          if (v > top) {
            second = top;
            top = v;
            first = l;
          } else if (v > second) {
            second = v;
          }
        }
        if (count > 1 && top - second < smallest_gap) {
          smallest_gap = top - second;
          branch_node = i;
          branch_label = first;
        }
      }
      if (branch_node < 0) {  // every node decided: the bound is f of that labelling
        proven_ = std::max(proven_, bound);
        continue;
      }
      Node exclude = node;  // explored second
      exclude.allowed[branch_node * K_ + branch_label] = 0;
      Node fix = std::move(node);  // explored first
      for (int l = 0; l < K_; ++l) fix.allowed[branch_node * K_ + l] = l == branch_label;
      stack.push_back(std::move(exclude));
      stack.push_back(std::move(fix));
    }

    Labeling result;
    result.stats.method = "exact";
    result.stats.objective = incumbent_;
    if (stopped) {
      double open = proven_;
      for (const Node& n : stack) open = std::max(open, n.bound);
      result.stats.status = node_limit ? SolveStatus::feasible : SolveStatus::time_limit;
      result.stats.bound = std::max(open, incumbent_);
    } else {
      result.stats.status = SolveStatus::optimal;
      result.stats.bound = std::max(proven_, incumbent_);
    }
    result.label = incumbent_labels_;
    result.stats.iterations = nodes_;
    return result;
  }

  int num_labels() const { return K_; }

 private:
  struct Node {
    std::vector<std::uint8_t> allowed;  // N x K
    std::vector<double> messages;       // per pair: K to a, then K to b
    double bound = 0;
  };

  double tolerance() const { return params_.relative_gap * (1.0 + std::abs(incumbent_)); }
  bool out_of_time() const {
    return params_.time_limit_seconds > 0 &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count() >
               params_.time_limit_seconds;
  }

  // MPLP sweeps on one subproblem; returns its bound (valid for every labelling it allows).
  double optimize(Node& node) {
    const auto& allowed = node.allowed;
    auto& msg = node.messages;
    phi_.assign(unary_.begin(), unary_.end());
    for (std::size_t e = 0; e < pairs_.size(); ++e)
      for (int l = 0; l < K_; ++l) {
        phi_[pairs_[e].a * K_ + l] += msg[(2 * e) * K_ + l];
        phi_[pairs_[e].b * K_ + l] += msg[(2 * e + 1) * K_ + l];
      }
    double bound = std::numeric_limits<double>::infinity();
    std::vector<double> history;
    const int max_sweeps = nodes_ == 1 ? 3000 : 400;
    for (int sweep = 0; sweep < max_sweeps; ++sweep) {
      double edge_sum = 0.0;
      for (std::size_t e = 0; e < pairs_.size(); ++e) edge_sum += update(e, allowed, msg);
      double node_sum = 0.0;
      for (int i = 0; i < N_; ++i) {
        double top = kMinusInf;
        int arg = -1;
        for (int l = 0; l < K_; ++l)
          if (allowed[i * K_ + l] && phi_[i * K_ + l] > top) top = phi_[i * K_ + l], arg = l;
        node_sum += top;
        labels_[i] = arg;
      }
      bound = std::min(bound, node_sum + edge_sum);
      if (sweep % 4 == 0 || sweep + 1 == max_sweeps) improve_and_offer();
      if (bound <= incumbent_ + tolerance()) break;
      history.push_back(bound);
      const std::size_t h = history.size();
      if (h > 30) {
        const double progress = history[h - 31] - bound;
        if (progress < 1e-4 * (bound - incumbent_)) break;  // stalled: branch
      }
      if (sweep % 16 == 0 && out_of_time()) break;
    }
    return bound;
  }

  // One MPLP update of pair e; returns max_lk phi_e(l,k) over allowed pairs after it.
  double update(std::size_t e, const std::vector<std::uint8_t>& allowed, std::vector<double>& msg) {
    const Pair& p = pairs_[e];
    double* to_a = &msg[(2 * e) * K_];
    double* to_b = &msg[(2 * e + 1) * K_];
    const std::uint8_t* ok_a = &allowed[p.a * K_];
    const std::uint8_t* ok_b = &allowed[p.b * K_];
    double* phi_a = &phi_[p.a * K_];
    double* phi_b = &phi_[p.b * K_];
    for (int l = 0; l < K_; ++l) {
      m_a_[l] = ok_a[l] ? phi_a[l] - to_a[l] : kMinusInf;
      m_b_[l] = ok_b[l] ? phi_b[l] - to_b[l] : kMinusInf;
      best_a_[l] = kMinusInf;
      best_b_[l] = kMinusInf;
    }
    const double* t = p.table.data();
    for (int l = 0; l < K_; ++l) {
      if (!ok_a[l]) continue;
      const double* row = t + l * K_;
      double best = kMinusInf;
      for (int k = 0; k < K_; ++k) {
        if (!ok_b[k]) continue;
        best = std::max(best, row[k] + m_b_[k]);
        best_b_[k] = std::max(best_b_[k], row[k] + m_a_[l]);
      }
      best_a_[l] = best;
    }
    for (int l = 0; l < K_; ++l) {
      if (ok_a[l]) {
        to_a[l] = 0.5 * (best_a_[l] - m_a_[l]);
        phi_a[l] = m_a_[l] + to_a[l];
      }
      if (ok_b[l]) {
        to_b[l] = 0.5 * (best_b_[l] - m_b_[l]);
        phi_b[l] = m_b_[l] + to_b[l];
      }
    }
    double top = kMinusInf;
    for (int l = 0; l < K_; ++l) {
      if (!ok_a[l]) continue;
      const double* row = t + l * K_;
      for (int k = 0; k < K_; ++k)
        if (ok_b[k]) top = std::max(top, row[k] - to_a[l] - to_b[k]);
    }
    return top;
  }

  double score(const std::vector<int>& labels) const {
    double value = 0.0;
    for (int i = 0; i < N_; ++i) value += unary_[i * K_ + labels[i]];
    for (const Pair& p : pairs_) value += p.table[labels[p.a] * K_ + labels[p.b]];
    return value;
  }

  // ICM from labels_ over all labels (any labelling is a valid incumbent), then keep the best.
  void improve_and_offer() {
    candidate_ = labels_;
    for (int sweep = 0; sweep < 20; ++sweep) {
      bool changed = false;
      for (int i = 0; i < N_; ++i) {
        int best = candidate_[i];
        double best_value = kMinusInf;
        for (int l = 0; l < K_; ++l) {
          double v = unary_[i * K_ + l];
          for (int e : incident_[i]) {
            const Pair& p = pairs_[e];
            v += p.a == i ? p.table[l * K_ + candidate_[p.b]] : p.table[candidate_[p.a] * K_ + l];
          }
          if (l == candidate_[i]) v += 1e-12 * (1.0 + std::abs(v));  // keep ties stable
          if (v > best_value) best_value = v, best = l;
        }
        if (best != candidate_[i]) candidate_[i] = best, changed = true;
      }
      if (!changed) break;
    }
    const double value = score(candidate_);
    if (value > incumbent_) {
      incumbent_ = value;
      incumbent_labels_ = candidate_;
    }
  }

  ExactParams params_;
  std::chrono::steady_clock::time_point start_;
  int N_ = 0, K_ = 0;
  std::vector<double> unary_;
  std::vector<Pair> pairs_;
  std::vector<std::vector<int>> incident_;
  std::vector<double> phi_, m_a_, m_b_, best_a_, best_b_;
  std::vector<int> labels_, candidate_, incumbent_labels_;
  double incumbent_ = kMinusInf;
  double proven_ = kMinusInf;
  long long nodes_ = 0;
};

}  // namespace

Labeling solve_exact(const Energy& energy, const ExactParams& params) {
  validate_energy(energy);
  if (params.constraint == LabelConstraint::any)
    throw InvalidArgument("the exact solver handles exactly_one and at_most_one only",
                          "solve_exact");
  const auto start = std::chrono::steady_clock::now();
  const int N = energy.num_nodes, K = energy.num_labels;
  const bool with_none = params.constraint == LabelConstraint::at_most_one;
  Labeling result;
  if (N == 0) {
    result.stats.method = "exact";
  } else {
    BranchAndBound solver(energy, with_none, params);
    result = solver.run();
    if (with_none)
      for (int& l : result.label)
        if (l == K) l = -1;
  }
  result.y = Eigen::MatrixXd::Zero(N, K);
  for (int i = 0; i < N; ++i)
    if (result.label[i] >= 0) result.y(i, result.label[i]) = 1.0;
  result.stats.objective = energy.evaluate(result.label);
  result.stats.bound = std::max(result.stats.bound, result.stats.objective);
  result.persistent.assign(static_cast<std::size_t>(N) * K,
                           result.stats.status == SolveStatus::optimal ? 1 : 0);
  result.stats.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace scenelab
