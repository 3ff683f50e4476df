// QPBO: the roof dual of the labelling problem WITHOUT the one-label constraint (mode `any`),
// solved as one max-flow on the doubled graph (a node for every indicator x_ik and one for its
// complement) with Boost.Graph. The graph construction is our own (docs/inference.md derives it);
// it also holds the rules that turn the half-integral relaxation into labels.
#pragma once

#include <memory>
#include <vector>

#include "scenelab/core/energy.hpp"

namespace scenelab {

/// Which Boost.Graph max-flow routine solves the cut.
enum class MaxFlowAlgorithm { boykov_kolmogorov, push_relabel };

const char* to_string(MaxFlowAlgorithm algorithm);

struct QpboParams {
  /// Push-relabel (first phase, after a greedy start) measured 3-5x faster than Boykov-Kolmogorov
  /// on the random-model home scenes and scaling graphs; on a trained model's energies almost
  /// nothing is left for the flow and both take the same time (docs/results.md, "Inference").
  MaxFlowAlgorithm algorithm = MaxFlowAlgorithm::push_relabel;
  /// Before the max-flow, fix every indicator whose linear score outweighs all its pair terms
  /// (strict dominance, cascading; docs/inference.md). Such an indicator has the same value in
  /// every optimum of the roof-dual LP, so y, the bound and the persistencies are those of the
  /// plain graph (up to rounding); only the graph is smaller. false: the plain graph.
  bool fix_dominated = true;
};

/// Solves the roof dual of max f(y) over y in {0,1}^{N x K} (no label constraint). Keeps its flow
/// graph buffers between calls, so a solver reused over many energies (training's loss-augmented
/// inference) does not reallocate. Not thread safe: use one solver per thread.
///
/// The returned Labeling has
///  - y in {0, 0.5, 1}: an optimal solution of the roof-dual LP (half-integral), read from the
///    minimum cut with the largest source side, so the same for both max-flow routines;
///  - persistent[i*K+k] = 1 where y_ik is integral: by weak persistency, some optimum of the
///    unconstrained problem agrees with ALL the integral entries at once;
///  - stats.bound = the roof-dual value, an upper bound on max f in mode `any` (hence also in the
///    one-label modes). It equals the LP objective at y where, for each merged pair term p of
///    indicators (a, b), the product y_a y_b is linearized as min(y_a, y_b) if p > 0 and
///    max(0, y_a + y_b - 1) if p < 0 (pairs (i,j) and (j,i) are merged first);
///  - label = round_to_one_label(result, energy), and stats.objective = f(label), the score of that
///    feasible one-label point (a lower bound on the one-label optimum);
///  - stats.status = optimal when every y is integral (then y is an optimum of mode `any`), else
///    relaxed; stats.iterations = number of flow-graph arcs (reverse arcs included) after the
///    dominance pre-fixing, 0 when every indicator was fixed.
class QpboSolver {
 public:
  explicit QpboSolver(QpboParams params = {});
  ~QpboSolver();
  QpboSolver(QpboSolver&&) noexcept;
  QpboSolver& operator=(QpboSolver&&) noexcept;

  /// Throws InvalidArgument (via validate_energy) for an invalid energy.
  Labeling solve(const Energy& energy);

  const QpboParams& params() const { return params_; }
  /// Seconds the last solve() spent building the flow graph (posiform, arcs, CSR arrays and, for
  /// Boykov-Kolmogorov, the greedy start), out of its stats.seconds; for profiling.
  double last_build_seconds() const;
  /// Indicators the last solve() fixed by dominance before the max-flow (0 when
  /// QpboParams::fix_dominated is false).
  long long last_fixed() const;

 private:
  struct Buffers;
  QpboParams params_;
  std::unique_ptr<Buffers> buffers_;
};

/// One-shot convenience: QpboSolver(params).solve(energy).
Labeling solve_qpbo(const Energy& energy, const QpboParams& params = {});

/// The roof-dual LP objective at a half-integral y (see QpboSolver): what stats.bound equals.
/// Exposed for tests and for callers that post-process y.
double roof_dual_objective(const Energy& energy, const Eigen::MatrixXd& y);

/// The one-label rule for labelling experiments. Node i keeps label l when y_il = 1 is its only
/// 1. Every other node chooses among candidates: the labels with y = 1 when it has several, else
/// the labels with y = 0.5, else (all zero) every label. Undecided nodes start at their best
/// candidate by unary score, then iterated conditional modes over the undecided nodes (in index
/// order, each takes the candidate maximizing its unary plus its pairwise terms with the current
/// labels of its neighbours, both edge directions) until no label changes (at most 50 sweeps).
/// Deterministic; every node gets a label in 0..K-1 (the empty vector for 0 nodes).
std::vector<int> round_to_one_label(const Labeling& relaxed, const Energy& energy);

/// The paper's detection semantics: node i is predicted l iff y_il == 1 and it is its only 1;
/// otherwise -1 (unlabelled).
std::vector<int> detection_labels(const Labeling& relaxed);

}  // namespace scenelab

#include "scenelab/inference/detail/qpbo_impl.hpp"
