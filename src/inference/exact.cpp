// The exact one-label solver. After merging both directions of every node pair into one table,
// dead-end elimination removes states no optimum uses, nodes left with one state are folded into
// their neighbours, and every connected component of the rest is solved by depth-first branch
// and bound. Bounds: the dual of the local-polytope LP tightened by triplet clusters,
//   U(lambda) = sum_a max phi_a + sum_ab max phi_ab + sum_c max phi_c,
//   phi_a(s) = u_a(s) + sum_ab lambda_ab->a(s),
//   phi_ab(s,t) = t_ab(s,t) + sum_{c ∋ ab} lambda_c->ab(s,t) - lambda_ab->a(s) - lambda_ab->b(t),
//   phi_c(x) = - sum_{ab in c} lambda_c->ab(x_a, x_b),
// an upper bound for every lambda, decreased by MPLP block updates. Labels whose reduced cost
// proves them useless are removed in every subproblem; the branch is on the most ambiguous node.
#include "scenelab/inference/exact.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>
#include <vector>

#include "scenelab/core/error.hpp"
#include "scenelab/inference/qpbo.hpp"

namespace scenelab {

namespace {

constexpr double kMinusInf = -std::numeric_limits<double>::infinity();
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Pair {
  int a, b;                   // a < b
  std::vector<double> table;  // K x K, row = a's state
};

// A maximization over n nodes with K states each: unary scores and merged pair tables.
struct Problem {
  int n = 0, K = 0;
  std::vector<double> unary;  // n x K
  std::vector<Pair> pairs;
  std::vector<std::vector<int>> incident;  // pair indices per node

