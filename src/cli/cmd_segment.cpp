// `scenelab segment SCENE --out SCENE [--json] [--method auto|points|voxels] [--slab-edge M]
// [--slab-band M] [--up X Y Z]`:
// region-growing segmentation and the segment graph of a scene bundle or a plain PCD/PLY file;
// writes the scene with a segment id per point (a bundle, or a PCD when --out ends in .pcd) and
// reports points, segments, edges and seconds.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "command.hpp"
#include "scenelab/core/error.hpp"
#include "scenelab/graph/segment_graph.hpp"
#include "scenelab/io/point_cloud.hpp"
#include "scenelab/io/scene_bundle.hpp"
#include "scenelab/segmentation/segmentation.hpp"

namespace scenelab::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct SegmentOptions {
  std::string input, output;
  bool as_json = false;
  double context_range = 0.0;  // 0: default_context_range(scene.kind)
  double distance_factor = SegmentationParams{}.distance_factor;
  double normal_angle_deg = SegmentationParams{}.normal_angle_deg;
  int min_segment_size = SegmentationParams{}.min_segment_size;
  std::uint64_t seed = 0;
  std::string method = "auto";  // auto | points | voxels
  double voxel_size = SegmentationParams{}.voxel_size;
  int voxel_min_segment_size = SegmentationParams{}.voxel_min_segment_size;
  int voxel_min_segment_size_under_cap = SegmentationParams{}.voxel_min_segment_size_under_cap;
  double voxel_slab_edge = SegmentationParams{}.voxel_slab_edge;
  double voxel_slab_band = SegmentationParams{}.voxel_slab_band;
  double voxel_front_band = SegmentationParams{}.voxel_front_band;
  double voxel_leg_strip_drop = SegmentationParams{}.voxel_leg_strip_drop;
  double voxel_leg_strip_recess = SegmentationParams{}.voxel_leg_strip_recess;
  bool no_border_points = false;
  double voxel_border_colour_weight = SegmentationParams{}.voxel_border_colour_weight;
  double voxel_border_keep = SegmentationParams{}.voxel_border_keep;
  int voxel_max_segments = SegmentationParams{}.voxel_max_segments;
  double voxel_max_segments_risk = SegmentationParams{}.voxel_max_segments_risk;
  bool no_last_resort = false;
  double voxel_colour_ratio = SegmentationParams{}.voxel_colour_ratio;
  double voxel_colour_split = SegmentationParams{}.voxel_colour_split;
  double voxel_colour_split_chroma = SegmentationParams{}.voxel_colour_split_chroma;
  double voxel_texture_split = SegmentationParams{}.voxel_texture_split;
  double voxel_merge_colour_jump = SegmentationParams{}.voxel_merge_colour_jump;
  double voxel_split_crease_deg = SegmentationParams{}.voxel_split_crease_deg;
  std::vector<double> up{SegmentationParams{}.up.x(), SegmentationParams{}.up.y(),
                         SegmentationParams{}.up.z()};
};

GrowthMethod parse_method(const std::string& m) {
  if (m == "auto") return GrowthMethod::automatic;
  if (m == "points") return GrowthMethod::points;
  if (m == "voxels") return GrowthMethod::voxels;
  throw InvalidArgument("must be auto, points or voxels, not '" + m + "'", "--method");
}

bool ends_with_pcd(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".pcd";
}

