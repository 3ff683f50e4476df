// Small deterministic segment datasets for the binning/model/learning/eval tests: nodes whose
// raw features carry their class plus noise, and edges whose features say "same class" or not,
// with the stored columns binned like the Cornell files.
#pragma once

#include <random>

#include "scenelab/binning/binning.hpp"
#include "scenelab/core/dataset.hpp"

namespace scenelab::testing {

struct SyntheticParams {
  int scenes = 6;
  int nodes = 5;
  int classes = 3;
  int raw_node_features = 4;
  int raw_edge_features = 2;  ///< the first is associative
  double noise = 0.3;
  unsigned seed = 7;
  bool dense_edges = true;  ///< all ordered pairs; else a chain
};

/// A dataset with binned node and edge columns (bins 4) and raw node features kept.
inline SegmentDataset synthetic_dataset(const SyntheticParams& p) {
  std::mt19937 rng(p.seed);
  std::normal_distribution<double> noise(0.0, p.noise);
  SegmentDataset ds;
  ds.source = "synthetic";
  ds.label_set.kind = "synthetic";
  // name += ... rather than "c" + ...: GCC 12 raises a bogus -Wrestrict on the latter when inlined.
  for (int k = 0; k < p.classes; ++k) {
    std::string name = "c";
    name += std::to_string(k);
    ds.label_set.names.push_back(name);
  }
  ds.label_set.objects = {{0, 1}};
  ds.label_set.attribute_names = {"a0", "a1"};
  for (int k = 0; k < p.classes; ++k) ds.label_set.class_attributes.push_back({k % 2});
  ds.node_binned = true;
  ds.edge_binned = true;
  ds.bins_per_feature = 4;
  ds.num_assoc_edge_features = 1;
  std::vector<Eigen::MatrixXd> raw_nodes, raw_edges;
  for (int s = 0; s < p.scenes; ++s) {
    SegmentScene sc;
    sc.name = "scene";
    sc.name += std::to_string(s);
    Eigen::MatrixXd x(p.nodes, p.raw_node_features);
    for (int i = 0; i < p.nodes; ++i) {
      sc.segment_ids.push_back(100 + i);
      const int c = static_cast<int>(rng() % static_cast<unsigned>(p.classes));
      sc.labels.push_back(c);
      for (int f = 0; f < p.raw_node_features; ++f)
        x(i, f) = (f % p.classes == c ? 1.0 : 0.0) + noise(rng);
    }
    for (int i = 0; i < p.nodes; ++i)
      for (int j = 0; j < p.nodes; ++j)
        if (i != j && (p.dense_edges || j == i + 1 || i == j + 1)) sc.edges.push_back({i, j});
    Eigen::MatrixXd e(sc.num_edges(), p.raw_edge_features);
    for (int r = 0; r < sc.num_edges(); ++r) {
      const bool same = sc.labels[sc.edges[r].i] == sc.labels[sc.edges[r].j];
      for (int f = 0; f < p.raw_edge_features; ++f)
        e(r, f) =
            (f == 0 ? (same ? 1.0 : 0.0) : sc.labels[sc.edges[r].i] - sc.labels[sc.edges[r].j]) +
            noise(rng);
    }
    sc.raw_node_features = x;
    raw_nodes.push_back(x);
    raw_edges.push_back(e);
    ds.scenes.push_back(std::move(sc));
  }
  std::vector<const Eigen::MatrixXd*> pn, pe;
  for (auto& m : raw_nodes) pn.push_back(&m);
  for (auto& m : raw_edges) pe.push_back(&m);
  const Binning bn = fit_binning(pn, 4), be = fit_binning(pe, 4);
  for (int s = 0; s < p.scenes; ++s) {
    ds.scenes[s].node_features = apply_binning(bn, raw_nodes[s]);
    ds.scenes[s].edge_features = apply_binning(be, raw_edges[s]);
  }
  return ds;
}

}  // namespace scenelab::testing