  void index_pairs() {
    incident.assign(n, {});
    for (int e = 0; e < static_cast<int>(pairs.size()); ++e) {
      incident[pairs[e].a].push_back(e);
      incident[pairs[e].b].push_back(e);
    }
  }
  double score(const std::vector<int>& states) const {
    double value = 0.0;
    for (int i = 0; i < n; ++i) value += unary[i * K + states[i]];
    for (const Pair& p : pairs) value += p.table[states[p.a] * K + states[p.b]];
    return value;
  }
};

Problem merged_problem(const Energy& energy, bool with_none) {
  Problem p;
  p.n = energy.num_nodes;
  p.K = energy.num_labels + (with_none ? 1 : 0);
  const int K = p.K, K0 = energy.num_labels;
  p.unary.assign(static_cast<std::size_t>(p.n) * K, 0.0);
  for (int i = 0; i < p.n; ++i)
    for (int k = 0; k < K0; ++k) p.unary[i * K + k] = energy.unary(i, k);
  std::vector<int> order;
  std::vector<double> table;
  inference_detail::for_each_merged_pair(energy, order, table, [&](int a, int b, const double* t) {
    Pair q{a, b, std::vector<double>(static_cast<std::size_t>(K) * K, 0.0)};
    bool any = false;
    for (int l = 0; l < K0; ++l)
      for (int k = 0; k < K0; ++k) {
        q.table[l * K + k] = t[l * K0 + k];
        any = any || t[l * K0 + k] != 0.0;
      }
    if (any) p.pairs.push_back(std::move(q));
  });
  p.index_pairs();
  return p;
}

// Goldstein's criterion: state s of node i goes when some remaining state t of i gives
//   u_i(t) - u_i(s) + sum_j min_{k left at j} [t_ij(t,k) - t_ij(s,k)] > 0,
// i.e. switching s to t strictly raises f whatever the neighbours take: no optimum uses s. The
// margin must exceed 1e-10 of the magnitudes involved (rounding never removes a tie). The
// candidates t are the state that scores best against the neighbours' reference states (a
// remaining state of each) and the best unary state; the margin is at most the difference of
// the two states' scores at the references, a cheap pre-check. A work list revisits (once) the
// neighbours of every node that lost a state. Returns the number of states removed.
int eliminate_dead_ends(const Problem& p, std::vector<std::uint8_t>& allowed) {
  const int K = p.K;
  std::vector<std::vector<int>> states(p.n);
  std::vector<int> reference(p.n, -1);
  for (int i = 0; i < p.n; ++i)
    for (int s = 0; s < K; ++s)
      if (allowed[i * K + s]) {
        states[i].push_back(s);
        if (reference[i] < 0 || p.unary[i * K + s] > p.unary[i * K + reference[i]])
          reference[i] = s;
      }
  std::vector<int> work(p.n);
  std::iota(work.rbegin(), work.rend(), 0);
  std::vector<char> queued(p.n, 1);
  std::vector<int> visits(p.n, 0);
  constexpr int kMaxVisits = 2;  // later revisits rarely remove more; they cost the most
  std::vector<double> at_reference(K), magnitude(p.pairs.size(), 0.0);  // max |table entry|
  for (std::size_t e = 0; e < p.pairs.size(); ++e)
    for (double v : p.pairs[e].table) magnitude[e] = std::max(magnitude[e], std::abs(v));
  int removed = 0;
  // The margin of t over s at node i, against every remaining neighbour state.
  auto margin_exceeds = [&](int i, int s, int t) {
    double margin = p.unary[i * K + t] - p.unary[i * K + s];
    double scale = std::abs(p.unary[i * K + t]) + std::abs(p.unary[i * K + s]);
    for (int e : p.incident[i]) {
      const Pair& q = p.pairs[e];
      double low = kInf;
      if (q.a == i) {
        const double* rt = &q.table[t * K];
        const double* rs = &q.table[s * K];
        for (int k : states[q.b]) low = std::min(low, rt[k] - rs[k]);
      } else {
        for (int k : states[q.a]) low = std::min(low, q.table[k * K + t] - q.table[k * K + s]);
      }
      margin += low;
      scale += 2.0 * magnitude[e];
    }
    return margin > 1e-10 * (1.0 + scale);
  };
  while (!work.empty()) {
    const int i = work.back();
    work.pop_back();
    queued[i] = 0;
    ++visits[i];
    if (states[i].size() < 2) continue;
    int best = -1, top_unary = -1;
    for (int t : states[i]) {
      double v = p.unary[i * K + t];
      for (int e : p.incident[i]) {
        const Pair& q = p.pairs[e];
        v += q.a == i ? q.table[t * K + reference[q.b]] : q.table[reference[q.a] * K + t];
      }
      at_reference[t] = v;
      if (best < 0 || v > at_reference[best]) best = t;
      if (top_unary < 0 || p.unary[i * K + t] > p.unary[i * K + top_unary]) top_unary = t;
    }
    bool changed = false;
    for (std::size_t x = 0; x < states[i].size();) {
      const int s = states[i][x];
      bool dead = false;
      for (int t : {best, top_unary}) {
        if (t == s || at_reference[t] <= at_reference[s]) continue;
        if (margin_exceeds(i, s, t)) {
          dead = true;
          break;
        }
      }
      if (!dead) {
        ++x;
        continue;
      }
      allowed[i * K + s] = 0;
      states[i].erase(states[i].begin() + static_cast<std::ptrdiff_t>(x));
      ++removed;
      changed = true;
    }
    if (!changed) continue;
    if (allowed[i * K + reference[i]] == 0) {
      reference[i] = states[i][0];
      for (int r : states[i])
        if (p.unary[i * K + r] > p.unary[i * K + reference[i]]) reference[i] = r;
    }
    for (int e : p.incident[i]) {
      const int j = p.pairs[e].a == i ? p.pairs[e].b : p.pairs[e].a;
      if (!queued[j] && visits[j] < kMaxVisits) queued[j] = 1, work.push_back(j);
    }
  }
  return removed;
}

// Nodes left with one state (fixed) and the connected components of the others.
struct Split {
  std::vector<int> fixed;      // per node: its only state, or -1
  std::vector<int> component;  // per node: component index, -1 when fixed
  int num_components = 0;
};

Split split_problem(const Problem& p, const std::vector<std::uint8_t>& allowed, bool split) {
  Split out;
  out.fixed.assign(p.n, -1);
  out.component.assign(p.n, -1);
  for (int i = 0; i < p.n; ++i) {
    int count = 0, last = -1;
    for (int s = 0; s < p.K; ++s)
      if (allowed[i * p.K + s]) ++count, last = s;
    if (count == 1) out.fixed[i] = last;
  }
  std::vector<int> stack;
  for (int i = 0; i < p.n; ++i) {
    if (out.fixed[i] >= 0 || out.component[i] >= 0) continue;
    if (!split && out.num_components == 1) {
      out.component[i] = 0;
      continue;
    }
    const int c = out.num_components++;
    out.component[i] = c;
    if (!split) continue;
    stack.assign(1, i);
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      for (int e : p.incident[v]) {
        const int w = p.pairs[e].a == v ? p.pairs[e].b : p.pairs[e].a;
        if (out.fixed[w] < 0 && out.component[w] < 0) out.component[w] = c, stack.push_back(w);
      }
    }
  }
  return out;
}

// One component as a problem of its own: fixed neighbours folded into its unary scores.
struct Component {
  Problem problem;
  std::vector<std::uint8_t> allowed;
  std::vector<int> nodes;  // local -> original node
};

std::vector<Component> build_components(const Problem& p, const std::vector<std::uint8_t>& allowed,
                                        const Split& split, double* constant) {
  const int K = p.K;
  std::vector<Component> comps(split.num_components);
  std::vector<int> local(p.n, -1);
  *constant = 0.0;
  for (int i = 0; i < p.n; ++i) {
    if (split.fixed[i] >= 0) {
      *constant += p.unary[i * K + split.fixed[i]];
      continue;
    }
    Component& c = comps[split.component[i]];
    local[i] = static_cast<int>(c.nodes.size());
    c.nodes.push_back(i);
    c.problem.unary.insert(c.problem.unary.end(), p.unary.begin() + i * K,
                           p.unary.begin() + (i + 1) * K);
    c.allowed.insert(c.allowed.end(), allowed.begin() + i * K, allowed.begin() + (i + 1) * K);
  }
  for (Component& c : comps) {
    c.problem.n = static_cast<int>(c.nodes.size());
    c.problem.K = K;
  }
  for (const Pair& q : p.pairs) {
    const int fa = split.fixed[q.a], fb = split.fixed[q.b];
    if (fa >= 0 && fb >= 0) {
      *constant += q.table[fa * K + fb];
    } else if (fa >= 0) {
      Component& c = comps[split.component[q.b]];
      for (int k = 0; k < K; ++k) c.problem.unary[local[q.b] * K + k] += q.table[fa * K + k];
    } else if (fb >= 0) {
      Component& c = comps[split.component[q.a]];
      for (int l = 0; l < K; ++l) c.problem.unary[local[q.a] * K + l] += q.table[l * K + fb];
    } else {
      Component& c = comps[split.component[q.a]];
      c.problem.pairs.push_back({local[q.a], local[q.b], q.table});
    }
  }
  for (Component& c : comps) c.problem.index_pairs();
  return comps;
}

// The time and node budget shared by all components of one call.
struct Budget {
  const ExactParams* params;
  std::chrono::steady_clock::time_point start;
  long long nodes = 0;
  bool out_of_time() const {
    return params->time_limit_seconds > 0 &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >
               params->time_limit_seconds;
  }
  bool out_of_nodes() const { return params->max_nodes > 0 && nodes >= params->max_nodes; }
};

struct ComponentResult {
  std::vector<int> states;
  double value = 0.0, bound = 0.0;
  bool out_of_time = false, out_of_nodes = false;
};

class BranchAndBound {
 public:
  // tolerance_share: this component's share of the relative gap (1 / number of components).
  BranchAndBound(const Problem& p, const std::vector<std::uint8_t>& allowed, Budget& budget,
                 double tolerance_share)
      : p_(p), allowed_(allowed), budget_(budget), share_(tolerance_share), K_(p.K) {
    const std::size_t KK = static_cast<std::size_t>(K_) * K_;
    m_a_.resize(K_);
    m_b_.resize(K_);
    best_a_.resize(K_);
    best_b_.resize(K_);
    for (auto* v : {&b1_, &b2_, &b3_, &mm1_, &mm2_, &mm3_}) v->resize(KK);
    row_.resize(K_);
    find_triangles();
  }

