// The compiled part of learning/ssvm.hpp: the cutting-plane loop, the threaded separation
// oracle and the sparse Psi difference (only edges whose z differ between the ground truth and
// the oracle's labeling contribute, which keeps late iterations cheap).
#include "scenelab/learning/ssvm.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "scenelab/core/error.hpp"
#include "scenelab/inference/exact.hpp"
#include "scenelab/inference/qpbo.hpp"
#include "scenelab/learning/dual_qp.hpp"

namespace scenelab {

double hamming_loss(const Eigen::MatrixXd& y, const Eigen::MatrixXd& ybar,
                    const Eigen::VectorXd& node_weight) {
  const Eigen::Index N = y.rows();
  if (N == 0) return 0.0;
  return ((y - ybar).cwiseAbs().rowwise().sum().array() * node_weight.array()).sum() /
         static_cast<double>(N);
}

Energy loss_augmented_energy(const Model& model, const TrainingExample& example, double* constant) {
  Energy energy = build_energy(model, example.scene);
  const Eigen::Index N = example.y.rows();
  double c = 0.0;
  if (N > 0) {
    // |y - ybar| = y + ybar (1 - 2y) for y in {0,1}: linear in ybar.
    for (Eigen::Index i = 0; i < N; ++i) {
      const double wi = example.node_weight[i] / static_cast<double>(N);
      for (Eigen::Index k = 0; k < example.y.cols(); ++k) {
        energy.unary(i, k) += wi * (1.0 - 2.0 * example.y(i, k));
        c += wi * example.y(i, k);
      }
    }
  }
  if (constant) *constant = c;
  return energy;
}

std::vector<double> class_loss_weights(const std::vector<const SegmentScene*>& scenes, int K,
                                       LossKind loss) {
  std::vector<double> weight(static_cast<std::size_t>(K), 1.0);
  if (loss == LossKind::micro) return weight;
  std::vector<double> count(static_cast<std::size_t>(K), 0.0);
  double total = 0.0;
  for (const auto* s : scenes)
    for (int l : s->labels)
      if (l >= 0 && l < K) {
        count[static_cast<std::size_t>(l)] += 1.0;
        total += 1.0;
      }
  // weight_k = total / (K_present * count_k): the mean weight over nodes is 1.
  int present = 0;
  for (double c : count) present += c > 0 ? 1 : 0;
  for (int k = 0; k < K; ++k)
    weight[static_cast<std::size_t>(k)] =
        count[static_cast<std::size_t>(k)] > 0
            ? total / (present * count[static_cast<std::size_t>(k)])
            : 1.0;
  return weight;
}

std::vector<TrainingExample> make_examples(const Model& model,
                                           const std::vector<const SegmentScene*>& scenes,
                                           LossKind loss) {
  const std::vector<double> cw = class_loss_weights(scenes, model.label_set.size(), loss);
  std::vector<TrainingExample> out;
  out.reserve(scenes.size());
  for (const auto* s : scenes) {
    TrainingExample ex;
    ex.scene = prepare_scene(model, *s);
    ex.y = target_matrix(model, *s);
    ex.node_weight = Eigen::VectorXd::Ones(s->num_nodes());
    for (int i = 0; i < s->num_nodes(); ++i) {
      const int l = s->labels[static_cast<std::size_t>(i)];
      if (l < 0)
        throw InvalidArgument("training node has no class (remove unlabelled nodes first)",
                              s->name + " node " + std::to_string(i));
      ex.node_weight[i] = cw[static_cast<std::size_t>(l)];
    }
    out.push_back(std::move(ex));
  }
  return out;
}

Labeling solve_without_edges(const Energy& energy, LabelConstraint constraint) {
  Labeling out;
  const int N = energy.num_nodes, K = energy.num_labels;
  out.y = Eigen::MatrixXd::Zero(N, K);
  out.label.assign(static_cast<std::size_t>(N), -1);
  out.persistent.assign(static_cast<std::size_t>(N) * K, 1);
  for (int i = 0; i < N; ++i) {
    int best = 0;
    for (int k = 1; k < K; ++k)
      if (energy.unary(i, k) > energy.unary(i, best)) best = k;
    if (constraint == LabelConstraint::any) {
      for (int k = 0; k < K; ++k)
        if (energy.unary(i, k) > 0.0) out.y(i, k) = 1.0;
      for (int k = 0; k < K && out.label[static_cast<std::size_t>(i)] < 0; ++k)
        if (out.y(i, k) > 0.0) out.label[static_cast<std::size_t>(i)] = k;
    } else if (constraint == LabelConstraint::exactly_one || energy.unary(i, best) > 0.0) {
      out.y(i, best) = 1.0;
      out.label[static_cast<std::size_t>(i)] = best;
    }
  }
  out.stats.method = "per_node";
  out.stats.objective = energy.evaluate(out.y);
  out.stats.bound = out.stats.objective;
  return out;
}

SeparationOracle default_oracle(const Model& model, const OracleOptions& options) {
  const LabelConstraint c = options.node_only_constraint;
  if (model.groups.empty()) return [c](const Energy& e) { return solve_without_edges(e, c); };
  return [options](const Energy& e) {
    if (e.num_edges() == 0) return solve_without_edges(e, options.node_only_constraint);
    Labeling lab;
    if (options.exact) {
      ExactParams xp;
      xp.time_limit_seconds = options.exact_time_limit;
      xp.max_nodes = options.exact_max_nodes;
      lab = solve_exact(e, xp);
    } else {
      thread_local QpboSolver solver;  // keeps its flow-graph buffers between calls
      lab = solver.solve(e);
      if (!options.round) return lab;
      lab.label = round_to_one_label(lab, e);
    }
    lab.y.setZero();
    for (int i = 0; i < e.num_nodes; ++i)
      if (lab.label[static_cast<std::size_t>(i)] >= 0)
        lab.y(i, lab.label[static_cast<std::size_t>(i)]) = 1.0;
    return lab;
  };
}

void add_psi_difference(const Model& model, const PreparedScene& scene, const Eigen::MatrixXd& y,
                        const Eigen::MatrixXd& ybar, const Energy& energy, double scale,
                        Eigen::VectorXd& out) {
  const int N = scene.num_nodes();
  if (N == 0) return;
  const int K = model.num_labels();
  const double s = scale / N;
  Eigen::Map<Eigen::MatrixXd> pn(out.data(), model.num_node_inputs(), K);
  pn.noalias() += s * (scene.x.transpose() * (y - ybar));
  const double se = s * model.edge_scale;
  for (std::size_t g = 0; g < model.groups.size(); ++g) {
    const EdgeGroup& group = model.groups[g];
    const int inputs = model.group_inputs(static_cast<int>(g));
    double* base = out.data() + model.group_offset(static_cast<int>(g));
    const Eigen::MatrixXd& phi = scene.phi[g];
    for (std::size_t e = 0; e < scene.edges.size(); ++e) {
      const int i = scene.edges[e].i, j = scene.edges[e].j;
      for (std::size_t p = 0; p < group.pairs.size(); ++p) {
        const auto [l, k] = group.pairs[p];
        const double zt = y(i, l) * y(j, k);
        const double a = ybar(i, l), b = ybar(j, k);
        const double zb =
            (a == 0.0 || b == 0.0)
                ? 0.0
                : relaxed_z(merged_pair_score(energy, scene.reverse, static_cast<int>(e), l, k), a,
                            b);
        const double dz = zt - zb;
        if (dz == 0.0) continue;
        Eigen::Map<Eigen::VectorXd>(base + static_cast<std::ptrdiff_t>(p) * inputs, inputs)
            .noalias() += (se * dz) * phi.row(static_cast<Eigen::Index>(e)).transpose();
      }
    }
  }
}

namespace {

struct OracleOutput {
  Eigen::VectorXd a;  // sum over examples of Psi(y) - Psi(ybar), / n
  double b = 0.0;     // mean loss
};

// Per example, the labelings the oracle returned recently (Joachims, Finley & Yu 2009, 1-slack
// with caching): a constraint built from the best cached labelings under the current w often
// is violated enough to add without calling the oracle.
struct LabelingCache {
  std::vector<std::vector<Eigen::MatrixXd>> entries;
  int capacity = 0;
};

// use_cache: pick each example's best cached labeling instead of calling the oracle.
OracleOutput run_oracle(const Model& model, const std::vector<TrainingExample>& examples,
                        const SeparationOracle& oracle, int threads, LabelingCache& cache,
                        bool use_cache) {
  const int n = static_cast<int>(examples.size());
  threads = std::max(1, std::min(threads, n));
  std::vector<OracleOutput> part(static_cast<std::size_t>(threads));
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(threads));
  auto work = [&](int t) {
    try {
      OracleOutput& o = part[static_cast<std::size_t>(t)];
      o.a = Eigen::VectorXd::Zero(model.num_weights());
      for (int e = t; e < n; e += threads) {
        const TrainingExample& ex = examples[static_cast<std::size_t>(e)];
        const Energy energy = loss_augmented_energy(model, ex);
        auto& entries = cache.entries[static_cast<std::size_t>(e)];
        Eigen::MatrixXd ybar;
        if (use_cache && !entries.empty()) {
          double best = -1e300;
          for (const auto& c : entries) {
            const double v = relaxed_value(energy, c);
            if (v > best) {
              best = v;
              ybar = c;
            }
          }
        } else {
          const Labeling lab = oracle(energy);
          if (lab.y.rows() != ex.y.rows() || lab.y.cols() != ex.y.cols())
            throw SolverError("oracle returned a labeling of the wrong size");
          ybar = lab.y;
          if (cache.capacity > 0) {
            if (static_cast<int>(entries.size()) >= cache.capacity) entries.erase(entries.begin());
            entries.push_back(ybar);
          }
        }
        add_psi_difference(model, ex.scene, ex.y, ybar, energy, 1.0 / n, o.a);
        o.b += hamming_loss(ex.y, ybar, ex.node_weight) / n;
      }
    } catch (...) {
      errors[static_cast<std::size_t>(t)] = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (auto& th : pool) th.join();
  for (auto& err : errors)
    if (err) std::rethrow_exception(err);
  OracleOutput total = std::move(part[0]);
  for (int t = 1; t < threads; ++t) {
    total.a += part[static_cast<std::size_t>(t)].a;
    total.b += part[static_cast<std::size_t>(t)].b;
  }
  return total;
}

}  // namespace

TrainResult train_ssvm(Model& model, const std::vector<TrainingExample>& examples,
                       const TrainParams& params) {
  if (examples.empty()) throw InvalidArgument("no training examples");
  if (!(params.C > 0.0)) throw InvalidArgument("C must be positive");
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  SeparationOracle oracle = params.oracle;
  if (!oracle) {
    OracleOptions options;
    options.node_only_constraint = params.node_only_constraint;
    options.round = params.round_oracle;
    oracle = default_oracle(model, options);
  }
  Eigen::VectorXd w0 = Eigen::VectorXd::Zero(model.num_weights());
  if (params.prior.size() > 0) {
    if (params.prior.size() != model.num_weights())
      throw InvalidArgument("prior has " + std::to_string(params.prior.size()) +
                            " weights, the model " + std::to_string(model.num_weights()));
    w0 = params.prior;
  }
  model.w = w0;
  TrainResult result;
  std::vector<Eigen::VectorXd> A;  // working set constraints a_c
  std::vector<double> B;
  std::vector<int> idle;  // iterations with alpha_c == 0
  Eigen::MatrixXd G(0, 0);
  Eigen::VectorXd alpha;
  double dual = 0.0;
  LabelingCache cache;
  cache.capacity = params.cache_size;
  cache.entries.resize(examples.size());
  for (int it = 1; it <= params.max_iterations; ++it) {
    const double wnorm2 = (model.w - w0).squaredNorm();
    double xi = 0.0;
    for (std::size_t c = 0; c < A.size(); ++c) xi = std::max(xi, B[c] - model.w.dot(A[c]));
    OracleOutput cut;
    bool from_cache = false;
    if (params.cache_size > 0 && it > 1) {
      cut = run_oracle(model, examples, oracle, params.threads, cache, true);
      from_cache = cut.b - model.w.dot(cut.a) > xi + params.epsilon;
    }
    if (!from_cache) cut = run_oracle(model, examples, oracle, params.threads, cache, false);
    const double new_violation = cut.b - model.w.dot(cut.a);
    result.training_loss = cut.b;
    IterationRecord rec;
    rec.iteration = it;
    rec.dual_objective = dual;
    // With a cached constraint the true most violated one is not known: carry the last bound.
    rec.primal_objective = from_cache && !result.history.empty()
                               ? result.history.back().primal_objective
                               : 0.5 * wnorm2 + params.C * std::max(0.0, new_violation);
    rec.from_cache = from_cache;
    rec.violation = new_violation - xi;
    rec.working_set = static_cast<int>(A.size());
    if (new_violation <= xi + params.epsilon) {
      rec.seconds = elapsed();
      result.history.push_back(rec);
      if (params.progress)
        std::fprintf(stderr,
                     "ssvm iter %d objective %.6g primal %.6g violation %.3g ws %d %.1fs "
                     "(converged)\n",
                     it, dual, rec.primal_objective, rec.violation, rec.working_set, rec.seconds);
      result.converged = true;
      break;
    }
    // Add the constraint and re-solve the working-set dual.
    const Eigen::Index m = static_cast<Eigen::Index>(A.size());
    Eigen::MatrixXd G2(m + 1, m + 1);
    G2.topLeftCorner(m, m) = G;
    for (Eigen::Index c = 0; c < m; ++c)
      G2(m, c) = G2(c, m) = cut.a.dot(A[static_cast<std::size_t>(c)]);
    G2(m, m) = cut.a.squaredNorm();
    G = std::move(G2);
    A.push_back(std::move(cut.a));
    B.push_back(cut.b);
    idle.push_back(0);
    // With a prior, the QP is over v = w - w0: v . a_c >= (b_c - w0 . a_c) - xi.
    Eigen::VectorXd b(static_cast<Eigen::Index>(B.size()));
    for (std::size_t c = 0; c < B.size(); ++c)
      b[static_cast<Eigen::Index>(c)] = B[c] - (params.prior.size() ? w0.dot(A[c]) : 0.0);
    Eigen::VectorXd warm = Eigen::VectorXd::Zero(m + 1);
    if (alpha.size() == m) warm.head(m) = alpha;
    DualQpParams qp;
    qp.C = params.C;
    // The QP needs to be accurate well below the outer tolerance only.
    qp.tolerance = std::min(1e-6, 0.01 * params.epsilon);
    const DualQpResult sol = solve_dual_qp(G, b, qp, warm);
    alpha = sol.alpha;
    dual = sol.objective;
    model.w = w0;
    for (std::size_t c = 0; c < A.size(); ++c)
      if (alpha[static_cast<Eigen::Index>(c)] > 0.0)
        model.w += alpha[static_cast<Eigen::Index>(c)] * A[c];
    // Drop constraints idle for too long.
    std::vector<std::size_t> keep;
    for (std::size_t c = 0; c < A.size(); ++c) {
      idle[c] = alpha[static_cast<Eigen::Index>(c)] > 0.0 ? 0 : idle[c] + 1;
      if (idle[c] <= params.drop_inactive_after) keep.push_back(c);
    }
    if (keep.size() < A.size()) {
      std::vector<Eigen::VectorXd> A2;
      std::vector<double> B2;
      std::vector<int> idle2;
      Eigen::MatrixXd Gk(keep.size(), keep.size());
      Eigen::VectorXd ak(static_cast<Eigen::Index>(keep.size()));
      for (std::size_t r = 0; r < keep.size(); ++r) {
        A2.push_back(std::move(A[keep[r]]));
        B2.push_back(B[keep[r]]);
        idle2.push_back(idle[keep[r]]);
        ak[static_cast<Eigen::Index>(r)] = alpha[static_cast<Eigen::Index>(keep[r])];
        for (std::size_t c = 0; c < keep.size(); ++c)
          Gk(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) =
              G(static_cast<Eigen::Index>(keep[r]), static_cast<Eigen::Index>(keep[c]));
      }
      A = std::move(A2);
      B = std::move(B2);
      idle = std::move(idle2);
      G = std::move(Gk);
      alpha = ak;
    }
    rec.dual_objective = dual;
    rec.working_set = static_cast<int>(A.size());
    rec.seconds = elapsed();
    result.history.push_back(rec);
    if (params.progress)
      std::fprintf(stderr, "ssvm iter %d objective %.6g primal %.6g violation %.3g ws %d %.1fs%s\n",
                   it, dual, rec.primal_objective, rec.violation, rec.working_set, rec.seconds,
                   from_cache ? " (cached)" : "");
  }
  result.w = model.w;
  result.seconds = elapsed();
  return result;
}

}  // namespace scenelab
