// Inline definitions for model.hpp.
#pragma once

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <string>

#include "scenelab/core/error.hpp"

namespace scenelab {

inline const char* to_string(Variant variant) {
  switch (variant) {
    case Variant::node_only:
      return "node_only";
    case Variant::assoc:
      return "assoc";
    case Variant::nonassoc:
      return "nonassoc";
    case Variant::parsimon:
      return "parsimon";
  }
  return "?";
}

inline Variant parse_variant(const std::string& name) {
  if (name == "node_only" || name == "svm_node_only") return Variant::node_only;
  if (name == "assoc" || name == "svm_mrf_assoc") return Variant::assoc;
  if (name == "nonassoc" || name == "svm_mrf_nonassoc") return Variant::nonassoc;
  if (name == "parsimon" || name == "svm_mrf_parsimon") return Variant::parsimon;
  throw InvalidArgument("unknown variant '" + name +
                        "' (expected node_only, assoc, nonassoc or parsimon)");
}

inline int Model::num_labels() const {
  return label_space == LabelSpace::classes ? label_set.size()
                                            : static_cast<int>(label_set.attribute_names.size());
}

inline int Model::num_node_inputs() const {
  const int f = static_cast<int>(features.node_features.size());
  const int per = features.node_given_binned ? features.bins_per_feature
                                             : features.node_binning.bins_per_feature;
  return f * per + static_cast<int>(features.node_real_features.size()) + (bias ? 1 : 0);
}

inline int Model::group_inputs(int g) const {
  return groups[static_cast<std::size_t>(g)].num_columns + (bias ? 1 : 0);
}

inline int Model::group_offset(int g) const {
  int offset = num_node_inputs() * num_labels();
  for (int h = 0; h < g; ++h)
    offset += group_inputs(h) * static_cast<int>(groups[static_cast<std::size_t>(h)].pairs.size());
  return offset;
}

inline int Model::num_weights() const { return group_offset(static_cast<int>(groups.size())); }

namespace detail {

inline std::vector<std::pair<int, int>> clique_pairs(CliqueType type, const Model& model) {
  const int K = model.num_labels();
  std::vector<std::pair<int, int>> pairs;
  for (int l = 0; l < K; ++l)
    for (int k = 0; k < K; ++k) {
      bool use = false;
      switch (type) {
        case CliqueType::associative:
          use = l == k;
          break;
        case CliqueType::object_associative:
          // Attributes have no object structure: object-associative reduces to associative.
          use =
              model.label_space == LabelSpace::classes ? model.label_set.same_object(l, k) : l == k;
          break;
        case CliqueType::non_associative:
          use = true;
          break;
      }
      if (use) pairs.emplace_back(l, k);
    }
  return pairs;
}

}  // namespace detail

inline Model make_model(Variant variant, LabelSpace space, const LabelSet& labels,
                        FeatureSpec features, bool bias, double edge_scale) {
  Model model;
  model.variant = variant;
  model.label_space = space;
  model.label_set = labels;
  model.bias = bias;
  model.edge_scale = edge_scale;
  if (features.node_features.empty()) {
    features.node_features.resize(static_cast<std::size_t>(features.num_raw_node_features));
    std::iota(features.node_features.begin(), features.node_features.end(), 0);
  }
  if (features.num_assoc_edge_columns < 0 ||
      features.num_assoc_edge_columns > features.num_edge_columns)
    throw InvalidArgument("num_assoc_edge_columns " +
                          std::to_string(features.num_assoc_edge_columns) + " outside 0.." +
                          std::to_string(features.num_edge_columns));
  model.features = std::move(features);
  const int A = model.features.num_assoc_edge_columns;
  const int F = model.features.num_edge_columns;
  auto add = [&](CliqueType type, int first, int count) {
    EdgeGroup g;
    g.clique = type;
    g.first_column = first;
    g.num_columns = count;
    g.pairs = detail::clique_pairs(type, model);
    model.groups.push_back(std::move(g));
  };
  if (F > 0 && variant != Variant::node_only) {
    if (variant == Variant::assoc) add(CliqueType::associative, 0, F);
    if (variant == Variant::nonassoc) add(CliqueType::non_associative, 0, F);
    if (variant == Variant::parsimon) {
      if (A > 0) add(CliqueType::object_associative, 0, A);
      if (F - A > 0) add(CliqueType::non_associative, A, F - A);
    }
  }
  model.w = Eigen::VectorXd::Zero(model.num_weights());
  return model;
}

inline PreparedScene prepare_scene(const Model& model, const SegmentScene& scene) {
  const FeatureSpec& fs = model.features;
  const int N = scene.num_nodes();
  PreparedScene out;
  const int nf = static_cast<int>(fs.node_features.size());
  const int inputs = model.num_node_inputs();
  out.x = Eigen::MatrixXd::Zero(N, inputs);
  if (fs.node_given_binned) {
    const int bins = fs.bins_per_feature;
    if (scene.node_features.cols() != fs.num_raw_node_features * bins)
      throw InvalidArgument("scene has " + std::to_string(scene.node_features.cols()) +
                                " binned node columns, the model expects " +
                                std::to_string(fs.num_raw_node_features * bins),
                            scene.name);
    for (int c = 0; c < nf; ++c)
      out.x.middleCols(c * bins, bins) = scene.node_features.middleCols(
          fs.node_features[static_cast<std::size_t>(c)] * bins, bins);
  } else {
    const Eigen::MatrixXd& raw =
        scene.raw_node_features.cols() > 0 ? scene.raw_node_features : scene.node_features;
    if (raw.cols() != fs.num_raw_node_features || raw.rows() != N)
      throw InvalidArgument("scene has " + std::to_string(raw.cols()) +
                                " raw node columns, the model expects " +
                                std::to_string(fs.num_raw_node_features),
                            scene.name);
    Eigen::MatrixXd selected(N, nf);
    for (int c = 0; c < nf; ++c)
      selected.col(c) = raw.col(fs.node_features[static_cast<std::size_t>(c)]);
    const int bins = fs.node_binning.bins_per_feature;
    if (fs.node_binning.num_raw_features() != nf)
      throw InvalidArgument("node binning has " +
                            std::to_string(fs.node_binning.num_raw_features()) +
                            " features, the model uses " + std::to_string(nf));
    out.x.leftCols(nf * bins) = apply_binning(fs.node_binning, selected);
  }
  if (!fs.node_real_features.empty()) {
    // The raw values: raw_node_features, or node_features when those are not binned.
    const Eigen::MatrixXd& raw = scene.raw_node_features.cols() > 0 || fs.node_given_binned
                                     ? scene.raw_node_features
                                     : scene.node_features;
    const int first =
        inputs - (model.bias ? 1 : 0) - static_cast<int>(fs.node_real_features.size());
    for (std::size_t c = 0; c < fs.node_real_features.size(); ++c) {
      const int f = fs.node_real_features[c];
      if (f < 0 || f >= raw.cols() || raw.rows() != N)
        throw InvalidArgument("real-valued node input " + std::to_string(f) + " outside the " +
                                  std::to_string(raw.cols()) + " raw node columns",
                              scene.name);
      out.x.col(first + static_cast<int>(c)) = raw.col(f);
    }
  }
  if (model.bias) out.x.col(inputs - 1).setOnes();

  out.edges = scene.edges;
  out.reverse = reverse_edges(out.edges);
  for (std::size_t g = 0; g < model.groups.size(); ++g) {
    const EdgeGroup& group = model.groups[g];
    if (scene.edge_features.cols() != fs.num_edge_columns ||
        scene.edge_features.rows() != scene.num_edges())
      throw InvalidArgument(
          "scene has " + std::to_string(scene.edge_features.rows()) + "x" +
              std::to_string(scene.edge_features.cols()) + " edge features, the model expects " +
              std::to_string(scene.num_edges()) + "x" + std::to_string(fs.num_edge_columns),
          scene.name);
    Eigen::MatrixXd phi(scene.num_edges(), model.group_inputs(static_cast<int>(g)));
    phi.leftCols(group.num_columns) =
        scene.edge_features.middleCols(group.first_column, group.num_columns);
    if (model.bias) phi.col(phi.cols() - 1).setOnes();
    out.phi.push_back(std::move(phi));
  }
  for (const Edge& e : out.edges)
    if (e.i < 0 || e.i >= N || e.j < 0 || e.j >= N || e.i == e.j)
      throw InvalidArgument("edge (" + std::to_string(e.i) + "," + std::to_string(e.j) +
                                ") is not between two distinct nodes of " + std::to_string(N),
                            scene.name);
  return out;
}

inline Eigen::MatrixXd target_matrix(const Model& model, const SegmentScene& scene) {
  const int K = model.num_labels();
  Eigen::MatrixXd y = Eigen::MatrixXd::Zero(scene.num_nodes(), K);
  for (int i = 0; i < scene.num_nodes(); ++i) {
    const int c = scene.labels[static_cast<std::size_t>(i)];
    if (c < 0) continue;
    if (c >= model.label_set.size())
      throw InvalidArgument("label " + std::to_string(c) + " outside the " +
                                std::to_string(model.label_set.size()) + " classes",
                            scene.name + " node " + std::to_string(i));
    if (model.label_space == LabelSpace::classes) {
      y(i, c) = 1.0;
    } else {
      for (int a : model.label_set.class_attributes[static_cast<std::size_t>(c)]) y(i, a) = 1.0;
    }
  }
  return y;
}

inline Energy build_energy(const Model& model, const PreparedScene& scene) {
  const int N = scene.num_nodes();
  const int K = model.num_labels();
  if (model.w.size() != model.num_weights())
    throw ModelError("weight vector has " + std::to_string(model.w.size()) +
                     " entries, the layout needs " + std::to_string(model.num_weights()));
  Energy energy(N, K, scene.edges);
  if (N == 0) return energy;
  const double s = 1.0 / N;
  Eigen::Map<const Eigen::MatrixXd> wn(model.w.data(), model.num_node_inputs(), K);
  energy.unary = s * (scene.x * wn);
  const double se = s * model.edge_scale;
  for (std::size_t g = 0; g < model.groups.size(); ++g) {
    const EdgeGroup& group = model.groups[g];
    const int P = static_cast<int>(group.pairs.size());
    Eigen::Map<const Eigen::MatrixXd> wg(model.w.data() + model.group_offset(static_cast<int>(g)),
                                         model.group_inputs(static_cast<int>(g)), P);
    const Eigen::MatrixXd q = se * (scene.phi[g] * wg);  // E x P
    for (int e = 0; e < energy.num_edges(); ++e)
      for (int p = 0; p < P; ++p)
        energy.pair(e, group.pairs[static_cast<std::size_t>(p)].first,
                    group.pairs[static_cast<std::size_t>(p)].second) += q(e, p);
  }
  return energy;
}

inline double relaxed_z(double score, double yil, double yjk) {
  return score > 0.0 ? std::min(yil, yjk) : std::max(0.0, yil + yjk - 1.0);
}

inline std::vector<int> reverse_edges(const std::vector<Edge>& edges) {
  std::map<std::pair<int, int>, int> index;
  for (std::size_t e = 0; e < edges.size(); ++e)
    index.emplace(std::make_pair(edges[e].i, edges[e].j), static_cast<int>(e));
  std::vector<int> rev(edges.size(), -1);
  for (std::size_t e = 0; e < edges.size(); ++e) {
    auto it = index.find({edges[e].j, edges[e].i});
    if (it != index.end()) rev[e] = it->second;
  }
  return rev;
}

inline double merged_pair_score(const Energy& energy, const std::vector<int>& reverse, int e, int l,
                                int k) {
  const int r = reverse[static_cast<std::size_t>(e)];
  return energy.pair(e, l, k) + (r >= 0 ? energy.pair(r, k, l) : 0.0);
}

inline double relaxed_value(const Energy& energy, const Eigen::MatrixXd& y) {
  double value = (y.array() * energy.unary.array()).sum();
  const int K = energy.num_labels;
  const std::vector<int> rev = reverse_edges(energy.edges);
  for (int e = 0; e < energy.num_edges(); ++e) {
    const int i = energy.edges[static_cast<std::size_t>(e)].i;
    const int j = energy.edges[static_cast<std::size_t>(e)].j;
    for (int l = 0; l < K; ++l) {
      if (y(i, l) == 0.0) continue;
      for (int k = 0; k < K; ++k) {
        const double p = energy.pair(e, l, k);
        if (p != 0.0)
          value += relaxed_z(merged_pair_score(energy, rev, e, l, k), y(i, l), y(j, k)) * p;
      }
    }
  }
  return value;
}

inline Eigen::VectorXd joint_feature(const Model& model, const PreparedScene& scene,
                                     const Eigen::MatrixXd& y, const Energy* energy) {
  const int N = scene.num_nodes();
  const int K = model.num_labels();
  if (y.rows() != N || y.cols() != K)
    throw InvalidArgument("labeling is " + std::to_string(y.rows()) + "x" +
                          std::to_string(y.cols()) + ", expected " + std::to_string(N) + "x" +
                          std::to_string(K));
  Eigen::VectorXd psi = Eigen::VectorXd::Zero(model.num_weights());
  if (N == 0) return psi;
  bool integral = true;
  for (Eigen::Index t = 0; t < y.size(); ++t)
    if (y.data()[t] != 0.0 && y.data()[t] != 1.0) integral = false;
  if (!integral && !model.groups.empty() && energy == nullptr)
    throw InvalidArgument("joint_feature of a fractional labeling needs the energy for z");
  const double s = 1.0 / N;
  Eigen::Map<Eigen::MatrixXd> pn(psi.data(), model.num_node_inputs(), K);
  pn = s * (scene.x.transpose() * y);
  const double se = s * model.edge_scale;
  const int E = static_cast<int>(scene.edges.size());
  for (std::size_t g = 0; g < model.groups.size(); ++g) {
    const EdgeGroup& group = model.groups[g];
    const int P = static_cast<int>(group.pairs.size());
    Eigen::MatrixXd z = Eigen::MatrixXd::Zero(E, P);
    for (int e = 0; e < E; ++e) {
      const int i = scene.edges[static_cast<std::size_t>(e)].i;
      const int j = scene.edges[static_cast<std::size_t>(e)].j;
      for (int p = 0; p < P; ++p) {
        const auto [l, k] = group.pairs[static_cast<std::size_t>(p)];
        const double a = y(i, l), b = y(j, k);
        if (a == 0.0 || b == 0.0) continue;
        z(e, p) =
            integral ? a * b : relaxed_z(merged_pair_score(*energy, scene.reverse, e, l, k), a, b);
      }
    }
    Eigen::Map<Eigen::MatrixXd> pg(psi.data() + model.group_offset(static_cast<int>(g)),
                                   model.group_inputs(static_cast<int>(g)), P);
    pg = se * (scene.phi[g].transpose() * z);
  }
  return psi;
}

inline double discriminant(const Model& model, const PreparedScene& scene,
                           const Eigen::MatrixXd& y) {
  return relaxed_value(build_energy(model, scene), y);
}

inline std::vector<int> cornell_feature_subset(const std::string& which) {
  // Cornell order: 0-5 H_hist, 6-7 S_hist, 8-9 V_hist, 10-12 HAvg SAvg VAvg, 13 horizontalExtent,
  // 14 zExtent, 15 centroid_z, 16 normal_z, 17 linearness, 18 planarness, 19 scatter,
  // 20-50 HOG0..30, 51 distance_from_wall.
  std::vector<int> out;
  if (which == "all") {
    for (int f = 0; f < 52; ++f) out.push_back(f);
  } else if (which == "image") {
    for (int f = 0; f <= 12; ++f) out.push_back(f);
    for (int f = 20; f <= 50; ++f) out.push_back(f);
  } else if (which == "shape") {
    for (int f = 13; f <= 19; ++f) out.push_back(f);
    out.push_back(51);
  } else {
    throw InvalidArgument("unknown feature set '" + which + "' (expected image, shape or all)");
  }
  return out;
}

}  // namespace scenelab