  ComponentResult run() {
    const int n = p_.n;
    Node root;
    root.allowed = allowed_;
    root.messages.assign(p_.pairs.size() * 2 * K_, 0.0);
    root.bound = trivial_bound(allowed_);
    labels_.assign(n, 0);
    for (int i = 0; i < n; ++i) {
      int best = -1;
      for (int s = 0; s < K_; ++s)
        if (allowed_[i * K_ + s] && (best < 0 || p_.unary[i * K_ + s] > p_.unary[i * K_ + best]))
          best = s;
      labels_[i] = best;
    }
    improve_and_offer();
    std::vector<Node> stack;
    stack.push_back(std::move(root));
    ComponentResult result;
    bool stopped = false;
    while (!stack.empty()) {
      if (budget_.out_of_time()) {
        stopped = result.out_of_time = true;
        break;
      }
      if (budget_.out_of_nodes()) {
        stopped = result.out_of_nodes = true;
        break;
      }
      Node node = std::move(stack.back());
      stack.pop_back();
      if (node.bound <= incumbent_ + tolerance()) {
        proven_ = std::max(proven_, node.bound);
        continue;
      }
      ++budget_.nodes;
      ++nodes_;
      const double bound = optimize(node);
      node.bound = bound;
      if (bound <= incumbent_ + tolerance()) {
        proven_ = std::max(proven_, bound);
        continue;
      }
      if (budget_.out_of_time()) {
        stack.push_back(std::move(node));
        stopped = result.out_of_time = true;
        break;
      }
      reduce_costs(node, bound);
      // Branch on the undecided node whose two best states are closest.
      int branch_node = -1, branch_state = -1;
      double smallest_gap = kInf;
      for (int i = 0; i < n; ++i) {
        int count = 0, first = -1;
        double top = kMinusInf, second = kMinusInf;
        for (int s = 0; s < K_; ++s) {
          if (!node.allowed[i * K_ + s]) continue;
          ++count;
          const double v = phi_[i * K_ + s];
          if (v > top) {
            second = top;
            top = v;
            first = s;
          } else if (v > second) {
            second = v;
          }
        }
        if (count > 1 && top - second < smallest_gap) {
          smallest_gap = top - second;
          branch_node = i;
          branch_state = first;
        }
      }
      if (branch_node < 0) {
        // Every node has one state left: that labelling is the only candidate above the
        // incumbent (the reduced-cost cuts covered the rest).
        for (int i = 0; i < n; ++i)
          for (int s = 0; s < K_; ++s)
            if (node.allowed[i * K_ + s]) labels_[i] = s;
        offer(labels_);
        proven_ = std::max(proven_, p_.score(labels_));
        continue;
      }
      Node exclude = node;  // explored second
      exclude.allowed[branch_node * K_ + branch_state] = 0;
      Node fix = std::move(node);  // explored first
      for (int s = 0; s < K_; ++s) fix.allowed[branch_node * K_ + s] = s == branch_state;
      stack.push_back(std::move(exclude));
      stack.push_back(std::move(fix));
    }
    result.states = incumbent_labels_;
    result.value = incumbent_;
    double bound = std::max(proven_, incumbent_);
    if (stopped)
      for (const Node& node : stack) bound = std::max(bound, node.bound);
    result.bound = bound;
    return result;
  }

