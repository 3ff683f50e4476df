// 1-slack cutting-plane structural SVM with margin rescaling (Joachims, Finley, Yu 2009), as the
// paper trains its MRF. The separation oracle (loss-augmented inference) is a pluggable
// function over an Energy; the Hamming loss over the N*K indicators is linear in y, so it folds
// into the unary scores. Every class counts in the loss (the authors' code skipped the last).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "scenelab/core/dataset.hpp"
#include "scenelab/core/energy.hpp"
#include "scenelab/inference/brute_force.hpp"
#include "scenelab/model/model.hpp"

namespace scenelab {

/// How the loss weighs the N*K indicators.
enum class LossKind {
  micro,  ///< Hamming over indicators / N (every node weighs the same)
  macro,  ///< as micro, each node weighted by 1 / (frequency of its true class), mean weight 1
};

/// Solves max_y f(y) over the relaxation the trainer uses (half-integral y allowed).
using SeparationOracle = std::function<Labeling(const Energy&)>;

/// One training scene, ready for the model.
struct TrainingExample {
  PreparedScene scene;
  Eigen::MatrixXd y;            ///< N x K 0/1 ground truth
  Eigen::VectorXd node_weight;  ///< per node loss weight (1 for micro)
};

struct TrainParams {
  double C = 1.0;
  double epsilon = 1e-3;  ///< stop when the new constraint is violated by <= epsilon
  int max_iterations = 500;
  int threads = 2;  ///< oracle threads over examples
  LossKind loss = LossKind::micro;
  /// Loss-augmented inference. Empty: QPBO (the paper) when the model has edges, exact
  /// per-node maximisation when it has none (the relaxation then is integral anyway).
  SeparationOracle oracle;
  LabelConstraint node_only_constraint = LabelConstraint::any;  ///< for the edge-free fast path
  /// Default oracle with edges: false = the QPBO relaxation (the paper, half-integral y);
  /// true = QPBO rounded to one label per node (integral, not the exact argmax).
  bool round_oracle = false;
  /// Labelings kept per example for cached constraints (0: off). Off by default: on the Cornell
  /// home data, cached constraints barely above epsilon slowed the bound's growth.
  int cache_size = 0;
  int drop_inactive_after = 50;  ///< remove constraints with alpha = 0 for this many iterations
  bool progress = false;         ///< one line per iteration on stderr
  /// Optional prior w0 (num_weights, or empty): minimise 1/2 |w - w0|^2 + C xi instead of
  /// 1/2 |w|^2 + C xi, and start from w0. Used to start context models from a node-only
  /// solution (ExperimentParams::init_from_node_only); empty = the paper's objective.
  Eigen::VectorXd prior;
};

struct IterationRecord {
  int iteration = 0;
  double dual_objective = 0.0;    ///< working-set QP optimum (a lower bound, nondecreasing)
  double primal_objective = 0.0;  ///< 1/2|w|^2 + C * (true violation) at the current w
  double violation = 0.0;         ///< b - w.a of the new constraint minus the working-set xi
  int working_set = 0;
  double seconds = 0.0;
  bool from_cache = false;  ///< the constraint came from the labeling cache, not the oracle
};

struct TrainResult {
  Eigen::VectorXd w;
  std::vector<IterationRecord> history;
  bool converged = false;
  double seconds = 0.0;
  double training_loss = 0.0;  ///< mean loss of the last oracle call's labelings
};

/// Loss Delta(y, ybar) = sum_i weight_i sum_k |y_ik - ybar_ik| / N (ybar may be fractional).
double hamming_loss(const Eigen::MatrixXd& y, const Eigen::MatrixXd& ybar,
                    const Eigen::VectorXd& node_weight);

/// The energy of loss-augmented inference: build_energy plus the loss folded into the unaries.
/// Its relaxed value at ybar equals f(x,ybar;w) + Delta(y,ybar) - constant, with the constant
/// returned in `constant` (sum_i weight_i sum_k y_ik / N).
Energy loss_augmented_energy(const Model& model, const TrainingExample& example,
                             double* constant = nullptr);

/// Per-node weights for `loss`, from the class frequencies of `labels` (all training nodes).
std::vector<double> class_loss_weights(const std::vector<const SegmentScene*>& scenes, int K,
                                       LossKind loss);

/// Examples for training `model` on scenes (nodes with label -1 must have been removed).
std::vector<TrainingExample> make_examples(const Model& model,
                                           const std::vector<const SegmentScene*>& scenes,
                                           LossKind loss);

/// out += scale * (Psi(x,y) - Psi(x,ybar)) for integral y, summing only over the edges where
/// z differs (the z of ybar as joint_feature picks them under `energy`).
void add_psi_difference(const Model& model, const PreparedScene& scene, const Eigen::MatrixXd& y,
                        const Eigen::MatrixXd& ybar, const Energy& energy, double scale,
                        Eigen::VectorXd& out);

/// Trains model.w in place (from zero) and returns the run's record.
TrainResult train_ssvm(Model& model, const std::vector<TrainingExample>& examples,
                       const TrainParams& params);

/// Default oracle: per-node exact maximisation for an energy without edges under `constraint`.
Labeling solve_without_edges(const Energy& energy, LabelConstraint constraint);

/// Which loss-augmented inference the trainers' default oracle runs.
struct OracleOptions {
  LabelConstraint node_only_constraint = LabelConstraint::any;  ///< energies without edges
  bool round = false;  ///< QPBO rounded to one label per node (integral y)
  bool exact = false;  ///< solve_exact, one label per node, with the budget below
  double exact_time_limit = 0.0;
  long long exact_max_nodes = 0;
};

/// The trainers' default separation oracle: the per-node maximisation for a model or an energy
/// without edges, else QPBO's relaxation (half-integral y; one solver per thread keeps its
/// buffers), rounded or exact as `options` say. Safe to call from several threads.
SeparationOracle default_oracle(const Model& model, const OracleOptions& options);

}  // namespace scenelab
