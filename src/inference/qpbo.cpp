// The QPBO solver: builds the doubled flow graph of the roof dual (our own construction from the
// posiform of -f, see docs/inference.md) in a compressed-sparse-row layout whose buffers live in
// the solver and are reused across calls, after fixing dominated indicators and a greedy start,
// runs Boost.Graph's Boykov-Kolmogorov or push-relabel max-flow, and reads the half-integral
// solution from the minimum cut with the largest source side.
#include <algorithm>
#include <boost/graph/boykov_kolmogorov_max_flow.hpp>
#include <boost/graph/compressed_sparse_row_graph.hpp>
#include <boost/graph/push_relabel_max_flow.hpp>
#include <boost/property_map/function_property_map.hpp>
#include <chrono>
#include <cmath>
#include <cstdint>

#include "scenelab/inference/qpbo.hpp"

namespace scenelab {

namespace {

using Vertex = std::uint32_t;
using Graph =
    boost::compressed_sparse_row_graph<boost::directedS, boost::no_property, boost::no_property,
                                       boost::no_property, Vertex, Vertex>;
using EdgeDesc = boost::graph_traits<Graph>::edge_descriptor;
constexpr Vertex kNoArc = ~Vertex{0};

}  // namespace

struct QpboSolver::Buffers {
  Graph graph;
  // Per CSR arc: the residual capacity (Boost's capacity map too: both routines read capacities
  // only to initialise the residuals) and the position of the reverse arc.
  std::vector<double> residual;
  std::vector<Vertex> rev;
  // Per vertex.
  std::vector<Vertex> fill, sink_arc;
  std::vector<EdgeDesc> pred;
  std::vector<boost::default_color_type> color;
  std::vector<long> distance;
  std::vector<std::uint8_t> source_side;
  std::vector<Vertex> queue;
  // Per indicator: linear coefficient of E = -f (updated by fixings), the sums of its negative
  // and positive pair coefficients with free partners, their count, the fixed value (kFree or
  // 0/1), the flow-graph index of a free indicator, and its incident terms (CSR).
  std::vector<double> linear, neg, pos;
  std::vector<int> remaining;
  std::vector<std::int8_t> state;
  std::vector<Vertex> index, inc_start, inc_term, stack;
  std::vector<std::uint8_t> in_stack;
  // Merged pair terms c x_u x_w of E (nonzero c).
  std::vector<Vertex> term_u, term_w;
  std::vector<double> term_c;
  std::vector<int> order;
  std::vector<double> table;
  double build_seconds = 0.0;
  long long fixed = 0;
};

namespace {

constexpr std::int8_t kFree = -1;

// Fixes every indicator whose linear coefficient outweighs all its pair terms (see
// docs/inference.md, "Dominance pre-fixing"), cascading; returns the constant of E collected
// from the indicators fixed to 1 and counts the fixings in b.fixed.
// The fixed value strict dominance gives indicator v now, or kFree.
template <class Buffers>
std::int8_t dominated(const Buffers& b, Vertex v) {
  const double a = b.linear[v];
  if (b.remaining[v] == 0) return a > 0 ? 0 : a < 0 ? 1 : kFree;  // exact; zero stays 1/2
  // Setting x_v = 1 raises E by at least a + neg > 0 (so x_v = 0) whatever the others are, or
  // lowers it by at least -(a + pos) > 0 (so x_v = 1). The relative margin guards against
  // rounding in the running sums.
  const double margin = 1e-12 * (std::abs(a) + b.pos[v] - b.neg[v]);
  if (a + b.neg[v] > margin) return 0;
  if (a + b.pos[v] < -margin) return 1;
  return kFree;
}

// b.neg, b.pos and b.remaining hold every indicator's sums and count over all terms.
template <class Buffers>
double fix_dominated(Buffers& b, Vertex V) {
  const std::size_t T = b.term_c.size();
  // Nothing dominated (typical for scores of one scale): no cascade, no incidence lists.
  bool any = false;
  for (Vertex v = 0; v < V && !any; ++v) any = dominated(b, v) != kFree;
  if (!any) return 0.0;
  b.inc_start.resize(V + 1);
  b.inc_start[0] = 0;
  for (Vertex v = 0; v < V; ++v)
    b.inc_start[v + 1] = b.inc_start[v] + static_cast<Vertex>(b.remaining[v]);
  b.fill.assign(b.inc_start.begin(), b.inc_start.end() - 1);
  b.inc_term.resize(2 * T);
  for (std::size_t t = 0; t < T; ++t) {
    b.inc_term[b.fill[b.term_u[t]]++] = static_cast<Vertex>(t);
    b.inc_term[b.fill[b.term_w[t]]++] = static_cast<Vertex>(t);
  }
  b.stack.resize(V);
  for (Vertex v = 0; v < V; ++v) b.stack[v] = V - 1 - v;
  b.in_stack.assign(V, 1);
  double constant = 0.0;
  while (!b.stack.empty()) {
    const Vertex v = b.stack.back();
    b.stack.pop_back();
    b.in_stack[v] = 0;
    if (b.state[v] != kFree) continue;
    const std::int8_t to = dominated(b, v);
    if (to == kFree) continue;
    b.state[v] = to;
    ++b.fixed;
    if (to == 1) constant += b.linear[v];
    for (Vertex x = b.inc_start[v]; x < b.inc_start[v + 1]; ++x) {
      const Vertex t = b.inc_term[x];
      const Vertex w = b.term_u[t] == v ? b.term_w[t] : b.term_u[t];
      if (b.state[w] != kFree) continue;
      const double c = b.term_c[t];
      (c < 0 ? b.neg : b.pos)[w] -= c;
      if (to == 1) b.linear[w] += c;  // c x_v x_w = c x_w
      if (--b.remaining[w] == 0) b.neg[w] = b.pos[w] = 0.0;
      if (!b.in_stack[w]) {
        b.in_stack[w] = 1;
        b.stack.push_back(w);
      }
    }
  }
  return constant;
}

}  // namespace

QpboSolver::QpboSolver(QpboParams params)
    : params_(params), buffers_(std::make_unique<Buffers>()) {}
QpboSolver::~QpboSolver() = default;
QpboSolver::QpboSolver(QpboSolver&&) noexcept = default;
QpboSolver& QpboSolver::operator=(QpboSolver&&) noexcept = default;
double QpboSolver::last_build_seconds() const { return buffers_->build_seconds; }
long long QpboSolver::last_fixed() const { return buffers_->fixed; }

Labeling QpboSolver::solve(const Energy& energy) {
  validate_energy(energy);
  const auto start = std::chrono::steady_clock::now();
  Buffers& b = *buffers_;
  const int N = energy.num_nodes, K = energy.num_labels;
  const Vertex V = static_cast<Vertex>(N) * static_cast<Vertex>(K);
  // E = -f: linear coefficients and one pair coefficient per nonzero merged entry.
  b.linear.resize(V);
  for (int i = 0; i < N; ++i)
    for (int k = 0; k < K; ++k) b.linear[static_cast<Vertex>(i) * K + k] = -energy.unary(i, k);
  b.term_u.clear();
  b.term_w.clear();
  b.term_c.clear();
  b.neg.assign(V, 0.0);
  b.pos.assign(V, 0.0);
  b.remaining.assign(V, 0);
  inference_detail::for_each_merged_pair(energy, b.order, b.table,
                                         [&](int node_a, int node_b, const double* t) {
                                           for (int l = 0; l < K; ++l)
                                             for (int k = 0; k < K; ++k) {
                                               const double c = -t[l * K + k];
                                               if (c == 0.0) continue;
                                               const Vertex u = static_cast<Vertex>(node_a) * K + l;
                                               const Vertex w = static_cast<Vertex>(node_b) * K + k;
                                               b.term_u.push_back(u);
                                               b.term_w.push_back(w);
                                               b.term_c.push_back(c);
                                               (c < 0 ? b.neg : b.pos)[u] += c;
                                               (c < 0 ? b.neg : b.pos)[w] += c;
                                               ++b.remaining[u];
                                               ++b.remaining[w];
                                             }
                                         });
  b.state.assign(V, kFree);
  b.fixed = 0;
  double constant = params_.fix_dominated ? fix_dominated(b, V) : 0.0;
  // Free indicators get flow-graph numbers.
  b.index.resize(V);
  Vertex F = 0;
  for (Vertex v = 0; v < V; ++v) b.index[v] = b.state[v] == kFree ? F++ : kNoArc;

  // Free indicator f is vertex 2f (x_f), its complement 2f + 1, then source and sink. A vertex
  // on the sink side of a cut reads 1, on the source side 0; an arc (a -> c) is cut when a
  // reads 0 and c reads 1. Every posiform term is entered twice with half its weight, once on
  // the x vertices and once, mirrored, on the complements, so that a consistent cut costs exactly
  // E(x) - constant. Each arc is stored with its reverse (capacity 0) in compressed sparse rows,
  // filled directly: every pair term puts exactly one arc end on each of x_u, ~x_u, x_w, ~x_w.
  const Vertex source = 2 * F, sink = 2 * F + 1, num_vertices = 2 * F + 2;
  auto X = [](Vertex f) { return 2 * f; };
  auto NX = [](Vertex f) { return 2 * f + 1; };
  auto& rowstart = b.graph.m_forward.m_rowstart;
  auto& column = b.graph.m_forward.m_column;
  // Row sizes: one arc end per live pair term (b.remaining, kept up to date by the fixing) and
  // one terminal arc (capacity 0 when the linear coefficient ends up 0) on x_f and ~x_f.
  rowstart.assign(num_vertices + 1, 0);
  std::size_t M = 2 * static_cast<std::size_t>(F);  // forward arcs
  for (Vertex v = 0; v < V; ++v) {
    const Vertex f = b.index[v];
    if (f == kNoArc) continue;
    rowstart[X(f) + 1] = rowstart[NX(f) + 1] = static_cast<Vertex>(b.remaining[v]) + 1;
    M += static_cast<std::size_t>(b.remaining[v]);  // two arcs per term, counted at both ends
  }
  rowstart[source + 1] = rowstart[sink + 1] = F;
  for (Vertex v = 0; v < num_vertices; ++v) rowstart[v + 1] += rowstart[v];
  b.fill.assign(rowstart.begin(), rowstart.end() - 1);
  column.resize(2 * M);
  b.residual.resize(2 * M);
  b.rev.resize(2 * M);
  b.sink_arc.assign(num_vertices, kNoArc);
  auto arc = [&](Vertex from, Vertex to, double cap) {
    const Vertex forward = b.fill[from]++, backward = b.fill[to]++;
    column[forward] = to;
    column[backward] = from;
    b.residual[forward] = cap;
    b.residual[backward] = 0.0;
    b.rev[forward] = backward;
    b.rev[backward] = forward;
    if (to == sink) b.sink_arc[from] = forward;
  };
  for (std::size_t t = 0; t < b.term_c.size(); ++t) {
    const Vertex u = b.index[b.term_u[t]], w = b.index[b.term_w[t]];
    if (u == kNoArc || w == kNoArc) continue;  // folded into the linear terms by the fixing
    const double c = b.term_c[t];              // E gets c * x_u * x_w
    if (c < 0) {
      // Submodular: c x_u x_w = c x_u + |c| x_u (1 - x_w).
      b.linear[b.term_u[t]] += c;
      arc(X(w), X(u), -0.5 * c);  // |c| x_u ~x_w
      arc(NX(u), NX(w), -0.5 * c);
    } else {
      // Not submodular: c x_u x_w, cut when x_u = 1 and the complement of x_w is 0.
      arc(NX(w), X(u), 0.5 * c);
      arc(NX(u), X(w), 0.5 * c);
    }
  }
  for (Vertex v = 0; v < V; ++v) {
    const Vertex f = b.index[v];
    if (f == kNoArc) continue;
    const double a = b.linear[v];
    if (a > 0) {
      arc(source, X(f), 0.5 * a);  // a x_v
      arc(NX(f), sink, 0.5 * a);
    } else if (a < 0) {
      constant += a;  // a x_v = a + |a| (1 - x_v)
      arc(source, NX(f), -0.5 * a);
      arc(X(f), sink, -0.5 * a);
    } else {
      arc(source, X(f), 0.0);  // fills the reserved slots
      arc(NX(f), sink, 0.0);
    }
  }

  // Greedy start: push flow along every source -> a -> c -> sink path and hand Boost the
  // residual network (capacities minus this flow, reverse arcs credited). The max-flow of the
  // residual network plus this flow is the max-flow of the original, and every minimum cut of
  // the residual network is one of the original. On dense score blocks this carries most of the
  // flow (76% on datas_1 in one measurement).
  double flow = 0.0;
  for (Vertex x = rowstart[source]; x < rowstart[source + 1]; ++x) {
    const Vertex a = column[x];
    double* r = b.residual.data();
    for (Vertex y = rowstart[a]; y < rowstart[a + 1] && r[x] > 0; ++y) {
      const Vertex z = b.sink_arc[column[y]];
      if (z == kNoArc || r[y] <= 0 || r[z] <= 0) continue;
      const double delta = std::min({r[x], r[y], r[z]});
      r[x] -= delta;
      r[b.rev[x]] += delta;
      r[y] -= delta;
      r[b.rev[y]] += delta;
      r[z] -= delta;
      r[b.rev[z]] += delta;
      flow += delta;
    }
  }

  b.build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (F > 0) {
    const auto edge_index = get(boost::edge_index, b.graph);
    const auto vertex_index = get(boost::vertex_index, b.graph);
    auto residual = boost::make_iterator_property_map(b.residual.begin(), edge_index);
    auto capacity = residual;
    const Vertex* col = column.data();
    const Vertex* rev = b.rev.data();
    auto reverse = boost::make_function_property_map<EdgeDesc>(
        [col, rev](const EdgeDesc& e) { return EdgeDesc(col[e.idx], rev[e.idx]); });
    if (params_.algorithm == MaxFlowAlgorithm::boykov_kolmogorov) {
      b.pred.resize(num_vertices);
      b.color.resize(num_vertices);
      b.distance.resize(num_vertices);
      flow += boost::boykov_kolmogorov_max_flow(
          b.graph, capacity, residual, reverse,
          boost::make_iterator_property_map(b.pred.begin(), vertex_index),
          boost::make_iterator_property_map(b.color.begin(), vertex_index),
          boost::make_iterator_property_map(b.distance.begin(), vertex_index), vertex_index, source,
          sink);
    } else {
      // Boost.Graph's push-relabel, first phase only (a maximum preflow: its excess at the sink
      // is the max-flow value and its residual graph yields the minimum cut read below). This
      // is what push_relabel_max_flow runs before converting the preflow into a flow, a step
      // the cut does not need and which assumes zero-capacity reverse arcs (our greedy start
      // credits them). The class is Boost's implementation detail (Boost 1.74 here).
      boost::detail::push_relabel<Graph, decltype(capacity), decltype(residual), decltype(reverse),
                                  decltype(vertex_index), double>
          algorithm(b.graph, capacity, residual, reverse, source, sink, vertex_index);
      flow += algorithm.maximum_preflow();
    }
  }

  // The minimum cut whose sink side is every vertex that reaches the sink in the residual graph
  // (valid for a maximum preflow too: a vertex there with excess would still be active). Its
  // source side is the largest of all minimum cuts, so y does not depend on the max-flow
  // routine. y_v = (reads(x_v) + 1 - reads(~x_v)) / 2.
  b.source_side.assign(num_vertices, 1);
  b.queue.clear();
  b.queue.push_back(sink);
  b.source_side[sink] = 0;
  for (std::size_t head = 0; head < b.queue.size(); ++head) {
    const Vertex v = b.queue[head];
    for (Vertex a = rowstart[v]; a < rowstart[v + 1]; ++a) {
      const Vertex u = column[a];
      if (b.source_side[u] && b.residual[b.rev[a]] > 0.0) {
        b.source_side[u] = 0;
        b.queue.push_back(u);
      }
    }
  }

  Labeling result;
  result.y.resize(N, K);
  result.persistent.assign(V, 0);
  bool integral = true;
  for (int i = 0; i < N; ++i)
    for (int k = 0; k < K; ++k) {
      const Vertex v = static_cast<Vertex>(i) * K + k;
      double y = b.state[v];
      if (b.state[v] == kFree) {
        const Vertex f = b.index[v];
        const bool x_zero = b.source_side[X(f)], complement_zero = b.source_side[NX(f)];
        y = x_zero && !complement_zero ? 0.0 : !x_zero && complement_zero ? 1.0 : 0.5;
      }
      result.y(i, k) = y;
      result.persistent[v] = y != 0.5;
      integral = integral && y != 0.5;
    }
  result.label = round_to_one_label(result, energy);
  result.stats.method = std::string("qpbo_") + to_string(params_.algorithm);
  result.stats.status = integral ? SolveStatus::optimal : SolveStatus::relaxed;
  result.stats.bound = -(constant + flow);
  result.stats.objective = energy.evaluate(result.label);
  result.stats.iterations = static_cast<long long>(2 * M);  // CSR arcs, reverses included
  result.stats.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace scenelab