void run(const SegmentOptions& o) {
  const GrowthMethod method = parse_method(o.method);
  std::error_code ec;
  if (!fs::exists(o.input, ec)) throw IoError("does not exist", o.input);
  const bool bundle = fs::is_directory(o.input, ec);
  if (bundle && !is_scene_bundle(o.input))
    throw IoError("folder is not a scene bundle (cloud.pcd + views.json)", o.input);
  Scene scene = bundle ? read_scene_bundle(o.input) : read_point_cloud(o.input);
  SegmentationParams params;
  params.distance_factor = o.distance_factor;
  params.normal_angle_deg = o.normal_angle_deg;
  params.min_segment_size = o.min_segment_size;
  params.seed = o.seed;
  params.method = method;
  params.voxel_size = o.voxel_size;
  params.voxel_min_segment_size = o.voxel_min_segment_size;
  params.voxel_min_segment_size_under_cap = o.voxel_min_segment_size_under_cap;
  params.voxel_slab_edge = o.voxel_slab_edge;
  params.voxel_slab_band = o.voxel_slab_band;
  params.voxel_front_band = o.voxel_front_band;
  params.voxel_leg_strip_drop = o.voxel_leg_strip_drop;
  params.voxel_leg_strip_recess = o.voxel_leg_strip_recess;
  params.voxel_border_points = !o.no_border_points;
  params.voxel_border_colour_weight = o.voxel_border_colour_weight;
  params.voxel_border_keep = o.voxel_border_keep;
  params.voxel_max_segments = o.voxel_max_segments;
  params.voxel_max_segments_risk = o.voxel_max_segments_risk;
  params.voxel_max_segments_last_resort = !o.no_last_resort;
  params.voxel_colour_ratio = o.voxel_colour_ratio;
  params.voxel_merge_colour_ratio = o.voxel_colour_ratio;
  params.voxel_colour_split = o.voxel_colour_split;
  params.voxel_colour_split_chroma = o.voxel_colour_split_chroma;
  params.voxel_texture_split = o.voxel_texture_split;
  params.voxel_merge_colour_jump = o.voxel_merge_colour_jump;
  params.voxel_split_crease_deg = o.voxel_split_crease_deg;
  params.up = Eigen::Vector3d(o.up[0], o.up[1], o.up[2]);
  SegmentGraphParams graph_params;
  graph_params.context_range =
      o.context_range > 0.0 ? o.context_range : default_context_range(scene.kind);
  const auto t0 = std::chrono::steady_clock::now();
  const Segmentation seg = segment_scene(scene, params);
  const SegmentGraph graph = build_segment_graph(scene, seg, graph_params);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  scene.segment = seg.segment;
  if (ends_with_pcd(o.output)) {
    if (bundle) throw InvalidArgument("a scene bundle must be written as a bundle", o.output);
    write_pcd(scene, o.output);
  } else {
    write_scene_bundle(scene, o.output);
  }
  json j;
  j["points"] = scene.size();
  j["valid_points"] = seg.valid_points;
  j["segments"] = seg.num_segments;
  j["edges"] = graph.edges.size();
  j["undirected_edges"] = graph.edges.size() / 2;
  j["seconds"] = seconds;
  j["context_range"] = graph_params.context_range;
  j["organized_path"] = seg.organized_path;
  j["method"] = to_string(seg.method);
  j["voxels"] = seg.voxels;
  j["merged_points"] = seg.merged_points;
  j["dropped_points"] = seg.dropped_points;
  j["min_segment_size"] = seg.min_segment_size;
  j["out"] = o.output;
  if (o.as_json) {
    std::cout << j.dump() << "\n";
  } else {
    std::cout << o.input << ": " << seg.num_segments << " segments over " << seg.valid_points
              << " valid of " << scene.size() << " points, " << graph.edges.size() / 2
              << " segment pairs within " << graph_params.context_range << " m, " << seconds
              << " s -> " << o.output << "\n";
  }
}