 private:
  struct Node {
    std::vector<std::uint8_t> allowed;  // n x K
    std::vector<double> messages;       // per pair: K to a, then K to b
    std::vector<double> cluster;        // per triplet: its messages to ab, ad, bd (K x K each)
    double bound = 0;
  };
  struct Triplet {
    int a, b, d;     // a < b < d
    int ab, ad, bd;  // pair indices
  };

  double tolerance() const {
    return share_ * budget_.params->relative_gap * (1.0 + std::abs(incumbent_));
  }
  std::size_t kk() const { return static_cast<std::size_t>(K_) * K_; }

  double trivial_bound(const std::vector<std::uint8_t>& allowed) const {
    double bound = 0.0;
    for (int i = 0; i < p_.n; ++i) {
      double top = kMinusInf;
      for (int s = 0; s < K_; ++s)
        if (allowed[i * K_ + s]) top = std::max(top, p_.unary[i * K_ + s]);
      bound += top;
    }
    for (const Pair& q : p_.pairs) {
      double top = kMinusInf;
      for (int s = 0; s < K_; ++s)
        for (int t = 0; t < K_; ++t)
          if (allowed[q.a * K_ + s] && allowed[q.b * K_ + t])
            top = std::max(top, q.table[s * K_ + t]);
      bound += top;
    }
    return bound;
  }

  // Every triangle of the pair graph, a candidate triplet cluster.
  void find_triangles() {
    std::vector<std::vector<std::pair<int, int>>> up(p_.n);  // (higher neighbour, pair)
    for (int e = 0; e < static_cast<int>(p_.pairs.size()); ++e)
      up[p_.pairs[e].a].push_back({p_.pairs[e].b, e});
    for (auto& list : up) std::sort(list.begin(), list.end());
    for (int a = 0; a < p_.n; ++a)
      for (auto [b, ab] : up[a]) {
        // d > b adjacent to both a and b: merge the two sorted lists.
        auto x = up[a].begin(), y = up[b].begin();
        while (x != up[a].end() && y != up[b].end()) {
          if (x->first < y->first) {
            ++x;
          } else if (y->first < x->first) {
            ++y;
          } else {
            if (x->first > b) triangles_.push_back({a, b, x->first, ab, x->second, y->second});
            ++x;
            ++y;
          }
        }
      }
    used_.assign(triangles_.size(), 0);
  }

  // phi_ = u + messages, eff_ = tables + cluster messages, both from scratch.
  void recompute(const Node& node) {
    phi_.assign(p_.unary.begin(), p_.unary.end());
    const auto& msg = node.messages;
    for (std::size_t e = 0; e < p_.pairs.size(); ++e)
      for (int s = 0; s < K_; ++s) {
        phi_[p_.pairs[e].a * K_ + s] += msg[(2 * e) * K_ + s];
        phi_[p_.pairs[e].b * K_ + s] += msg[(2 * e + 1) * K_ + s];
      }
    eff_.resize(p_.pairs.size());
    for (std::size_t e = 0; e < p_.pairs.size(); ++e) eff_[e] = p_.pairs[e].table;
    for (std::size_t c = 0; c < triplets_.size(); ++c) {
      const Triplet& t = triplets_[c];
      const double* lam = &node.cluster[3 * c * kk()];
      for (std::size_t x = 0; x < kk(); ++x) {
        eff_[t.ab][x] += lam[x];
        eff_[t.ad][x] += lam[kk() + x];
        eff_[t.bd][x] += lam[2 * kk() + x];
      }
    }
  }

  // The bound U at the current messages, from scratch (recompute first).
  double certified_bound(const Node& node) const {
    double bound = 0.0;
    for (int i = 0; i < p_.n; ++i) {
      double top = kMinusInf;
      for (int s : lists_[i]) top = std::max(top, phi_[i * K_ + s]);
      bound += top;
    }
    for (std::size_t e = 0; e < p_.pairs.size(); ++e) {
      const Pair& q = p_.pairs[e];
      const double* to_a = &node.messages[(2 * e) * K_];
      const double* to_b = &node.messages[(2 * e + 1) * K_];
      double top = kMinusInf;
      for (int s : lists_[q.a])
        for (int t : lists_[q.b]) top = std::max(top, eff_[e][s * K_ + t] - to_a[s] - to_b[t]);
      bound += top;
    }
    for (std::size_t c = 0; c < triplets_.size(); ++c) {
      const Triplet& t = triplets_[c];
      const double* l1 = &node.cluster[3 * c * kk()];
      const double* l2 = l1 + kk();
      const double* l3 = l2 + kk();
      double top = kMinusInf;
      for (int xa : lists_[t.a])
        for (int xb : lists_[t.b])
          for (int xd : lists_[t.d])
            top = std::max(top, -(l1[xa * K_ + xb] + l2[xa * K_ + xd] + l3[xb * K_ + xd]));
      bound += top;
    }
    return bound;
  }

