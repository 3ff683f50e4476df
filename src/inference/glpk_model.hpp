// Private to src/inference: the GLPK model of a labelling problem (columns y then z, rows, the
// sparse matrix), built once and turned into a glp_prob, plus the helpers shared by the MIP and
// the exact solver. Never installed: it names GLPK types.
#pragma once

#include <glpk.h>

#include <memory>
#include <utility>
#include <vector>

#include "scenelab/core/energy.hpp"
#include "scenelab/inference/brute_force.hpp"
#include "scenelab/inference/mip.hpp"

namespace scenelab::inference_detail {

/// Owns a glp_prob.
class GlpkProblem {
 public:
  explicit GlpkProblem(glp_prob* lp) : lp_(lp) {}
  ~GlpkProblem() { glp_delete_prob(lp_); }
  GlpkProblem(const GlpkProblem&) = delete;
  GlpkProblem& operator=(const GlpkProblem&) = delete;
  glp_prob* get() const { return lp_; }

 private:
  glp_prob* lp_;
};

/// Columns 1..N*K are y_ik (row-major, binary); the rest are z columns, each the product of two
/// y columns (0-based indices kept in product_of_).
class GlpkModel {
 public:
  GlpkModel(const Energy& energy, LabelConstraint constraint, MipFormulation formulation);
  glp_prob* create() const;
  /// The full column vector (1-based, x[0] unused) of an integral y.
  std::vector<double> point(const Eigen::MatrixXd& y) const;
  int num_cols() const { return static_cast<int>(objective_.size()); }
  int num_rows() const { return static_cast<int>(row_type_.size()); }

 private:
  int add_col(double objective, bool binary, int a = -1, int b = -1);
  int add_row(int type, double lower, double upper);
  void coef(int row, int col, double value);

  int num_nodes_, num_labels_;
  std::vector<double> objective_;
  std::vector<char> binary_;
  std::vector<std::pair<int, int>> product_of_;
  std::vector<int> row_type_;
  std::vector<double> row_lower_, row_upper_;
  std::vector<int> ia_, ja_;
  std::vector<double> ar_;
};

Eigen::MatrixXd one_label_y(const std::vector<int>& labels, int num_labels);
std::vector<int> labels_of(const Eigen::MatrixXd& y);
/// The warm start as an integral y for `constraint`, or the best-unary point when none is given.
Eigen::MatrixXd start_point(const Energy& energy, LabelConstraint constraint,
                            const Labeling* warm_start);

}  // namespace scenelab::inference_detail
