// Inline definitions for dual_qp.hpp. Variables alpha_0..alpha_{m-1} plus a slack s >= 0 with
// b_s = 0 and no quadratic term, so that sum alpha + s = C exactly; each step moves mass from the
// variable with the lowest gradient (among those > 0) to the one with the highest.
#pragma once

#include <algorithm>
#include <cmath>
#include <string>

#include "scenelab/core/error.hpp"

namespace scenelab {

inline DualQpResult solve_dual_qp(const Eigen::MatrixXd& G, const Eigen::VectorXd& b,
                                  const DualQpParams& params, const Eigen::VectorXd& warm) {
  const Eigen::Index m = b.size();
  if (G.rows() != m || G.cols() != m)
    throw InvalidArgument("Gram matrix is " + std::to_string(G.rows()) + "x" +
                          std::to_string(G.cols()) + ", expected " + std::to_string(m));
  if (!(params.C > 0.0)) throw InvalidArgument("C must be positive");
  const Eigen::Index n = m + 1;  // last index is the slack
  Eigen::VectorXd a = Eigen::VectorXd::Zero(n);
  for (Eigen::Index c = 0; c < std::min<Eigen::Index>(m, warm.size()); ++c)
    a[c] = std::max(0.0, warm[c]);
  double sum = a.head(m).sum();
  if (sum > params.C) {
    a.head(m) *= params.C / sum;
    sum = params.C;
  }
  a[m] = params.C - sum;
  Eigen::VectorXd g(n);
  g.head(m) = b - G * a.head(m);
  g[m] = 0.0;
  const double tol = params.tolerance * (1.0 + (m ? b.cwiseAbs().maxCoeff() : 0.0));

  DualQpResult result;
  long step = 0;
  double gap = 0.0;
  for (; step < params.max_steps; ++step) {
    // Working-set selection with second-order information (as in LIBSVM's WSS2): `up` has the
    // largest gradient; `down` (alpha > 0) maximises the objective gain of the pair step.
    Eigen::Index up = 0, down = -1, lowest = -1;
    for (Eigen::Index c = 1; c < n; ++c)
      if (g[c] > g[up]) up = c;
    double best_gain = -1.0;
    const double guu = up == m ? 0.0 : G(up, up);
    for (Eigen::Index c = 0; c < n; ++c) {
      if (a[c] <= 0.0) continue;
      if (lowest < 0 || g[c] < g[lowest]) lowest = c;
      const double diff = g[up] - g[c];
      if (diff <= 0.0) continue;
      const double eta = c == m || up == m ? (up == m ? (c == m ? 0.0 : G(c, c)) : guu)
                                           : guu + G(c, c) - 2.0 * G(up, c);
      const double gain = eta > 1e-12 ? diff * diff / eta : diff * a[c] * 1e12;
      if (gain > best_gain) {
        best_gain = gain;
        down = c;
      }
    }
    gap = lowest < 0 ? 0.0 : g[up] - g[lowest];
    if (gap <= tol || down < 0 || up == down) break;
    auto gram = [&](Eigen::Index r, Eigen::Index c) { return (r == m || c == m) ? 0.0 : G(r, c); };
    const double eta = gram(up, up) + gram(down, down) - 2.0 * gram(up, down);
    const double diff = g[up] - g[down];
    double t = eta > 1e-300 ? diff / eta : a[down];
    t = std::min(t, a[down]);
    if (t <= 0.0) break;
    a[up] += t;
    a[down] -= t;
    if (a[down] < 1e-300) a[down] = 0.0;
    // g = b - G alpha: moving t from down to up changes g by -t (G[:,up] - G[:,down]).
    if (up != m) g.head(m) -= t * G.col(up);
    if (down != m) g.head(m) += t * G.col(down);
  }
  result.alpha = a.head(m);
  result.objective = result.alpha.dot(b) - 0.5 * result.alpha.dot(G * result.alpha);
  result.gap = gap;
  result.steps = step;
  return result;
}

inline double dual_qp_kkt_violation(const Eigen::MatrixXd& G, const Eigen::VectorXd& b, double C,
                                    const Eigen::VectorXd& alpha) {
  const Eigen::Index m = b.size();
  double viol = 0.0;
  double sum = alpha.sum();
  viol = std::max(viol, sum - C);
  for (Eigen::Index c = 0; c < m; ++c) viol = std::max(viol, -alpha[c]);
  const Eigen::VectorXd g = b - G * alpha;
  // lambda: the common gradient value of the positive alphas when the sum is at C, else 0.
  double lambda = 0.0;
  if (sum >= C * (1.0 - 1e-12) && m > 0) {
    lambda = g.maxCoeff();
    lambda = std::max(lambda, 0.0);
  }
  for (Eigen::Index c = 0; c < m; ++c) {
    viol = std::max(viol, g[c] - lambda);
    if (alpha[c] > 1e-12 * C) viol = std::max(viol, lambda - g[c]);
  }
  return viol;
}

}  // namespace scenelab
