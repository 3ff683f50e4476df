// `scenelab info PATH [--json]`: what a scene bundle, a PCD/PLY file or a Cornell folder holds
// (counts of scenes, nodes, edges, classes and folds; or points, fields, labels, views).
// With --json, one JSON object on stdout; otherwise a short human summary.
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "command.hpp"
#include "scenelab/core/error.hpp"
#include "scenelab/io/cornell.hpp"
#include "scenelab/io/point_cloud.hpp"
#include "scenelab/io/scene_bundle.hpp"

namespace scenelab::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

json cornell_info(const fs::path& path) {
  const SegmentDataset ds = read_cornell(path);
  json j;
  j["kind"] = "cornell";
  j["path"] = path.string();
  j["label_set"] = ds.label_set.kind;
  j["scenes"] = ds.scenes.size();
  j["nodes"] = ds.num_nodes();
  j["labelled_nodes"] = ds.num_labelled_nodes();
  j["edges"] = ds.num_edges();
  j["classes"] = ds.label_set.size();
  j["folds"] = ds.folds.size();
  j["node_features"] = ds.scenes.empty() ? 0 : ds.scenes.front().node_features.cols();
  j["edge_features"] = ds.scenes.empty() ? 0 : ds.scenes.front().edge_features.cols();
  j["node_binned"] = ds.node_binned;
  j["edge_binned"] = ds.edge_binned;
  j["num_assoc_edge_features"] = ds.num_assoc_edge_features;
  bool raw = !ds.scenes.empty();
  for (const auto& s : ds.scenes) raw = raw && s.raw_node_features.cols() > 0;
  j["raw_node_features"] = raw;
  return j;
}

void add_scene_info(json& j, const Scene& s) {
  j["points"] = s.size();
  j["valid_points"] = s.valid_points();
  j["organized"] = s.organized();
  j["width"] = s.width;
  j["height"] = s.height;
  j["has_rgb"] = s.has_rgb();
  j["views"] = s.views.size();
  j["sensor_origin"] = {s.sensor_origin.x(), s.sensor_origin.y(), s.sensor_origin.z()};
  if (s.has_labels()) j["labels"] = std::set<std::int32_t>(s.label.begin(), s.label.end());
  if (s.has_segments())
    j["segments"] = std::set<std::int32_t>(s.segment.begin(), s.segment.end()).size();
  if (s.has_instances())
    j["instances"] = std::set<std::int32_t>(s.instance.begin(), s.instance.end()).size();
}

json cloud_info(const fs::path& path) {
  const PointCloudFile f = read_point_cloud_file(path);
  json j;
  j["kind"] = "point_cloud";
  j["path"] = path.string();
  j["format"] = f.format;
  j["fields"] = f.fields;
  add_scene_info(j, f.scene);
  return j;
}

json bundle_info(const fs::path& path) {
  const Scene s = read_scene_bundle(path);
  json j;
  j["kind"] = "scene_bundle";
  j["path"] = path.string();
  j["scene_kind"] = s.kind;
  j["fields"] = pcd_fields_for(s);
  add_scene_info(j, s);
  return j;
}

json info(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw IoError("does not exist", path.string());
  if (fs::is_directory(path, ec)) {
    if (is_scene_bundle(path)) return bundle_info(path);
    if (is_cornell_folder(path)) return cornell_info(path);
    throw IoError("folder is neither a scene bundle nor a Cornell folder", path.string());
  }
  return cloud_info(path);
}

std::string human(const json& j) {
  std::ostringstream o;
  const std::string kind = j["kind"];
  o << j["path"].get<std::string>() << ": ";
  if (kind == "cornell") {
    o << "Cornell " << j["label_set"].get<std::string>() << " data\n"
      << "  scenes " << j["scenes"] << ", nodes " << j["nodes"] << " (" << j["labelled_nodes"]
      << " in the " << j["classes"] << " classes), edges " << j["edges"] << ", folds " << j["folds"]
      << "\n"
      << "  node features " << j["node_features"]
      << (j["node_binned"].get<bool>() ? " binned" : " raw") << ", edge features "
      << j["edge_features"] << "\n";
    return o.str();
  }
  o << (kind == "scene_bundle" ? "scene bundle" : j["format"].get<std::string>()) << "\n";
  o << "  points " << j["points"] << " (" << j["valid_points"] << " valid)";
  if (j["organized"].get<bool>()) o << ", organized " << j["width"] << "x" << j["height"];
  o << "\n  fields";
  for (const auto& f : j["fields"]) o << " " << f.get<std::string>();
  o << "\n";
  if (j.contains("labels"))
    o << "  distinct labels " << j["labels"].size() << ": " << j["labels"].dump() << "\n";
  if (j.contains("segments")) o << "  segments " << j["segments"] << "\n";
  if (j["views"].get<int>() > 0) o << "  views " << j["views"] << "\n";
  return o.str();
}

const Registration kInfo{
    "info", [](CLI::App& app) {
      auto* cmd =
          app.add_subcommand("info", "Describe a scene bundle, a PCD/PLY file or a Cornell folder");
      auto path = std::make_shared<std::string>();
      auto as_json = std::make_shared<bool>(false);
      cmd->add_option("PATH", *path, "scene bundle, .pcd/.ply file or Cornell folder")->required();
      cmd->add_flag("--json", *as_json, "print one JSON object on stdout");
      cmd->callback([path, as_json] {
        const json j = info(*path);
        if (*as_json)
          std::cout << j.dump() << "\n";
        else
          std::cout << human(j);
      });
    }};

}  // namespace
}  // namespace scenelab::cli
