// GLPK mixed-integer programs for the labelling problem: the paper's linearization and the tight
// local-polytope formulation (see mip.hpp and docs/inference.md), a warm start handed to GLPK as
// its first incumbent from the branch-and-bound callback, a wall-clock limit, and the best bound
// tracked in the callback so that a stopped solve still reports its gap.
#include "scenelab/inference/mip.hpp"

#include <glpk.h>

#include <chrono>
#include <cmath>
#include <limits>

#include "glpk_model.hpp"
#include "scenelab/core/error.hpp"
#include "scenelab/inference/qpbo.hpp"

namespace scenelab {

namespace inference_detail {

int GlpkModel::add_col(double objective, bool binary, int a, int b) {
  objective_.push_back(objective);
  binary_.push_back(binary);
  product_of_.push_back({a, b});
  return static_cast<int>(objective_.size());
}

int GlpkModel::add_row(int type, double lower, double upper) {
  row_type_.push_back(type);
  row_lower_.push_back(lower);
  row_upper_.push_back(upper);
  return static_cast<int>(row_type_.size());
}

void GlpkModel::coef(int row, int col, double value) {
  ia_.push_back(row);
  ja_.push_back(col);
  ar_.push_back(value);
}

GlpkModel::GlpkModel(const Energy& energy, LabelConstraint constraint, MipFormulation formulation)
    : num_nodes_(energy.num_nodes), num_labels_(energy.num_labels) {
  const int N = energy.num_nodes, K = energy.num_labels;
  ia_.push_back(0);
  ja_.push_back(0);
  ar_.push_back(0.0);
  for (int i = 0; i < N; ++i)
    for (int k = 0; k < K; ++k) add_col(energy.unary(i, k), true);
  auto y = [&](int i, int k) { return 1 + i * K + k; };
  if (constraint != LabelConstraint::any)
    for (int i = 0; i < N; ++i) {
      const int r = constraint == LabelConstraint::exactly_one ? add_row(GLP_FX, 1.0, 1.0)
                                                               : add_row(GLP_UP, 0.0, 1.0);
      for (int k = 0; k < K; ++k) coef(r, y(i, k), 1.0);
    }
  if (formulation == MipFormulation::paper) {
    for (int e = 0; e < energy.num_edges(); ++e) {
      const int i = energy.edges[e].i, j = energy.edges[e].j;
      for (int l = 0; l < K; ++l)
        for (int k = 0; k < K; ++k) {
          const double p = energy.pair(e, l, k);
          if (p == 0.0) continue;
          const int z = add_col(p, true, y(i, l) - 1, y(j, k) - 1);
          int r = add_row(GLP_UP, 0.0, 0.0);  // z - y_il <= 0
          coef(r, z, 1.0);
          coef(r, y(i, l), -1.0);
          r = add_row(GLP_UP, 0.0, 0.0);  // z - y_jk <= 0
          coef(r, z, 1.0);
          coef(r, y(j, k), -1.0);
          r = add_row(GLP_UP, 0.0, 1.0);  // y_il + y_jk - z <= 1
          coef(r, y(i, l), 1.0);
          coef(r, y(j, k), 1.0);
          coef(r, z, -1.0);
        }
    }
    return;
  }
  std::vector<int> order;
  std::vector<double> table;
  for_each_merged_pair(energy, order, table, [&](int a, int b, const double* t) {
    if (constraint == LabelConstraint::any) {
      for (int l = 0; l < K; ++l)
        for (int k = 0; k < K; ++k) {
          const double p = t[l * K + k];
          if (p == 0.0) continue;
          const int z = add_col(p, false, y(a, l) - 1, y(b, k) - 1);
          if (p > 0) {
            int r = add_row(GLP_UP, 0.0, 0.0);
            coef(r, z, 1.0);
            coef(r, y(a, l), -1.0);
            r = add_row(GLP_UP, 0.0, 0.0);
            coef(r, z, 1.0);
            coef(r, y(b, k), -1.0);
          } else {
            const int r = add_row(GLP_UP, 0.0, 1.0);
            coef(r, y(a, l), 1.0);
            coef(r, y(b, k), 1.0);
            coef(r, z, -1.0);
          }
        }
      return;
    }
    bool all_zero = true;
    for (int s = 0; s < K * K; ++s) all_zero = all_zero && t[s] == 0.0;
    if (all_zero) return;
    const int first = static_cast<int>(objective_.size()) + 1;
    for (int l = 0; l < K; ++l)
      for (int k = 0; k < K; ++k) add_col(t[l * K + k], false, y(a, l) - 1, y(b, k) - 1);
    const bool exact = constraint == LabelConstraint::exactly_one;
    for (int l = 0; l < K; ++l) {  // sum_k z(l,k) - y_al  (= 0, or <= 0)
      const int r = exact ? add_row(GLP_FX, 0.0, 0.0) : add_row(GLP_UP, 0.0, 0.0);
      for (int k = 0; k < K; ++k) coef(r, first + l * K + k, 1.0);
      coef(r, y(a, l), -1.0);
    }
    for (int k = 0; k < K; ++k) {  // sum_l z(l,k) - y_bk  (= 0, or <= 0)
      const int r = exact ? add_row(GLP_FX, 0.0, 0.0) : add_row(GLP_UP, 0.0, 0.0);
      for (int l = 0; l < K; ++l) coef(r, first + l * K + k, 1.0);
      coef(r, y(b, k), -1.0);
    }
    if (!exact) {  // z(none, none) >= 0
      const int r = add_row(GLP_LO, -1.0, 0.0);
      for (int s = 0; s < K * K; ++s) coef(r, first + s, 1.0);
      for (int l = 0; l < K; ++l) coef(r, y(a, l), -1.0);
      for (int k = 0; k < K; ++k) coef(r, y(b, k), -1.0);
    }
  });
}

glp_prob* GlpkModel::create() const {
  glp_prob* lp = glp_create_prob();
  glp_set_obj_dir(lp, GLP_MAX);
  const int n = static_cast<int>(objective_.size()), m = static_cast<int>(row_type_.size());
  if (n > 0) glp_add_cols(lp, n);
  if (m > 0) glp_add_rows(lp, m);
  for (int c = 1; c <= n; ++c) {
    glp_set_obj_coef(lp, c, objective_[c - 1]);
    glp_set_col_bnds(lp, c, GLP_DB, 0.0, 1.0);
    if (binary_[c - 1]) glp_set_col_kind(lp, c, GLP_BV);
  }
  for (int r = 1; r <= m; ++r)
    glp_set_row_bnds(lp, r, row_type_[r - 1], row_lower_[r - 1], row_upper_[r - 1]);
  if (ia_.size() > 1)
    glp_load_matrix(lp, static_cast<int>(ia_.size()) - 1, ia_.data(), ja_.data(), ar_.data());
  return lp;
}

std::vector<double> GlpkModel::point(const Eigen::MatrixXd& y) const {
  std::vector<double> x(objective_.size() + 1, 0.0);
  const int V = num_nodes_ * num_labels_;
  for (int v = 0; v < V; ++v) x[v + 1] = y(v / num_labels_, v % num_labels_) >= 1.0 ? 1.0 : 0.0;
  for (std::size_t c = V; c < objective_.size(); ++c)
    x[c + 1] = x[product_of_[c].first + 1] * x[product_of_[c].second + 1];
  return x;
}

Eigen::MatrixXd one_label_y(const std::vector<int>& labels, int num_labels) {
  Eigen::MatrixXd y = Eigen::MatrixXd::Zero(static_cast<int>(labels.size()), num_labels);
  for (std::size_t i = 0; i < labels.size(); ++i)
    if (labels[i] >= 0) y(static_cast<int>(i), labels[i]) = 1.0;
  return y;
}

std::vector<int> labels_of(const Eigen::MatrixXd& y) {
  std::vector<int> labels(y.rows(), -1);
  for (int i = 0; i < y.rows(); ++i)
    for (int k = 0; k < y.cols(); ++k)
      if (y(i, k) == 1.0) {
        labels[i] = k;
        break;
      }
  return labels;
}

Eigen::MatrixXd start_point(const Energy& energy, LabelConstraint constraint,
                            const Labeling* warm_start) {
  const int N = energy.num_nodes, K = energy.num_labels;
  if (warm_start && warm_start->y.rows() == N && warm_start->y.cols() == K &&
      (constraint == LabelConstraint::any || static_cast<int>(warm_start->label.size()) == N)) {
    if (constraint == LabelConstraint::any)
      return (warm_start->y.array() >= 1.0).cast<double>().matrix();
    std::vector<int> labels = warm_start->label;
    for (int i = 0; i < N; ++i) {
      if (labels[i] < -1 || labels[i] >= K)
        throw InvalidArgument("warm start label " + std::to_string(labels[i]) + " of node " +
                                  std::to_string(i) + " is outside -1.." + std::to_string(K - 1),
                              "solve_mip");
      if (labels[i] < 0 && constraint == LabelConstraint::exactly_one)
        energy.unary.row(i).maxCoeff(&labels[i]);
    }
    return one_label_y(labels, K);
  }
  if (warm_start)
    throw InvalidArgument("warm start has the wrong shape for this energy", "solve_mip");
  // No start given: the best unary choice per node (used only when GLPK finds nothing).
  Eigen::MatrixXd y = Eigen::MatrixXd::Zero(N, K);
  for (int i = 0; i < N; ++i) {
    if (constraint == LabelConstraint::any) {
      for (int k = 0; k < K; ++k) y(i, k) = energy.unary(i, k) > 0 ? 1.0 : 0.0;
    } else {
      int best = 0;
      const double value = energy.unary.row(i).maxCoeff(&best);
      if (constraint == LabelConstraint::exactly_one || value > 0) y(i, best) = 1.0;
    }
  }
  return y;
}

}  // namespace inference_detail

namespace {

struct CallbackData {
  const std::vector<double>* warm = nullptr;
  bool given = false;
  double bound = std::numeric_limits<double>::infinity();
  long long nodes = 0;
};

void on_branch_and_bound(glp_tree* tree, void* info) {
  auto* data = static_cast<CallbackData*>(info);
  if (glp_ios_reason(tree) == GLP_IHEUR && data->warm && !data->given) {
    glp_ios_heur_sol(tree, data->warm->data());
    data->given = true;
  }
  const int best = glp_ios_best_node(tree);
  if (best != 0) data->bound = std::min(data->bound, glp_ios_node_bound(tree, best));
  int active = 0, current = 0, total = 0;
  glp_ios_tree_size(tree, &active, &current, &total);
  data->nodes = total;
}

}  // namespace

Labeling solve_mip(const Energy& energy, const MipParams& params) {
  using namespace inference_detail;
  validate_energy(energy);
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  const int N = energy.num_nodes, K = energy.num_labels;
  const Eigen::MatrixXd fallback = start_point(energy, params.constraint, params.warm_start);

  Labeling result;
  result.stats.method = std::string("mip_") + to_string(params.formulation);
  result.y = fallback;
  result.stats.status = SolveStatus::time_limit;
  result.stats.bound = std::numeric_limits<double>::infinity();

  const GlpkModel model(energy, params.constraint, params.formulation);
  const std::vector<double> warm = model.point(fallback);
  GlpkProblem lp(model.create());

  auto remaining_ms = [&]() -> int {
    if (params.time_limit_seconds <= 0) return std::numeric_limits<int>::max();
    return static_cast<int>(std::max(1.0, 1000.0 * (params.time_limit_seconds - elapsed())));
  };
  bool stopped = false;
  if (N > 0) {
    glp_smcp smcp;
    glp_init_smcp(&smcp);
    smcp.msg_lev = GLP_MSG_OFF;
    smcp.meth = GLP_DUALP;
    smcp.tm_lim = remaining_ms();
    const int code = glp_simplex(lp.get(), &smcp);
    if (code == GLP_ETMLIM) {
      stopped = true;
    } else if (code != 0 || glp_get_status(lp.get()) != GLP_OPT) {
      throw SolverError("GLPK simplex failed (code " + std::to_string(code) + ", status " +
                            std::to_string(glp_get_status(lp.get())) + ")",
                        "solve_mip");
    } else {
      result.stats.bound = glp_get_obj_val(lp.get());
    }
  }
  CallbackData data;
  data.warm = params.warm_start ? &warm : nullptr;
  if (N > 0 && !stopped) {
    glp_iocp iocp;
    glp_init_iocp(&iocp);
    iocp.msg_lev = GLP_MSG_OFF;
    iocp.presolve = GLP_OFF;
    iocp.tm_lim = remaining_ms();
    iocp.cb_func = on_branch_and_bound;
    iocp.cb_info = &data;
    const int code = glp_intopt(lp.get(), &iocp);
    const int status = glp_mip_status(lp.get());
    if (code != 0 && code != GLP_ETMLIM)
      throw SolverError("GLPK branch and bound failed (code " + std::to_string(code) + ")",
                        "solve_mip");
    if (status == GLP_OPT || status == GLP_FEAS) {
      for (int i = 0; i < N; ++i)
        for (int k = 0; k < K; ++k)
          result.y(i, k) = glp_mip_col_val(lp.get(), 1 + i * K + k) > 0.5 ? 1.0 : 0.0;
    }
    if (code == 0 && status == GLP_OPT) {
      result.stats.status = SolveStatus::optimal;
    } else if (code == GLP_ETMLIM) {
      result.stats.status = SolveStatus::time_limit;
      result.stats.bound = std::min(result.stats.bound, data.bound);
    } else {
      result.stats.status = SolveStatus::feasible;
      result.stats.bound = std::min(result.stats.bound, data.bound);
    }
  } else if (N == 0) {
    result.stats.status = SolveStatus::optimal;
  }
  result.stats.objective = energy.evaluate(result.y);
  if (result.stats.status == SolveStatus::optimal) {
    result.stats.bound = result.stats.objective;
  } else {
    if (!std::isfinite(result.stats.bound)) result.stats.bound = solve_qpbo(energy).stats.bound;
    result.stats.bound = std::max(result.stats.bound, result.stats.objective);
  }
  result.label = labels_of(result.y);
  result.persistent.assign(static_cast<std::size_t>(N) * K,
                           result.stats.status == SolveStatus::optimal ? 1 : 0);
  result.stats.iterations = data.nodes;
  result.stats.seconds = elapsed();
  return result;
}

}  // namespace scenelab
