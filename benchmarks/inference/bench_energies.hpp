// Energies for the inference benchmarks. Real: every Cornell home scene graph with its real
// binned node (520) and edge (430) features, scored by a FIXED-SEED RANDOM parsimonious-like
// model (no trained weights yet). Synthetic: seeded random graphs of N segments, K = 17, about 8
// directed edges per node, for the scaling runs.
#pragma once

#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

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
};

/// u_ik = w_k . x_i, p_e(l,k) = [l,k same object] a_lk . x_e(assoc) + b_lk . x_e(non-assoc), with
/// Gaussian w, a, b scaled by the number of active indicators so entries have the given scale.
inline Energy random_model_energy(const BinnedGraph& g, const LabelSet& labels,
                                  const RandomModelParams& p) {
  const int N = static_cast<int>(g.node_x.rows()), K = labels.size();
  const int F = static_cast<int>(g.node_x.cols()), G = static_cast<int>(g.edge_x.cols());
  const int A = g.assoc_columns;
  std::mt19937_64 rng(p.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double node_ones = std::max(1.0, g.node_x.mean() * F);
  const double assoc_ones = std::max(1.0, g.edge_x.leftCols(A).mean() * A);
  const double non_ones = std::max(1.0, g.edge_x.rightCols(G - A).mean() * (G - A));
  Eigen::MatrixXd w(K, F), a(K * K, A), b(K * K, G - A);
  for (int r = 0; r < K; ++r)
    for (int c = 0; c < F; ++c) w(r, c) = p.unary_scale * normal(rng) / std::sqrt(node_ones);
  for (int r = 0; r < K * K; ++r) {
    for (int c = 0; c < A; ++c)
      a(r, c) = p.pairwise_scale * (p.assoc_mean / std::sqrt(assoc_ones) + normal(rng)) /
                std::sqrt(assoc_ones);
    for (int c = 0; c < G - A; ++c)
      b(r, c) = p.pairwise_scale * normal(rng) / std::sqrt(non_ones);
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

/// Synthetic: N segments, K labels, each node with about `out_degree` out-edges to random
/// others (both directions are then present for most pairs, as in the Cornell graphs), scores
/// of the same scale as random_model_energy.
inline Energy synthetic_energy(int n, int k, int out_degree, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_int_distribution<int> node(0, std::max(0, n - 1));
  std::map<std::pair<int, int>, int> seen;
  std::vector<Edge> edges;
  auto add = [&](int i, int j) {
    if (i != j && seen.emplace(std::make_pair(i, j), 0).second) edges.push_back({i, j});
  };
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < out_degree / 2; ++d) {
      const int j = node(rng);
      add(i, j);
      add(j, i);
    }
  Energy e(n, k, edges);
  for (int i = 0; i < n; ++i)
    for (int l = 0; l < k; ++l) e.unary(i, l) = normal(rng);
  for (double& v : e.pairwise) v = 0.25 * normal(rng);
  return e;
}

/// TEMPORARY until io/cornell.hpp lands: reads one SVM-struct home scene file.
inline BinnedGraph read_scene_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError("cannot open", path);
  BinnedGraph g;
  g.name = path;
  int n = 0, m = 0, k = 0, a = 0;
  in >> n >> m >> k >> a;
  g.assoc_columns = a * 10;
  g.node_x = Eigen::MatrixXd::Zero(n, 520);
  g.edge_x = Eigen::MatrixXd::Zero(m, 430);
  std::map<int, int> index;
  std::string line;
  std::getline(in, line);
  for (int i = 0; i < n; ++i) {
    std::getline(in, line);
    std::istringstream ls(line);
    int cls = 0, seg = 0;
    ls >> cls >> seg;
    index[seg] = i;
    std::string tok;
    while (ls >> tok) {
      const auto c = tok.find(':');
      g.node_x(i, std::stoi(tok.substr(0, c)) - 1) = std::stod(tok.substr(c + 1));
    }
  }
  for (int d = 0; d < m; ++d) {
    std::getline(in, line);
    std::istringstream ls(line);
    int ci = 0, cj = 0, si = 0, sj = 0;
    ls >> ci >> cj >> si >> sj;
    g.edges.push_back({index.at(si), index.at(sj)});
    std::string tok;
    while (ls >> tok) {
      const auto c = tok.find(':');
      g.edge_x(d, std::stoi(tok.substr(0, c)) - 1) = std::stod(tok.substr(c + 1));
    }
  }
  return g;
}

}  // namespace scenelab::bench
