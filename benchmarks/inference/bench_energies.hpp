// Energies for the inference benchmarks. Real: every Cornell home scene graph with its real
// binned node (520) and edge (430) features, scored by (a) a parsimon model trained by BCFW on
// home fold 1's training scenes (or loaded from a model file) and (b) a FIXED-SEED RANDOM
// parsimonious-like model. Synthetic: seeded random graphs of N segments, K = 17, about 8
// directed edges per node, for the scaling runs, scored by the same two models.
#pragma once

#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "scenelab/core/dataset.hpp"
#include "scenelab/core/energy.hpp"
#include "scenelab/core/error.hpp"
#include "scenelab/core/label_set.hpp"

namespace scenelab::bench {

/// One scene graph with binned features (what the Cornell SVM-struct scene files hold).
struct BinnedGraph {
  std::string name;
  std::vector<Edge> edges;
  Eigen::MatrixXd node_x;  ///< N x 520
  Eigen::MatrixXd edge_x;  ///< E x 430
  int assoc_columns = 0;   ///< leading binned edge columns that are object-associative
};

/// The random model's scale: per-entry standard deviations of unary and pairwise scores.
struct RandomModelParams {
  std::uint64_t seed = 2026;
  double unary_scale = 1.0;
  double pairwise_scale = 0.25;  ///< ~16 incident edges per node: their sum is comparable to u
  double assoc_mean = 0.3;       ///< object-associative pairs lean positive (same object)
  // Mean number of active indicators per node / associative / non-associative edge block, so
  // that w . x has the scale above; the same for every scene (one model), from the whole set.
  double node_ones = 1, assoc_ones = 1, non_ones = 1;
};

/// The model scale of `p` with the active-indicator counts measured over all `graphs`.
inline RandomModelParams calibrated(RandomModelParams p, const std::vector<BinnedGraph>& graphs) {
  double nodes = 0, edges = 0, node_sum = 0, assoc_sum = 0, non_sum = 0;
  for (const BinnedGraph& g : graphs) {
    nodes += static_cast<double>(g.node_x.rows());
    edges += static_cast<double>(g.edge_x.rows());
    node_sum += g.node_x.sum();
    assoc_sum += g.edge_x.leftCols(g.assoc_columns).sum();
    non_sum += g.edge_x.rightCols(g.edge_x.cols() - g.assoc_columns).sum();
  }
  p.node_ones = std::max(1.0, node_sum / std::max(1.0, nodes));
  p.assoc_ones = std::max(1.0, assoc_sum / std::max(1.0, edges));
  p.non_ones = std::max(1.0, non_sum / std::max(1.0, edges));
  return p;
}

/// u_ik = w_k . x_i, p_e(l,k) = [l,k same object] a_lk . x_e(assoc) + b_lk . x_e(non-assoc), with
/// Gaussian w, a, b scaled by the number of active indicators so entries have the given scale.
inline Energy random_model_energy(const BinnedGraph& g, const LabelSet& labels,
                                  const RandomModelParams& p) {
  const int N = static_cast<int>(g.node_x.rows()), K = labels.size();
  const int F = static_cast<int>(g.node_x.cols()), G = static_cast<int>(g.edge_x.cols());
  const int A = g.assoc_columns;
  std::mt19937_64 rng(p.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double node_ones = p.node_ones, assoc_ones = p.assoc_ones, non_ones = p.non_ones;
  Eigen::MatrixXd w(K, F), a(K * K, A), b(K * K, G - A);
  for (int r = 0; r < K; ++r)
    for (int c = 0; c < F; ++c) w(r, c) = p.unary_scale * normal(rng) / std::sqrt(node_ones);
  for (int r = 0; r < K * K; ++r) {
    for (int c = 0; c < A; ++c)
      a(r, c) = p.pairwise_scale * (p.assoc_mean / std::sqrt(assoc_ones) + normal(rng)) /
                std::sqrt(assoc_ones);
    for (int c = 0; c < G - A; ++c) b(r, c) = p.pairwise_scale * normal(rng) / std::sqrt(non_ones);
  }
  Energy e(N, K, g.edges);
  e.unary = g.node_x * w.transpose();
  for (int d = 0; d < e.num_edges(); ++d) {
    const Eigen::VectorXd na = b * g.edge_x.row(d).tail(G - A).transpose();
    const Eigen::VectorXd as = a * g.edge_x.row(d).head(A).transpose();
    for (int l = 0; l < K; ++l)
      for (int k = 0; k < K; ++k)
        e.pair(d, l, k) = na(l * K + k) + (labels.same_object(l, k) ? as(l * K + k) : 0.0);
  }
  return e;
}

/// The random draws of one synthetic graph: N segments, each node with about `out_degree`
/// out-edges to random others (both directions added, as in the Cornell graphs), and for every
/// node and every edge the (scene, row) of the real feature row it copies. node_rows[g] and
/// edge_rows[g] are the row counts of scene g of the pool. One sampler for both forms below, so
/// that a seed gives the same graph in both.
struct SyntheticDraws {
  std::vector<Edge> edges;
  std::vector<std::pair<int, int>> node_rows, edge_rows;  // (scene, row) per node / per edge
};

inline SyntheticDraws draw_synthetic(int n, int out_degree, std::uint64_t seed,
                                     const std::vector<int>& node_rows,
                                     const std::vector<int>& edge_rows) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<int> node(0, std::max(0, n - 1));
  std::vector<std::pair<int, int>> rows_n, rows_e;  // (scene, row) of every real node and edge
  for (int g = 0; g < static_cast<int>(node_rows.size()); ++g) {
    for (int r = 0; r < node_rows[g]; ++r) rows_n.push_back({g, r});
    for (int r = 0; r < edge_rows[g]; ++r) rows_e.push_back({g, r});
  }
  if (rows_n.empty() || rows_e.empty()) throw InvalidArgument("empty pool", "draw_synthetic");
  std::uniform_int_distribution<std::size_t> pick_n(0, rows_n.size() - 1),
      pick_e(0, rows_e.size() - 1);
  SyntheticDraws out;
  std::map<std::pair<int, int>, int> seen;
  auto add = [&](int i, int j) {
    if (i != j && seen.emplace(std::make_pair(i, j), 0).second) out.edges.push_back({i, j});
  };
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < out_degree / 2; ++d) {
      const int j = node(rng);
      add(i, j);
      add(j, i);
    }
  for (int i = 0; i < n; ++i) out.node_rows.push_back(rows_n[pick_n(rng)]);
  for (std::size_t d = 0; d < out.edges.size(); ++d) out.edge_rows.push_back(rows_e[pick_e(rng)]);
  return out;
}

