// The compiled part of learning/bcfw.hpp. Per example i the algorithm keeps the block
// w_i = psi_i(ybar) / (lambda n) of the current iterate and its loss term l_i; a step moves
// (w_i, l_i) towards the oracle's corner (w_s, l_s) by the exact line-search gamma.
#include "scenelab/learning/bcfw.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <numeric>
#include <random>

#include "scenelab/core/error.hpp"
#include "scenelab/inference/qpbo.hpp"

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
  QpboSolver qpbo;
  std::mt19937_64 rng(params.seed);
  std::vector<int> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  Eigen::VectorXd psi(D);

  for (int pass = 1; pass <= params.passes; ++pass) {
    std::shuffle(order.begin(), order.end(), rng);
    double gap = 0.0, loss_sum = 0.0;
    for (int i : order) {
      const TrainingExample& ex = examples[static_cast<std::size_t>(i)];
      model.w = w0 + v;
      const Energy energy = loss_augmented_energy(model, ex);
      Labeling ybar;
      if (model.groups.empty() || energy.num_edges() == 0) {
        ybar = solve_without_edges(energy, params.node_only_constraint);
      } else {
        ybar = qpbo.solve(energy);
        if (params.round_oracle) {
          const std::vector<int> labels = round_to_one_label(ybar, energy);
          ybar.y.setZero();
          for (std::size_t r = 0; r < labels.size(); ++r)
            if (labels[r] >= 0) ybar.y(static_cast<Eigen::Index>(r), labels[r]) = 1.0;
        }
      }
      psi.setZero();
      add_psi_difference(model, ex.scene, ex.y, ybar.y, energy, 1.0, psi);
      const double delta = hamming_loss(ex.y, ybar.y, ex.node_weight);
      loss_sum += delta;
      // Corner of block i: v_s = psi / (lambda n); its loss term folds in the prior,
      // H_i(w0 + v) = max_y [Delta - w0.psi] - v.psi.
      const Eigen::VectorXd v_s = psi / (lambda * n);
      const double l_s = (delta - w0.dot(psi)) / n;
      Eigen::VectorXd& vi = v_block[static_cast<std::size_t>(i)];
      double& li = l_block[static_cast<std::size_t>(i)];
      const Eigen::VectorXd diff = vi - v_s;
      const double block_gap = lambda * diff.dot(v) - li + l_s;
      gap += block_gap;
      const double denom = lambda * diff.squaredNorm();
      const double gamma = denom > 0.0 ? std::clamp(block_gap / denom, 0.0, 1.0) : 1.0;
      const Eigen::VectorXd vi_new = (1.0 - gamma) * vi + gamma * v_s;
      const double li_new = (1.0 - gamma) * li + gamma * l_s;
      v += vi_new - vi;
      l += li_new - li;
      vi = vi_new;
      li = li_new;
      ++steps;
      if (params.average) {
        const double rho = 2.0 / (static_cast<double>(steps) + 1.0);
        v_avg = (1.0 - rho) * v_avg + rho * v;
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
  model.w = w0 + (params.average ? v_avg : v);
  result.w = model.w;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace scenelab
