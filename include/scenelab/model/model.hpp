// The paper's pairwise MRF as a linear model: label space, clique types per edge-feature group,
// the four variants (node_only / assoc / nonassoc / parsimon), the weight layout, the joint
// feature map Psi(x,y), the discriminant f(x,y;w) = w . Psi(x,y) and the Energy handed to
// inference/. model_file.hpp saves and loads a Model.
#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "scenelab/binning/binning.hpp"
#include "scenelab/core/dataset.hpp"
#include "scenelab/core/energy.hpp"
#include "scenelab/core/label_set.hpp"

namespace scenelab {

/// Which clique structure the edge features get (the paper's svm_node_only, svm_mrf_assoc,
/// svm_mrf_nonassoc, svm_mrf_parsimon).
enum class Variant { node_only, assoc, nonassoc, parsimon };

const char* to_string(Variant variant);
/// Throws InvalidArgument for an unknown name.
Variant parse_variant(const std::string& name);

/// The label pairs T_t one edge-feature group is coupled to.
enum class CliqueType {
  associative,         ///< (k,k) only
  object_associative,  ///< (l,k) with l,k parts of one object, self loops included (T_oa)
  non_associative,     ///< all K^2 pairs (T_na)
};

/// What the model labels: the classes (one per node) or the attributes (any subset per node).
enum class LabelSpace { classes, attributes };

/// One edge-feature group: a contiguous range of the scene's (binned) edge columns, a bias column
/// appended when the model has biases, and its label pairs.
struct EdgeGroup {
  CliqueType clique = CliqueType::non_associative;
  int first_column = 0;                    ///< into the binned edge features
  int num_columns = 0;                     ///< not counting the bias
  std::vector<std::pair<int, int>> pairs;  ///< (l,k), the weight blocks of this group
};

/// How a scene's stored features become the model's inputs.
struct FeatureSpec {
  /// Raw node features used (indices into the 52 Cornell features); empty: all of them.
  std::vector<int> node_features;
  /// true: node columns are taken binned from SegmentScene::node_features (column f*bins+b);
  /// false: raw values (SegmentScene::raw_node_features when it has columns, else node_features)
  /// are binned with `node_binning`.
  bool node_given_binned = true;
  Binning node_binning;       ///< fitted on training scenes when !node_given_binned
  int bins_per_feature = 10;  ///< of the given binned node columns
  int num_raw_node_features = 52;
  /// Raw columns (indices into the raw node values) that enter unbinned, as real values, after
  /// the binned node columns (e.g. stacked class log-probabilities); empty by default. Models
  /// with such inputs are not saved to model files (ModelError).
  std::vector<int> node_real_features;
  int num_edge_columns = 0;        ///< binned edge columns of the scenes
  int num_assoc_edge_columns = 0;  ///< leading edge columns that are (object-)associative
};

/// Nodes and edges of one scene as the model sees them.
struct PreparedScene {
  Eigen::MatrixXd x;                 ///< N x num_node_inputs (selected binned columns, then bias)
  std::vector<Edge> edges;           ///< directed
  std::vector<Eigen::MatrixXd> phi;  ///< per edge group: E x group inputs (columns, then bias)
  std::vector<int> reverse;          ///< per edge: index of the edge (j,i), or -1
  int num_nodes() const { return static_cast<int>(x.rows()); }
};

/// A linear model over the MRF. Weights are laid out as: node block (num_node_inputs x K,
/// column k = w_k), then per edge group g a (group inputs x |pairs_g|) block, each column-major.
/// Psi and the Energy are normalised per example: node terms by 1/N, edge terms by
/// edge_scale/N, so that every scene weighs the same in the 1-slack objective (the paper's 1/n
/// averages over scenes) and the edge part, summed over about E/N edges per node, does not
/// dominate the node part.
struct Model {
  Variant variant = Variant::parsimon;
  LabelSpace label_space = LabelSpace::classes;
  LabelSet label_set;
  FeatureSpec features;
  bool bias = true;         ///< a constant-1 input on nodes and on every edge group
  double edge_scale = 1.0;  ///< typically num_nodes / num_edges of the training set
  std::vector<EdgeGroup> groups;
  Eigen::VectorXd w;

  int num_labels() const;
  int num_node_inputs() const;
  int group_inputs(int g) const;
  int group_offset(int g) const;  ///< first weight of group g
  int num_weights() const;
};

/// Builds the clique structure of `variant` (zero weights). `num_assoc_edge_columns` columns
/// are the associative group in parsimon (object-associative); assoc and nonassoc put all edge
/// columns in one group of their type. node_only has no groups.
Model make_model(Variant variant, LabelSpace space, const LabelSet& labels, FeatureSpec features,
                 bool bias = true, double edge_scale = 1.0);

/// The model's inputs for one scene (selects and bins node features, splits edge columns).
/// Throws InvalidArgument when the scene's columns do not fit the model's FeatureSpec.
PreparedScene prepare_scene(const Model& model, const SegmentScene& scene);

/// N x K 0/1 ground truth of a scene in the model's label space (attributes of the node's
/// class for LabelSpace::attributes). Nodes with label -1 get an all-zero row.
Eigen::MatrixXd target_matrix(const Model& model, const SegmentScene& scene);

/// The Energy whose value at y is f(x,y;w) (for integral y; Energy::evaluate).
Energy build_energy(const Model& model, const PreparedScene& scene);

/// Value of the LP relaxation objective at y: each product y_il y_jk is replaced by the z
/// the relaxation picks given y: min(y_il, y_jk) for a positive score, max(0, y_il + y_jk - 1)
/// for a negative one (Finley & Joachims 2008). The terms of (i,j,l,k) and of the reverse edge
/// (j,i,k,l) multiply the same two indicators and are merged first (the sign of their sum
/// decides), as QPBO's roof dual does. Equals Energy::evaluate for integral y.
double relaxed_value(const Energy& energy, const Eigen::MatrixXd& y);

/// For each edge (i,j), the index of an edge (j,i), or -1.
std::vector<int> reverse_edges(const std::vector<Edge>& edges);

/// The merged score of (e,l,k) with its reverse term (see relaxed_value).
double merged_pair_score(const Energy& energy, const std::vector<int>& reverse, int e, int l,
                         int k);

/// The z of relaxed_value for edge e, labels l,k.
double relaxed_z(double score, double yil, double yjk);

/// Psi(x,y) (num_weights). For half-integral y, z follows relaxed_value under `energy` (the
/// model's energy for this scene, so that w . Psi == relaxed_value); `energy` may be null only
/// when y is integral.
Eigen::VectorXd joint_feature(const Model& model, const PreparedScene& scene,
                              const Eigen::MatrixXd& y, const Energy* energy = nullptr);

/// f(x,y;w) = relaxed_value(build_energy(model, scene), y).
double discriminant(const Model& model, const PreparedScene& scene, const Eigen::MatrixXd& y);

/// Image features (colour histograms, mean HSV, HOG), shape features (extents, centroid height,
/// normal, eigenvalue features, distance_from_wall), or all 52, as Cornell column indices.
std::vector<int> cornell_feature_subset(const std::string& which);

}  // namespace scenelab

#include "scenelab/model/detail/model_impl.hpp"
