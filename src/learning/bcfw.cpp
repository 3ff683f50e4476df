// The compiled part of learning/bcfw.hpp. Per example i the algorithm keeps the block
// w_i = psi_i(ybar) / (lambda n) of the current iterate and its loss term l_i; a step moves
// (w_i, l_i) towards the oracle's corner (w_s, l_s) by the exact line-search gamma. Corners are
// cached per example; between oracle passes, cheap steps towards the most violated cached
// corner make progress on the same dual at the cost of a few dot products.
#include "scenelab/learning/bcfw.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <numeric>
#include <random>

#include "scenelab/core/error.hpp"

namespace scenelab {

TrainResult train_bcfw(Model& model, const std::vector<TrainingExample>& examples,
                       const BcfwParams& params) {
  if (params.C <= 0.0) throw InvalidArgument("C must be positive", "train_bcfw");
  if (params.passes < 1) throw InvalidArgument("passes must be at least 1", "train_bcfw");
  const auto start = std::chrono::steady_clock::now();
  const Eigen::Index D = model.num_weights();
  const int n = static_cast<int>(examples.size());
  const double lambda = 1.0 / params.C;
  const Eigen::VectorXd w0 = params.prior.size() == D ? params.prior : Eigen::VectorXd::Zero(D);
  TrainResult result;
  model.w = w0;
  if (n == 0) {
    result.w = model.w;
    result.converged = true;
    return result;
  }

  Eigen::VectorXd v = Eigen::VectorXd::Zero(D);  // w = w0 + v
  std::vector<Eigen::VectorXd> v_block(static_cast<std::size_t>(n), Eigen::VectorXd::Zero(D));
  std::vector<double> l_block(static_cast<std::size_t>(n), 0.0);
  double l = 0.0;
  Eigen::VectorXd v_avg = Eigen::VectorXd::Zero(D);
  long long steps = 0;
  OracleOptions options;
  options.node_only_constraint = params.node_only_constraint;
  options.round = params.round_oracle;
  options.exact = params.exact_oracle;
  options.exact_time_limit = params.exact_time_limit;
  options.exact_max_nodes = params.exact_max_nodes;
  const SeparationOracle oracle = default_oracle(model, options);
  std::mt19937_64 rng(params.seed);
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  Eigen::VectorXd psi(D);

  struct Corner {
    Eigen::VectorXd v;  // psi / (lambda n)
    double l = 0.0;     // (delta - w0.psi) / n
    long long last_used = 0;
  };
  std::vector<std::vector<Corner>> cache(static_cast<std::size_t>(n));
  const bool caching = params.cache_size > 0 && params.cache_passes > 0;
  long long clock = 0;

  // One line-search step of block i towards corner (v_s, l_s); returns the block gap before it.
  auto step = [&](int i, const Eigen::VectorXd& v_s, double l_s) {
    Eigen::VectorXd& vi = v_block[static_cast<std::size_t>(i)];
    double& li = l_block[static_cast<std::size_t>(i)];
    const Eigen::VectorXd diff = vi - v_s;
    const double block_gap = lambda * diff.dot(v) - li + l_s;
    const double denom = lambda * diff.squaredNorm();
    const double gamma = denom > 0.0 ? std::clamp(block_gap / denom, 0.0, 1.0) : 1.0;
    if (gamma > 0.0) {
      v -= gamma * diff;
      l += gamma * (l_s - li);
      vi -= gamma * diff;
      li += gamma * (l_s - li);
    }
    ++steps;
    if (params.average) {
      const double rho = 2.0 / (static_cast<double>(steps) + 1.0);
      v_avg = (1.0 - rho) * v_avg + rho * v;
    }
    return block_gap;
  };
  if (params.warm_start) {
    const BcfwState& ws = *params.warm_start;
    if (ws.C <= 0.0 || ws.v_block.size() != static_cast<std::size_t>(n) ||
        ws.l_block.size() != static_cast<std::size_t>(n) ||
        ws.corners.size() != static_cast<std::size_t>(n))
      throw InvalidArgument(
          "warm start: the state is not from a run on these " + std::to_string(n) + " examples",
          "train_bcfw");
    const double scale = params.C / ws.C;
    for (int i = 0; i < n; ++i) {
      const auto si = static_cast<std::size_t>(i);
      if (ws.v_block[si].size() != D)
        throw InvalidArgument("warm start: block " + std::to_string(i) + " has " +
                                  std::to_string(ws.v_block[si].size()) + " weights, the model " +
                                  std::to_string(D),
                              "train_bcfw");
      v_block[si] = scale * ws.v_block[si];
      l_block[si] = ws.l_block[si];
      v += v_block[si];
      l += l_block[si];
      if (params.cache_size > 0)
        for (const auto& [cv, cl] : ws.corners[si])
          if (static_cast<int>(cache[si].size()) < params.cache_size)
            cache[si].push_back(Corner{scale * cv, cl, ++clock});
    }
    v_avg = v;
  }
  auto remember = [&](int i, Eigen::VectorXd v_s, double l_s) {
    auto& c = cache[static_cast<std::size_t>(i)];
    for (Corner& k : c)
      if (std::abs(k.l - l_s) <= 1e-12 * (1.0 + std::abs(l_s)) &&
          (k.v - v_s).squaredNorm() <= 1e-18 * (1.0 + v_s.squaredNorm())) {
        k.last_used = ++clock;
        return;
      }
    if (static_cast<int>(c.size()) >= params.cache_size) {
      auto oldest = std::min_element(c.begin(), c.end(), [](const Corner& a, const Corner& b) {
        return a.last_used < b.last_used;
      });
      c.erase(oldest);
    }
    c.push_back(Corner{std::move(v_s), l_s, ++clock});
  };

  for (int pass = 1; pass <= params.passes; ++pass) {
    std::shuffle(order.begin(), order.end(), rng);
    double gap = 0.0, loss_sum = 0.0;
    for (int i : order) {
      const TrainingExample& ex = examples[static_cast<std::size_t>(i)];
      model.w = w0 + v;
      const Energy energy = loss_augmented_energy(model, ex);
      const Labeling ybar = oracle(energy);
      psi.setZero();
      add_psi_difference(model, ex.scene, ex.y, ybar.y, energy, 1.0, psi);
      const double delta = hamming_loss(ex.y, ybar.y, ex.node_weight);
      loss_sum += delta;
      // Corner of block i: v_s = psi / (lambda n); its loss term folds in the prior,
      // H_i(w0 + v) = max_y [Delta - w0.psi] - v.psi.
      Eigen::VectorXd v_s = psi / (lambda * n);
      const double l_s = (delta - w0.dot(psi)) / n;
      gap += step(i, v_s, l_s);
      if (caching) remember(i, std::move(v_s), l_s);
    }
    if (caching) {
      for (int round = 0; round < params.cache_passes; ++round) {
        for (int i : order) {
          auto& c = cache[static_cast<std::size_t>(i)];
          if (c.empty()) continue;
          const Eigen::VectorXd& vi = v_block[static_cast<std::size_t>(i)];
          const double base = lambda * vi.dot(v) - l_block[static_cast<std::size_t>(i)];
          int best = -1;
          double best_gap = 0.0;
          for (std::size_t k = 0; k < c.size(); ++k) {
            const double g = base - lambda * c[k].v.dot(v) + c[k].l;
            if (g > best_gap) {
              best_gap = g;
              best = static_cast<int>(k);
            }
          }
          if (best < 0) continue;
          Corner& corner = c[static_cast<std::size_t>(best)];
          corner.last_used = ++clock;
          step(i, corner.v, corner.l);
        }
      }
    }
    IterationRecord rec;
    rec.iteration = pass;
    rec.dual_objective = -lambda / 2.0 * v.squaredNorm() + l;
    rec.primal_objective = rec.dual_objective + gap;
    rec.violation = gap;
    rec.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    result.history.push_back(rec);
    result.training_loss = loss_sum / n;
    if (params.progress)
      std::fprintf(stderr, "bcfw pass %d  dual %.6g  gap %.3g  train loss %.4f  %.1f s\n", pass,
                   rec.dual_objective, gap, result.training_loss, rec.seconds);
    if (gap <= params.gap_tolerance) {
      result.converged = true;
      break;
    }
  }
  if (params.final_state) {
    BcfwState& st = *params.final_state;
    st.C = params.C;
    st.v_block = v_block;
    st.l_block = l_block;
    st.corners.assign(static_cast<std::size_t>(n), {});
    for (int i = 0; i < n; ++i)
      for (const Corner& c : cache[static_cast<std::size_t>(i)])
        st.corners[static_cast<std::size_t>(i)].emplace_back(c.v, c.l);
  }
  model.w = w0 + (params.average ? v_avg : v);
  result.w = model.w;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace scenelab