  // MPLP sweeps (clusters, then pairs) on one subproblem; returns its certified bound, valid for
  // every labelling it allows. Leaves phi_ exact for the reduced costs.
  double optimize(Node& node) {
    lists_.assign(p_.n, {});
    for (int i = 0; i < p_.n; ++i)
      for (int s = 0; s < K_; ++s)
        if (node.allowed[i * K_ + s]) lists_[i].push_back(s);
    node.cluster.resize(triplets_.size() * 3 * kk(), 0.0);
    recompute(node);
    std::vector<double> history;
    const int max_sweeps = nodes_ == 1 ? 3000 : 400;
    int rounds = 0, next_tighten = 0;
    for (int sweep = 0; sweep < max_sweeps; ++sweep) {
      for (std::size_t c = 0; c < triplets_.size(); ++c) update_triplet(c, node);
      for (std::size_t e = 0; e < p_.pairs.size(); ++e) update_pair(e, node.messages);
      // After its update every pair's and cluster's max is 0: the bound is the node maxima.
      double bound = 0.0;
      for (int i = 0; i < p_.n; ++i) {
        double top = kMinusInf;
        int arg = -1;
        for (int s : lists_[i])
          if (phi_[i * K_ + s] > top) top = phi_[i * K_ + s], arg = s;
        bound += top;
        labels_[i] = arg;
      }
      if (sweep % 4 == 0) improve_and_offer();
      if (bound <= incumbent_ + tolerance()) break;
      if (sweep % kCertifyEvery == kCertifyEvery - 1) {
        // Certify the bound and drop the states whose reduced cost rules them out: every
        // later update then runs over fewer states.
        recompute(node);
        const double certified = certified_bound(node);
        if (certified <= incumbent_ + tolerance()) break;
        if (reduce_costs(node, certified)) history.clear();
      }
      history.push_back(bound);
      const std::size_t h = history.size();
      // Slow: at the rate of the last kWindow sweeps the gap would need more than kPatience
      // windows to close. Then tighten with triplet clusters (retried after 50 sweeps when no
      // triangle helps); branch only when the bound stalls (less than 1e-4 of the gap in 30
      // sweeps), as MPLP on a triangle-free graph often converges slowly but to the optimum.
      if (sweep >= next_tighten && h > kWindow &&
          (history[h - kWindow - 1] - bound) * kPatience < bound - incumbent_) {
        if (rounds < 8 && tighten(node, bound - incumbent_)) {
          ++rounds;
          history.clear();
          continue;
        }
        next_tighten = sweep + 50;
      }
      if (h > 30 && history[h - 31] - bound < 1e-4 * (bound - incumbent_)) break;
      if (sweep % 16 == 0 && budget_.out_of_time()) break;
    }
    improve_and_offer();
    recompute(node);
    return certified_bound(node);
  }

  // Reduced costs at a certified bound (phi_ from scratch): with y_i = s, f <= bound - (max phi_i
  // - phi_i(s)); states that cannot beat the incumbent leave the subproblem (node and lists_).
  bool reduce_costs(Node& node, double bound) {
    bool removed = false;
    for (int i = 0; i < p_.n; ++i) {
      std::vector<int>& list = lists_[i];
      if (list.size() < 2) continue;
      double top = kMinusInf;
      for (int s : list) top = std::max(top, phi_[i * K_ + s]);
      for (std::size_t x = 0; x < list.size();) {
        const int s = list[x];
        const double limit = bound - (top - phi_[i * K_ + s]);
        if (limit <= incumbent_ + tolerance()) {
          node.allowed[i * K_ + s] = 0;
          proven_ = std::max(proven_, limit);
          list.erase(list.begin() + static_cast<std::ptrdiff_t>(x));
          removed = true;
        } else {
          ++x;
        }
      }
    }
    return removed;
  }

  // One MPLP update of pair e (its max phi_ab is 0 afterwards).
  void update_pair(std::size_t e, std::vector<double>& msg) {
    const Pair& q = p_.pairs[e];
    double* to_a = &msg[(2 * e) * K_];
    double* to_b = &msg[(2 * e + 1) * K_];
    double* phi_a = &phi_[q.a * K_];
    double* phi_b = &phi_[q.b * K_];
    const std::vector<int>& la = lists_[q.a];
    const std::vector<int>& lb = lists_[q.b];
    for (int s : la) m_a_[s] = phi_a[s] - to_a[s];
    for (int t : lb) m_b_[t] = phi_b[t] - to_b[t], best_b_[t] = kMinusInf;
    const double* table = eff_[e].data();
    for (int s : la) {
      const double* row = table + s * K_;
      const double ma = m_a_[s];
      double best = kMinusInf;
      for (int t : lb) {
        const double v = row[t];
        best = std::max(best, v + m_b_[t]);
        best_b_[t] = std::max(best_b_[t], v + ma);
      }
      best_a_[s] = best;
    }
    for (int s : la) {
      to_a[s] = 0.5 * (best_a_[s] - m_a_[s]);
      phi_a[s] = m_a_[s] + to_a[s];
    }
    for (int t : lb) {
      to_b[t] = 0.5 * (best_b_[t] - m_b_[t]);
      phi_b[t] = m_b_[t] + to_b[t];
    }
  }