const Registration kSegment{
    "segment", [](CLI::App& app) {
      auto* cmd = app.add_subcommand(
          "segment", "Over-segment a scene by region growing and build its segment graph");
      auto o = std::make_shared<SegmentOptions>();
      cmd->add_option("SCENE", o->input, "scene bundle folder, or a .pcd/.ply file")->required();
      cmd->add_option("--out", o->output,
                      "output: a scene bundle folder, or a .pcd file (plain PCD/PLY input only) "
                      "with a segment field")
          ->required();
      cmd->add_flag("--json", o->as_json, "print one JSON object on stdout");
      cmd->add_option("--context-range", o->context_range,
                      "metres; default by scene kind: office 0.3, home 0.6, other 0.3");
      cmd->add_option("--distance-factor", o->distance_factor,
                      "growth distance threshold / distance to camera (paper text: 0.1)");
      cmd->add_option("--normal-angle", o->normal_angle_deg, "degrees");
      cmd->add_option("--min-segment-size", o->min_segment_size, "points");
      cmd->add_option("--seed", o->seed, "seed of the random seed order");
      cmd->add_option("--method", o->method,
                      "auto (default: points on organized single-view frames, voxels on fused "
                      "or unorganized clouds), points (the paper's rule) or voxels");
      cmd->add_option("--voxel-size", o->voxel_size, "metres (voxels method)");
      cmd->add_option("--voxel-min-segment-size", o->voxel_min_segment_size,
                      "points (voxels method)");
      cmd->add_option("--voxel-min-segment-size-under-cap", o->voxel_min_segment_size_under_cap,
                      "points: the smaller minimum segment size used when the result stays "
                      "within --max-segments (voxels method; 0: off)");
      cmd->add_option("--slab-edge", o->voxel_slab_edge,
                      "metres: a top's edge face within this below an up-facing top at least "
                      "30 cm long joins it (voxels method; 0: off)");
      cmd->add_option("--slab-band", o->voxel_slab_band,
                      "metres: a top's front standing proud of the face below it, down to this "
                      "below the top, joins it down to its step (voxels method; 0: off; no "
                      "effect with --slab-edge 0)");
      cmd->add_option("--front-band", o->voxel_front_band,
                      "metres: the top of a vertical face standing proud of the rest, down to "
                      "this below the face's upper edge, becomes a segment of its own (a table "
                      "top's front edge with no top seen; voxels method; 0: off)");
      cmd->add_option("--leg-strip", o->voxel_leg_strip_drop,
                      "metres: the end columns of a vertical face reaching lower than its "
                      "columns' median bottom by more than this (a table's leg edges beside its "
                      "drawers), at most 8 cm wide, become segments of their own (voxels "
                      "method; 0: off)");
      cmd->add_option("--leg-recess", o->voxel_leg_strip_recess,
                      "metres: where --leg-strip cuts nothing, the end columns of a vertical "
                      "face standing 4 mm to 2 cm back from the rest, within this of its end, "
                      "become segments of their own (voxels method; 0: off)");
      cmd->add_flag("--no-border-points", o->no_border_points,
                    "every point takes its voxel's segment (voxels method; default: the points "
                    "of voxels at a segment border go to the segment whose local plane and "
                    "colour fit them best)");
      cmd->add_option("--border-colour-weight", o->voxel_border_colour_weight,
                      "weight of colour against the plane in the border points' cost (voxels "
                      "method; 0: planes only)");
      cmd->add_option("--border-keep", o->voxel_border_keep,
                      "a border point leaves its voxel's segment only for a cost lower by more "
                      "than this (voxels method)");
      cmd->add_option("--max-segments", o->voxel_max_segments,
                      "while more segments remain, the least risky joins are made (voxels "
                      "method; 0: no cap)");
      cmd->add_option("--max-segments-risk", o->voxel_max_segments_risk,
                      "no such join may make more than this share of its host's own points "
                      "(voxels method; inf: a hard cap)");
      cmd->add_flag("--no-last-resort", o->no_last_resort,
                    "no join beyond --max-segments-risk, so the cap can be missed (voxels "
                    "method; default: the cheapest joins are then made until it holds, by the "
                    "two segments' points, weighted up for unlike colours and normals)");
      cmd->add_option(
          "--colour-ratio", o->voxel_colour_ratio,
          "brightness ratio limit of the growth's and the merges' colour tests: "
          "(max + 10) / (min + 10) of the two colours' brightnesses (mean of R, G, B; voxels "
          "method; default 1.5; 0: off)");
      cmd->add_option("--colour-split", o->voxel_colour_split,
                      "RGB distance: a segment whose voxels' colours form two groups at least "
                      "this far apart, meeting at a sharp colour edge, is cut in two (voxels "
                      "method; default 16; 0: off)");
      cmd->add_option("--colour-split-chroma", o->voxel_colour_split_chroma,
                      "chroma distance (brightness taken out, scaled to a mid grey): the colour "
                      "split's second test, for two colours that differ in hue or saturation "
                      "rather than brightness (voxels method; default 5; 0: off, and off with "
                      "--colour-split 0)");
      cmd->add_option(
          "--texture-split", o->voxel_texture_split,
          "texture contrast (0..255): a patch whose points' brightness spreads about "
          "their voxels' means at least this much more than on the plain surface around "
          "it (writing on a board) is cut out of the surface's segment (voxels method; "
          "default 25; 0: off)");
      cmd->add_option("--merge-colour-jump", o->voxel_merge_colour_jump,
                      "share of the two colours' distance: two large segments whose colours "
                      "step across their border by at least this share of the distance between "
                      "their mean colours (an edge, not shading) are not merged (voxels method; "
                      "default 0.4; 0: off)");
      cmd->add_option("--split-crease", o->voxel_split_crease_deg,
                      "degrees: a region of two faces whose mean normals are at least this far "
                      "apart, meeting at a crease, flat rather than curved, is cut in two "
                      "(voxels method; default 16; 0: off)");
      cmd->add_option("--up", o->up,
                      "X Y Z: the world's up direction, used by the slab edges only (voxels "
                      "method; default 0 0 1; an upright camera's optical frame: 0 -1 0)")
          ->expected(3);
      cmd->callback([o] { run(*o); });
    }};

}  // namespace
}  // namespace scenelab::cli
