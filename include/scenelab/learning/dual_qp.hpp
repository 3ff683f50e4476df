// The small dense QP of the 1-slack cutting-plane method (hand-written: no library solves this
// exact box-simplex form for us cheaply). Dual of  min 1/2|w|^2 + C xi  s.t.  w.a_c >= b_c - xi:
//   max_alpha  sum_c alpha_c b_c - 1/2 alpha' G alpha   s.t. alpha >= 0, sum_c alpha_c <= C,
// G = [a_c . a_d]. Solved by SMO-style pair updates on the simplex with an explicit slack.
#pragma once

#include <Eigen/Core>

namespace scenelab {

struct DualQpParams {
  double C = 1.0;
  double tolerance = 1e-9;  ///< stop when max gradient gap <= tolerance * (1 + |b|_inf)
  long max_steps = 200000;
};

struct DualQpResult {
  Eigen::VectorXd alpha;   ///< one per constraint
  double objective = 0.0;  ///< dual value at alpha
  double gap = 0.0;        ///< max KKT violation (gradient gap) at the end
  long steps = 0;
};

/// Solves the dual above. `warm` (may be empty or shorter than b) is the starting alpha, scaled
/// down when it violates sum <= C. Throws InvalidArgument on size mismatch or C <= 0.
DualQpResult solve_dual_qp(const Eigen::MatrixXd& G, const Eigen::VectorXd& b,
                           const DualQpParams& params, const Eigen::VectorXd& warm = {});

/// The largest KKT violation of alpha: with g = b - G alpha and lambda = the multiplier of
/// sum <= C (0 when the sum is below C), max over c of  g_c - lambda  (for every c) and
/// lambda - g_c (for alpha_c > 0), and the infeasibility. 0 at the optimum.
double dual_qp_kkt_violation(const Eigen::MatrixXd& G, const Eigen::VectorXd& b, double C,
                             const Eigen::VectorXd& alpha);

}  // namespace scenelab

#include "scenelab/learning/detail/dual_qp_impl.hpp"