  // The three edge beliefs of triangle t without the cluster messages lam (null: none), over the
  // states left, compact: b1_[ia * Lb + ib], b2_[ia * Ld + id], b3_[ib * Ld + id].
  void cluster_beliefs(const Triplet& t, const Node& node, const double* lam) {
    auto fill = [&](int e, int x, int y, const double* l, std::vector<double>& out) {
      const double* to_x = &node.messages[(2 * e) * K_];
      const double* to_y = &node.messages[(2 * e + 1) * K_];
      const double* table = eff_[e].data();
      std::size_t at = 0;
      for (int s : lists_[x]) {
        const double* row = table + s * K_;
        const double* own = l ? l + s * K_ : nullptr;
        for (int r : lists_[y]) out[at++] = row[r] - to_x[s] - to_y[r] - (own ? own[r] : 0.0);
      }
    };
    fill(t.ab, t.a, t.b, lam, b1_);
    fill(t.ad, t.a, t.d, lam ? lam + kk() : nullptr, b2_);
    fill(t.bd, t.b, t.d, lam ? lam + 2 * kk() : nullptr, b3_);
  }

  // Max-marginals of b1 + b2 + b3 on the three edges (compact), into mm1_, mm2_, mm3_.
  void cluster_max_marginals(const Triplet& t) {
    const std::size_t la = lists_[t.a].size(), lb = lists_[t.b].size(), ld = lists_[t.d].size();
    std::fill_n(mm2_.begin(), la * ld, kMinusInf);
    std::fill_n(mm3_.begin(), lb * ld, kMinusInf);
    for (std::size_t ia = 0; ia < la; ++ia) {
      const double* __restrict r2 = &b2_[ia * ld];
      double* __restrict m2 = &mm2_[ia * ld];
      for (std::size_t ib = 0; ib < lb; ++ib) {
        const double s1 = b1_[ia * lb + ib];
        const double* __restrict r3 = &b3_[ib * ld];
        double* __restrict m3 = &mm3_[ib * ld];
        double* __restrict sum = row_.data();
        for (std::size_t id = 0; id < ld; ++id) {  // no reduction here: vectorizes
          const double v = s1 + r2[id] + r3[id];
          sum[id] = v;
          m2[id] = m2[id] < v ? v : m2[id];
          m3[id] = m3[id] < v ? v : m3[id];
        }
        double best0 = kMinusInf, best1 = kMinusInf;
        std::size_t id = 0;
        for (; id + 1 < ld; id += 2) {
          best0 = best0 < sum[id] ? sum[id] : best0;
          best1 = best1 < sum[id + 1] ? sum[id + 1] : best1;
        }
        if (id < ld) best0 = best0 < sum[id] ? sum[id] : best0;
        mm1_[ia * lb + ib] = std::max(best0, best1);
      }
    }
  }

  // The MPLP update of triplet c: every edge belief becomes a third of its max-marginal.
  void update_triplet(std::size_t c, Node& node) {
    const Triplet& t = triplets_[c];
    double* lam = &node.cluster[3 * c * kk()];
    cluster_beliefs(t, node, lam);
    cluster_max_marginals(t);
    auto apply = [&](int e, int x, int y, double* l, const std::vector<double>& b,
                     const std::vector<double>& mm) {
      double* table = eff_[e].data();
      std::size_t at = 0;
      for (int s : lists_[x])
        for (int r : lists_[y]) {
          const std::size_t to = static_cast<std::size_t>(s) * K_ + r;
          const double fresh = mm[at] / 3.0 - b[at];
          table[to] += fresh - l[to];
          l[to] = fresh;
          ++at;
        }
    };
    apply(t.ab, t.a, t.b, lam, b1_, mm1_);
    apply(t.ad, t.a, t.d, lam + kk(), b2_, mm2_);
    apply(t.bd, t.b, t.d, lam + 2 * kk(), b3_, mm3_);
  }

