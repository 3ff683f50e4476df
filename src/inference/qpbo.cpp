// The QPBO solver: builds the doubled flow graph of the roof dual (our own construction from the
// posiform of -f, see docs/inference.md) in a compressed-sparse-row layout whose buffers live in
// the solver and are reused across calls, runs Boost.Graph's Boykov-Kolmogorov or push-relabel
// max-flow, and reads the half-integral solution from the source side of the minimum cut.
#include <algorithm>
#include <boost/graph/boykov_kolmogorov_max_flow.hpp>
#include <boost/graph/compressed_sparse_row_graph.hpp>
#include <boost/graph/push_relabel_max_flow.hpp>
#include <chrono>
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
  // Forward arcs as generated (source, target, capacity); each becomes two CSR arcs.
  std::vector<Vertex> arc_from, arc_to;
  std::vector<double> arc_cap;
  // Per CSR arc.
  std::vector<double> capacity, residual;
  std::vector<EdgeDesc> reverse;
  // Per vertex.
  std::vector<Vertex> fill, sink_arc;
  std::vector<EdgeDesc> pred;
  std::vector<boost::default_color_type> color;
  std::vector<long> distance;
  std::vector<std::uint8_t> source_side;
  std::vector<Vertex> queue;
  // Per variable: the linear coefficient of the posiform being built.
  std::vector<double> linear;
  std::vector<int> order;
  std::vector<double> table;
  double build_seconds = 0.0;
};

QpboSolver::QpboSolver(QpboParams params)
    : params_(params), buffers_(std::make_unique<Buffers>()) {}
QpboSolver::~QpboSolver() = default;
QpboSolver::QpboSolver(QpboSolver&&) noexcept = default;
QpboSolver& QpboSolver::operator=(QpboSolver&&) noexcept = default;
double QpboSolver::last_build_seconds() const { return buffers_->build_seconds; }