/// A synthetic graph (draw_synthetic) with its binned feature rows copied from the real scenes
/// in `pool`, so that random_model_energy gives scores like on the real graphs.
inline BinnedGraph synthetic_graph(int n, int out_degree, std::uint64_t seed,
                                   const std::vector<BinnedGraph>& pool) {
  std::vector<int> node_rows, edge_rows;
  for (const BinnedGraph& g : pool) {
    node_rows.push_back(static_cast<int>(g.node_x.rows()));
    edge_rows.push_back(static_cast<int>(g.edge_x.rows()));
  }
  const SyntheticDraws draws = draw_synthetic(n, out_degree, seed, node_rows, edge_rows);
  BinnedGraph out;
  out.name = "synthetic_" + std::to_string(n);
  out.assoc_columns = pool[0].assoc_columns;
  out.edges = draws.edges;
  out.node_x.resize(n, pool[0].node_x.cols());
  for (int i = 0; i < n; ++i) {
    const auto [g, r] = draws.node_rows[i];
    out.node_x.row(i) = pool[g].node_x.row(r);
  }
  out.edge_x.resize(static_cast<int>(out.edges.size()), pool[0].edge_x.cols());
  for (int d = 0; d < static_cast<int>(out.edges.size()); ++d) {
    const auto [g, r] = draws.edge_rows[d];
    out.edge_x.row(d) = pool[g].edge_x.row(r);
  }
  return out;
}

/// The same graph as synthetic_graph(n, out_degree, seed, binned_graphs(data)) (the same draws),
/// as a SegmentScene (binned and raw node rows, binned edge rows, labels -1) for a trained
/// Model's prepare_scene.
inline SegmentScene synthetic_scene(int n, int out_degree, std::uint64_t seed,
                                    const SegmentDataset& data) {
  std::vector<int> node_rows, edge_rows;
  for (const SegmentScene& scene : data.scenes) {
    node_rows.push_back(static_cast<int>(scene.node_features.rows()));
    edge_rows.push_back(static_cast<int>(scene.edge_features.rows()));
  }
  const SyntheticDraws draws = draw_synthetic(n, out_degree, seed, node_rows, edge_rows);
  const SegmentScene& first = data.scenes[0];
  SegmentScene out;
  out.name = "synthetic_" + std::to_string(n);
  out.edges = draws.edges;
  out.node_features.resize(n, first.node_features.cols());
  out.raw_node_features.resize(first.raw_node_features.cols() ? n : 0,
                               first.raw_node_features.cols());
  for (int i = 0; i < n; ++i) {
    const auto [g, r] = draws.node_rows[i];
    out.node_features.row(i) = data.scenes[g].node_features.row(r);
    if (out.raw_node_features.cols())
      out.raw_node_features.row(i) = data.scenes[g].raw_node_features.row(r);
    out.segment_ids.push_back(i + 1);
    out.labels.push_back(-1);
  }
  out.edge_features.resize(static_cast<int>(out.edges.size()), first.edge_features.cols());
  for (int d = 0; d < static_cast<int>(out.edges.size()); ++d) {
    const auto [g, r] = draws.edge_rows[d];
    out.edge_features.row(d) = data.scenes[g].edge_features.row(r);
  }
  return out;
}

/// The scene graphs of a Cornell folder with binned features (home: 28 scenes).
inline std::vector<BinnedGraph> binned_graphs(const SegmentDataset& data) {
  std::vector<BinnedGraph> graphs;
  for (const SegmentScene& scene : data.scenes) {
    BinnedGraph g;
    g.name = scene.name;
    g.edges = scene.edges;
    g.node_x = scene.node_features;
    g.edge_x = scene.edge_features;
    g.assoc_columns = data.num_assoc_edge_features * data.bins_per_feature;
    graphs.push_back(std::move(g));
  }
  return graphs;
}

}  // namespace scenelab::bench