  // Adds the unused triangles whose cluster would lower the bound most (Sontag et al. 2008:
  // d = sum_e max b_e - max sum_e b_e, with each node's belief shared by its two edges).
  bool tighten(Node& node, double gap) {
    const int room = budget_.params->max_triplets - static_cast<int>(triplets_.size());
    if (room <= 0 || triangles_.empty()) return false;
    // Cheap upper bounds first: d <= sum_e [max b_e - b_e(x*)] for the node maximizers x*
    // (labels_), as the joint max is at least the sum at x*. Triangles are scored exactly in
    // decreasing order of that bound until it falls below the kTripletsPerRound-th best d.
    const std::size_t P = p_.pairs.size();
    pair_top_.assign(P, kMinusInf);
    pair_at_.assign(P, 0.0);
    for (std::size_t e = 0; e < P; ++e) {
      const Pair& q = p_.pairs[e];
      const double* to_a = &node.messages[(2 * e) * K_];
      const double* to_b = &node.messages[(2 * e + 1) * K_];
      for (int s : lists_[q.a])
        for (int r : lists_[q.b])
          pair_top_[e] =
              std::max(pair_top_[e], eff_[e][s * K_ + r] - to_a[s] - to_b[r] +
                                         0.5 * (phi_[q.a * K_ + s] + phi_[q.b * K_ + r]));
      const int s = labels_[q.a], r = labels_[q.b];
      pair_at_[e] =
          eff_[e][s * K_ + r] - to_a[s] - to_b[r] + 0.5 * (phi_[q.a * K_ + s] + phi_[q.b * K_ + r]);
    }
    std::vector<std::pair<double, int>> order;
    for (std::size_t k = 0; k < triangles_.size(); ++k) {
      if (used_[k]) continue;
      const Triplet& t = triangles_[k];
      const std::size_t la = lists_[t.a].size(), lb = lists_[t.b].size(), ld = lists_[t.d].size();
      if ((la < 2) + (lb < 2) + (ld < 2) > 1) continue;  // an edge at most: nothing to gain
      const double bound = pair_top_[t.ab] - pair_at_[t.ab] + pair_top_[t.ad] - pair_at_[t.ad] +
                           pair_top_[t.bd] - pair_at_[t.bd];
      if (bound > 1e-6 * gap) order.push_back({-bound, static_cast<int>(k)});
    }
    std::sort(order.begin(), order.end());
    std::priority_queue<double, std::vector<double>, std::greater<double>> best;  // top d values
    std::vector<std::pair<double, int>> scored;
    for (auto [minus_bound, k] : order) {
      if (static_cast<int>(best.size()) >= kTripletsPerRound && -minus_bound <= best.top()) break;
      const Triplet& t = triangles_[k];
      const std::size_t la = lists_[t.a].size(), lb = lists_[t.b].size(), ld = lists_[t.d].size();
      cluster_beliefs(t, node, nullptr);
      double separate = 0.0;
      auto share = [&](std::vector<double>& b, int x, int y) {
        const double* px = &phi_[x * K_];
        const double* py = &phi_[y * K_];
        double top = kMinusInf;
        std::size_t at = 0;
        for (int s : lists_[x])
          for (int r : lists_[y]) {
            double& v = b[at++];
            v += 0.5 * (px[s] + py[r]);
            top = std::max(top, v);
          }
        separate += top;
      };
      share(b1_, t.a, t.b);
      share(b2_, t.a, t.d);
      share(b3_, t.b, t.d);
      double joint = kMinusInf;
      for (std::size_t ia = 0; ia < la; ++ia)
        for (std::size_t ib = 0; ib < lb; ++ib) {
          const double s1 = b1_[ia * lb + ib];
          for (std::size_t id = 0; id < ld; ++id) {
            const double v = s1 + b2_[ia * ld + id] + b3_[ib * ld + id];
            joint = joint < v ? v : joint;
          }
        }
      const double d = separate - joint;
      if (d > 1e-6 * gap) {
        scored.push_back({-d, k});
        best.push(d);
        if (static_cast<int>(best.size()) > kTripletsPerRound) best.pop();
      }
    }
    if (scored.empty()) return false;
    std::sort(scored.begin(), scored.end());
    const int take = std::min({room, static_cast<int>(scored.size()), kTripletsPerRound});
    for (int x = 0; x < take; ++x) {
      used_[scored[x].second] = 1;
      triplets_.push_back(triangles_[scored[x].second]);
    }
    node.cluster.resize(triplets_.size() * 3 * kk(), 0.0);
    return true;
  }

  void offer(const std::vector<int>& states) {
    const double value = p_.score(states);
    if (value > incumbent_) {
      incumbent_ = value;
      incumbent_labels_ = states;
    }
  }

  // ICM from labels_ over the component's states (any labelling is a valid incumbent).
  void improve_and_offer() {
    candidate_labels_ = labels_;
    auto& c = candidate_labels_;
    for (int sweep = 0; sweep < 20; ++sweep) {
      bool changed = false;
      for (int i = 0; i < p_.n; ++i) {
        int best = c[i];
        double best_value = kMinusInf;
        for (int s = 0; s < K_; ++s) {
          if (!allowed_[i * K_ + s]) continue;
          double v = p_.unary[i * K_ + s];
          for (int e : p_.incident[i]) {
            const Pair& q = p_.pairs[e];
            v += q.a == i ? q.table[s * K_ + c[q.b]] : q.table[c[q.a] * K_ + s];
          }
          if (s == c[i]) v += 1e-12 * (1.0 + std::abs(v));  // keep ties stable
          if (v > best_value) best_value = v, best = s;
        }
        if (best != c[i]) c[i] = best, changed = true;
      }
      if (!changed) break;
    }
    offer(c);
  }

  // Tuned on the trained home energies (docs/inference.md): triplets added per tightening
  // round, the sweeps between certified bounds (with reduced-cost removal), and the progress
  // test: the bound is slow when at the rate of the last kWindow sweeps the gap would need more
  // than kPatience windows to close (then tighten, else branch).
  static constexpr int kTripletsPerRound = 30;
  static constexpr int kCertifyEvery = 20;
  static constexpr std::size_t kWindow = 10;
  static constexpr double kPatience = 3.0;