Labeling QpboSolver::solve(const Energy& energy) {
  validate_energy(energy);
  const auto start = std::chrono::steady_clock::now();
  Buffers& b = *buffers_;
  const int N = energy.num_nodes, K = energy.num_labels;
  const Vertex V = static_cast<Vertex>(N) * static_cast<Vertex>(K);
  // Vertex v < V is the indicator x_v (v = i*K + k), V + v its complement, then source and sink.
  // A vertex on the sink side of a cut reads 1, on the source side 0; an arc (a -> c) is cut when
  // a reads 0 and c reads 1. Every posiform term is entered twice with half its weight, once on
  // the x vertices and once, mirrored, on the complements, so that a consistent cut costs exactly
  // E(x) - constant with E = -f.
  const Vertex source = 2 * V, sink = 2 * V + 1, num_vertices = 2 * V + 2;
  b.arc_from.clear();
  b.arc_to.clear();
  b.arc_cap.clear();
  auto arc = [&](Vertex from, Vertex to, double cap) {
    b.arc_from.push_back(from);
    b.arc_to.push_back(to);
    b.arc_cap.push_back(cap);
  };
  b.linear.assign(V, 0.0);
  for (int i = 0; i < N; ++i)
    for (int k = 0; k < K; ++k) b.linear[static_cast<Vertex>(i) * K + k] = -energy.unary(i, k);
  double constant = 0.0;
  inference_detail::for_each_merged_pair(
      energy, b.order, b.table, [&](int node_a, int node_b, const double* t) {
        for (int l = 0; l < K; ++l)
          for (int k = 0; k < K; ++k) {
            const double c = -t[l * K + k];  // E gets c * x_u * x_w
            if (c == 0.0) continue;
            const Vertex u = static_cast<Vertex>(node_a) * K + l;
            const Vertex w = static_cast<Vertex>(node_b) * K + k;
            if (c < 0) {
              // Submodular: c x_u x_w = c x_u + |c| x_u (1 - x_w).
              b.linear[u] += c;
              arc(w, u, -0.5 * c);
              arc(V + u, V + w, -0.5 * c);
            } else {
              // Not submodular: c x_u x_w, cut when x_u = 1 and the complement of x_w is 0.
              arc(V + w, u, 0.5 * c);
              arc(V + u, w, 0.5 * c);
            }
          }
      });
  for (Vertex v = 0; v < V; ++v) {
    const double a = b.linear[v];
    if (a > 0) {
      arc(source, v, 0.5 * a);  // a x_v
      arc(V + v, sink, 0.5 * a);
    } else if (a < 0) {
      constant += a;  // a x_v = a + |a| (1 - x_v)
      arc(source, V + v, -0.5 * a);
      arc(v, sink, -0.5 * a);
    }
  }

  // Compressed sparse rows: each forward arc and its zero-capacity reverse, grouped by tail.
  const std::size_t M = b.arc_from.size();
  auto& rowstart = b.graph.m_forward.m_rowstart;
  auto& column = b.graph.m_forward.m_column;
  rowstart.assign(num_vertices + 1, 0);
  for (std::size_t a = 0; a < M; ++a) {
    ++rowstart[b.arc_from[a] + 1];
    ++rowstart[b.arc_to[a] + 1];
  }
  for (Vertex v = 0; v < num_vertices; ++v) rowstart[v + 1] += rowstart[v];
  b.fill.assign(rowstart.begin(), rowstart.end() - 1);
  column.resize(2 * M);
  b.capacity.resize(2 * M);
  b.residual.resize(2 * M);
  b.reverse.resize(2 * M);
  for (std::size_t a = 0; a < M; ++a) {
    const Vertex from = b.arc_from[a], to = b.arc_to[a];
    const Vertex forward = b.fill[from]++, backward = b.fill[to]++;
    column[forward] = to;
    column[backward] = from;
    b.capacity[forward] = b.arc_cap[a];
    b.capacity[backward] = 0.0;
    b.reverse[forward] = EdgeDesc(to, backward);
    b.reverse[backward] = EdgeDesc(from, forward);
  }

  // Greedy start: push flow along every source -> a -> b -> sink path, and hand Boost the
  // residual network (capacity minus this flow, reverse arcs credited). The max-flow of the
  // residual network plus this flow is the max-flow of the original, and the final residual
  // graph is the same, so the cut reading below is unchanged. On dense score blocks this
  // carries about three quarters of the flow. Only for Boykov-Kolmogorov: Boost's push-relabel
  // assumes zero-capacity reverse arcs (its preflow-to-flow conversion gives wrong residuals
  // otherwise; the tests caught it).
  double flow = 0.0;
  b.sink_arc.assign(num_vertices, kNoArc);
  for (Vertex a = 0; a < 2 * V; ++a)
    for (Vertex x = rowstart[a]; x < rowstart[a + 1]; ++x)
      if (column[x] == sink && b.capacity[x] > 0) b.sink_arc[a] = x;
  const bool greedy_start = params_.algorithm == MaxFlowAlgorithm::boykov_kolmogorov;
  for (Vertex x = rowstart[source]; greedy_start && x < rowstart[source + 1]; ++x) {
    const Vertex a = column[x];
    for (Vertex y = rowstart[a]; y < rowstart[a + 1] && b.capacity[x] > 0; ++y) {
      const Vertex c = column[y];
      const Vertex z = b.sink_arc[c];
      if (z == kNoArc || b.capacity[y] <= 0 || b.capacity[z] <= 0) continue;
      const double delta = std::min({b.capacity[x], b.capacity[y], b.capacity[z]});
      b.capacity[x] -= delta;
      b.capacity[b.reverse[x].idx] += delta;
      b.capacity[y] -= delta;
      b.capacity[b.reverse[y].idx] += delta;
      b.capacity[z] -= delta;
      b.capacity[b.reverse[z].idx] += delta;
      flow += delta;
    }
  }

  b.build_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (V > 0) {
    const auto edge_index = get(boost::edge_index, b.graph);
    const auto vertex_index = get(boost::vertex_index, b.graph);
    auto capacity = boost::make_iterator_property_map(b.capacity.begin(), edge_index);
    auto residual = boost::make_iterator_property_map(b.residual.begin(), edge_index);
    auto reverse = boost::make_iterator_property_map(b.reverse.begin(), edge_index);
    double rest = 0.0;
    if (params_.algorithm == MaxFlowAlgorithm::boykov_kolmogorov) {
      b.pred.resize(num_vertices);
      b.color.resize(num_vertices);
      b.distance.resize(num_vertices);
      rest = boost::boykov_kolmogorov_max_flow(
          b.graph, capacity, residual, reverse,
          boost::make_iterator_property_map(b.pred.begin(), vertex_index),
          boost::make_iterator_property_map(b.color.begin(), vertex_index),
          boost::make_iterator_property_map(b.distance.begin(), vertex_index), vertex_index, source,
          sink);
    } else {
      rest = boost::push_relabel_max_flow(b.graph, source, sink, capacity, residual, reverse,
                                          vertex_index);
    }
    flow += rest;
  }

  // The minimum cut whose source side is everything reachable from the source in the residual
  // graph; y_v = (reads(v) + 1 - reads(complement v)) / 2.
  b.source_side.assign(num_vertices, 0);
  b.queue.clear();
  b.queue.push_back(source);
  b.source_side[source] = 1;
  for (std::size_t head = 0; head < b.queue.size(); ++head) {
    const Vertex v = b.queue[head];
    for (Vertex a = rowstart[v]; a < rowstart[v + 1]; ++a)
      if (b.residual[a] > 0.0 && !b.source_side[column[a]]) {
        b.source_side[column[a]] = 1;
        b.queue.push_back(column[a]);
      }
  }

  Labeling result;
  result.y.resize(N, K);
  result.persistent.assign(V, 0);
  bool integral = true;
  for (int i = 0; i < N; ++i)
    for (int k = 0; k < K; ++k) {
      const Vertex v = static_cast<Vertex>(i) * K + k;
      const bool x_zero = b.source_side[v], complement_zero = b.source_side[V + v];
      const double y = x_zero && !complement_zero ? 0.0 : !x_zero && complement_zero ? 1.0 : 0.5;
      result.y(i, k) = y;
      result.persistent[v] = y != 0.5;
      integral = integral && y != 0.5;
    }
  result.label = round_to_one_label(result, energy);
  result.stats.method = std::string("qpbo_") + to_string(params_.algorithm);
  result.stats.status = integral ? SolveStatus::optimal : SolveStatus::relaxed;
  result.stats.bound = -(constant + flow);
  result.stats.objective = energy.evaluate(result.label);
  result.stats.iterations = static_cast<long long>(2 * M);
  result.stats.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace scenelab
