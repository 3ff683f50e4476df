// Readers for the Cornell RGB-D scene labelling data (../shared/data/cornell/): the SVM-struct
// scene files of home (binned node and edge features), the raw node feature table nodefeats.tsv
// (office and home), the label and object maps and the published folds. See docs/io.md.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "scenelab/core/dataset.hpp"
#include "scenelab/core/label_set.hpp"

namespace scenelab {

/// Raw features per Cornell node feature (52) and indicators per feature in the binned files.
inline constexpr int kCornellRawNodeFeatures = 52;
inline constexpr int kCornellRawEdgeFeatures = 43;
inline constexpr int kCornellBinsPerFeature = 10;
/// Columns of the binned node (520) and edge (430) features of home/scenes/datas_<n>.txt.
inline constexpr int kCornellBinnedNodeColumns = kCornellRawNodeFeatures * kCornellBinsPerFeature;
inline constexpr int kCornellBinnedEdgeColumns = kCornellRawEdgeFeatures * kCornellBinsPerFeature;

/// The 52 raw node feature names in Cornell column order (H_hist0..5, S_hist0..1, V_hist0..1,
/// HAvg, SAvg, VAvg, horizontalExtent, zExtent, centroid_z, normal_z, linearness, planarness,
/// scatter, HOG0..30, distance_from_wall).
const std::vector<std::string>& cornell_node_feature_names();
/// Names of the 43 raw edge features of the binned files: "edge_0".."edge_42" (unnamed there).
const std::vector<std::string>& cornell_edge_feature_names();

/// True when `folder` holds a Cornell data folder: a `labelmap.txt` plus either `nodefeats.tsv`
/// or a `scenes/` folder with at least one `datas_<n>.txt`. Recognised by these files only;
/// the content is checked by read_cornell.
bool is_cornell_folder(const std::filesystem::path& folder);

/// Reads a Cornell folder (home or office) into a SegmentDataset.
///
/// Label set: office() or home(), recognised from the folder's CONTENT: its objectmap.txt
/// (converted to 0-based classes) must equal the objects of one built-in set, and its
/// labelmap.txt must use exactly the classes 1..17; when `../raw_label_names.txt` exists, every
/// class name must be the raw name of one of the raw labels mapped to it (wall <- wall, window).
/// The folder name is not used. Labels are 0-based classes, -1 outside the 17 classes.
///
/// With `scenes/datas_<n>.txt` (home): one SegmentScene per file, sorted by n, named
/// "datas_<n>"; node_features N x 520 and edge_features E x 430, 0/1, node_binned = edge_binned =
/// true, bins_per_feature = 10. Binned column f*10+b is raw feature f, bin b (b = 0..9); the
/// indicators are cumulative (for each f non-decreasing in b, checked on read; on the Cornell
/// data the count of ones falls as the raw value grows, i.e. bin b is [x <= t_b] with ascending
/// thresholds). Edges are node indices (edge lines name segment ids). num_assoc_edge_features is
/// the A of line 1 of the scene files exactly as the files give it (10 on the Cornell data; the
/// README calls it the number of leading binned edge features that are associative; its unit is
/// for the learner to decide); all files must agree. When nodefeats.tsv is present and holds
/// every node of every scene (joined by scene number n and segment id, with its raw label
/// mapping to the node's class), raw_node_features is that N x 52 block; otherwise it is left
/// with 0 columns. Folds: fold<k>.train / fold<k>.test for k = 1, 2, ... (file names of
/// scenes/), checked so that train and test are disjoint, cover all scenes, and every scene is in
/// exactly one test fold.
///
/// Without scenes/ (office): nodefeats.tsv only; one scene per scene number (sorted), named
/// "scene <n>", every row kept in file order, raw features N x 52 (node_binned false), no edges
/// (edge_features E x 0), folds: 4 contiguous groups of scenes in scene-number order (sizes
/// differ by at most one; 6 each for office).
///
/// node_feature_names: the 52 raw Cornell names (see read_cornell_nodefeats). edge_feature_names:
/// the 43 raw edge features, named "edge_<f>" (the files do not name them).
/// Throws IoError (missing files) or ParseError (file, line, fault) on malformed input.
SegmentDataset read_cornell(const std::filesystem::path& folder);

/// Reads one SVM-struct scene file `datas_<n>.txt`: line 1 `N E K A`, N node lines
/// `class segment_id 1:v .. 520:v`, E edge lines `class_i class_j segment_i segment_j 1:v ..
/// 430:v`. Classes are 1-based in the file (1..K) and 0-based in the result; K must equal
/// labels.size(). Indices must be strictly increasing and within 1..520 (nodes) / 1..430 (edges);
/// absent indices are 0; values must be 0 or 1 and cumulative per feature. Edge classes must
/// agree with the node lines; an edge naming an unknown segment, a duplicate segment id, a line
/// count that differs from N and E, or trailing content is a ParseError naming file:line.
/// The result's name is the file stem; raw_node_features has 0 columns.
SegmentScene read_cornell_scene(const std::filesystem::path& datas_file, const LabelSet& labels);

/// The rows of a nodefeats.tsv file, in file order.
struct CornellNodeTable {
  std::vector<int> scene;      ///< scene number of row r
  std::vector<int> segment;    ///< segment id of row r
  std::vector<int> raw_label;  ///< raw label id (1-based line of raw_label_names.txt)
  Eigen::MatrixXd features;    ///< rows x F (F = 52 on the Cornell data), all finite
  /// Column names from the `#name` lines after the first three (scene, segment, label). A
  /// trailing "0" is dropped from a name when no other column shares its stem (HAvg0 -> HAvg,
  /// centroid_z0 -> centroid_z, distance_from_wall0 -> distance_from_wall); indexed families
  /// (H_hist0..5, S_hist0..1, V_hist0..1, HOG0..30) keep their indices.
  std::vector<std::string> names;
};

/// Reads a nodefeats.tsv table: `#name` header lines (at least 3 + 1), `@DATA`, then one
/// tab-separated row per segment with exactly 3 + F values (a trailing tab is allowed).
/// Throws ParseError (file:line) on a wrong column count, a non-integer id, a raw label < 1, a
/// non-finite or malformed feature, or a duplicate (scene, segment) pair.
CornellNodeTable read_cornell_nodefeats(const std::filesystem::path& tsv);

}  // namespace scenelab