  const Problem& p_;
  const std::vector<std::uint8_t>& allowed_;
  Budget& budget_;
  double share_;
  int K_;
  std::vector<Triplet> triangles_, triplets_;
  std::vector<std::uint8_t> used_;
  std::vector<std::vector<int>> lists_;
  std::vector<std::vector<double>> eff_;
  std::vector<double> phi_, m_a_, m_b_, best_a_, best_b_;
  std::vector<double> b1_, b2_, b3_, mm1_, mm2_, mm3_, row_, pair_top_, pair_at_;
  std::vector<int> labels_, candidate_labels_, incumbent_labels_;
  double incumbent_ = kMinusInf;
  double proven_ = kMinusInf;
  long long nodes_ = 0;
};

struct Solution {
  std::vector<int> states;
  double bound = 0.0;
  bool out_of_time = false, out_of_nodes = false;
};

// Folds the fixed nodes, solves every component, puts the states back together.
Solution solve_reduced(const Problem& p, const std::vector<std::uint8_t>& allowed, bool split,
                       Budget& budget) {
  const Split parts = split_problem(p, allowed, split);
  double constant = 0.0;
  const std::vector<Component> comps = build_components(p, allowed, parts, &constant);
  Solution out;
  out.states = parts.fixed;
  out.bound = constant;
  const double share = 1.0 / std::max<std::size_t>(1, comps.size());
  for (const Component& c : comps) {
    ComponentResult r;
    if (c.problem.n == 1 && c.problem.pairs.empty()) {  // a lone node: its best state
      int best = -1;
      for (int s = 0; s < p.K; ++s)
        if (c.allowed[s] && (best < 0 || c.problem.unary[s] > c.problem.unary[best])) best = s;
      r.states = {best};
      r.bound = c.problem.unary[best];
    } else {
      BranchAndBound search(c.problem, c.allowed, budget, share);
      r = search.run();
    }
    for (int x = 0; x < c.problem.n; ++x) out.states[c.nodes[x]] = r.states[x];
    out.bound += r.bound;
    out.out_of_time = out.out_of_time || r.out_of_time;
    out.out_of_nodes = out.out_of_nodes || r.out_of_nodes;
  }
  return out;
}

std::vector<std::uint8_t> reduced_states(const Problem& p, const ExactParams& params,
                                         int* removed) {
  std::vector<std::uint8_t> allowed(static_cast<std::size_t>(p.n) * p.K, 1);
  *removed = params.eliminate_dead_ends ? eliminate_dead_ends(p, allowed) : 0;
  return allowed;
}

void check_mode(const ExactParams& params) {
  if (params.constraint == LabelConstraint::any)
    throw InvalidArgument("the exact solver handles exactly_one and at_most_one only",
                          "solve_exact");
}

}  // namespace

ExactReduction reduce_for_exact(const Energy& energy, const ExactParams& params) {
  validate_energy(energy);
  check_mode(params);
  const Problem p = merged_problem(energy, params.constraint == LabelConstraint::at_most_one);
  ExactReduction out;
  out.num_states = p.K;
  out.allowed = reduced_states(p, params, &out.removed);
  const Split parts = split_problem(p, out.allowed, params.split_components);
  out.component = parts.component;
  out.num_components = parts.num_components;
  return out;
}

Labeling solve_exact(const Energy& energy, const ExactParams& params) {
  validate_energy(energy);
  check_mode(params);
  const auto start = std::chrono::steady_clock::now();
  const int N = energy.num_nodes, K = energy.num_labels;
  const bool with_none = params.constraint == LabelConstraint::at_most_one;
  Labeling result;
  result.stats.method = "exact";
  result.label.assign(N, 0);
  double bound = 0.0;
  bool optimal = true;
  if (N > 0) {
    const Problem p = merged_problem(energy, with_none);
    Budget budget{&params, start};
    int removed = 0;
    const std::vector<std::uint8_t> allowed = reduced_states(p, params, &removed);
    Solution s = solve_reduced(p, allowed, params.split_components, budget);
    const auto within = [&](const Solution& x) {
      const double value = p.score(x.states);
      return x.bound - value <= params.relative_gap * (1.0 + std::abs(value));
    };
    if (params.split_components && !s.out_of_time && !s.out_of_nodes && !within(s)) {
      // The components' tolerances added up beyond the whole one (values of opposite signs):
      // one search over all undecided nodes.
      s = solve_reduced(p, allowed, false, budget);
    }
    optimal = !s.out_of_time && !s.out_of_nodes;
    result.stats.status = s.out_of_time    ? SolveStatus::time_limit
                          : s.out_of_nodes ? SolveStatus::feasible
                                           : SolveStatus::optimal;
    result.label = s.states;
    bound = s.bound;
    result.stats.iterations = budget.nodes;
    if (with_none)
      for (int& l : result.label)
        if (l == K) l = -1;
  }
  result.y = Eigen::MatrixXd::Zero(N, K);
  for (int i = 0; i < N; ++i)
    if (result.label[i] >= 0) result.y(i, result.label[i]) = 1.0;
  result.stats.objective = energy.evaluate(result.label);
  result.stats.bound = std::max(bound, result.stats.objective);
  result.persistent.assign(static_cast<std::size_t>(N) * K, optimal ? 1 : 0);
  result.stats.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace scenelab
