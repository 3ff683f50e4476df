// Scene bundle reading and writing: cloud.pcd through point_cloud.cpp, views.json through
// nlohmann-json, images through OpenCV. Writing goes to a temporary sibling folder that is
// then exchanged with (or renamed to) the target, so no reader ever sees half a bundle.
#include "scenelab/io/scene_bundle.hpp"

#include <fcntl.h>
#include <stdio.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "file_util.hpp"
#include "scenelab/core/error.hpp"
#include "scenelab/core/label_set.hpp"
#include "scenelab/io/point_cloud.hpp"

namespace scenelab {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The first fault of a scene that a bundle must not hold, or empty.
std::string scene_fault(const Scene& s) {
  try {
    s.check_consistent();
  } catch (const InvalidArgument& e) {
    return e.message();
  }
  for (std::size_t v = 0; v < s.views.size(); ++v) {
    const View& view = s.views[v];
    const std::string at = "view " + std::to_string(v) + ": ";
    const Eigen::Matrix4d m = view.pose.matrix();
    if (!m.allFinite()) return at + "pose is not finite";
    if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 0)
      return at + "pose's last row is not 0 0 0 1";
    const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
    if ((r * r.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
        r.determinant() < 0)
      return at + "pose rotation is not orthonormal";
    const Intrinsics& k = view.intrinsics;
    if (k.width <= 0 || k.height <= 0 || !(k.fx > 0) || !(k.fy > 0) || !std::isfinite(k.fx) ||
        !std::isfinite(k.fy) || !std::isfinite(k.cx) || !std::isfinite(k.cy))
      return at + "intrinsics must have positive size and focal lengths and finite centre";
    if (!view.rgb.empty() &&
        (view.rgb.type() != CV_8UC3 || view.rgb.cols != k.width || view.rgb.rows != k.height))
      return at + "image must be CV_8UC3 of " + std::to_string(k.width) + "x" +
             std::to_string(k.height) + ", is " + std::to_string(view.rgb.cols) + "x" +
             std::to_string(view.rgb.rows);
  }
  const bool builtin = s.kind == "office" || s.kind == "home";
  const int classes = builtin ? LabelSet::builtin(s.kind).size() : 0;
  for (std::size_t p = 0; p < s.size(); ++p) {
    const std::string at = "point " + std::to_string(p) + ": ";
    if (s.has_views() && s.view[p] != kNone) {
      const Intrinsics& k = s.views[s.view[p]].intrinsics;
      if (!s.pixel_u.empty() && (s.pixel_u[p] < 0 || s.pixel_u[p] >= k.width))
        return at + "pixel u " + std::to_string(s.pixel_u[p]) + " outside its view's width " +
               std::to_string(k.width);
      if (!s.pixel_v.empty() && (s.pixel_v[p] < 0 || s.pixel_v[p] >= k.height))
        return at + "pixel v " + std::to_string(s.pixel_v[p]) + " outside its view's height " +
               std::to_string(k.height);
    }
    if (s.has_labels() && (s.label[p] < kNone || (builtin && s.label[p] >= classes)))
      return at + "unknown label id " + std::to_string(s.label[p]) +
             (builtin ? " (" + s.kind + " has classes 0.." + std::to_string(classes - 1) + ")"
                      : std::string(" (below -1)"));
    if (s.has_instances() && s.instance[p] < kNone)
      return at + "instance id " + std::to_string(s.instance[p]) + " below -1";
    if (s.has_segments() && s.segment[p] < kNone)
      return at + "segment id " + std::to_string(s.segment[p]) + " below -1";
  }
  return {};
}

json to_json(const Scene& s) {
  json j;
  j["format"] = kBundleFormat;
  j["version"] = kBundleVersion;
  j["kind"] = s.kind;
  j["cloud"] = kBundleCloud;
  j["points"] = s.size();
  j["width"] = s.width;
  j["height"] = s.height;
  j["fields"] = pcd_fields_for(s);
  j["sensor_origin"] = {s.sensor_origin.x(), s.sensor_origin.y(), s.sensor_origin.z()};
  j["views"] = json::array();
  for (std::size_t v = 0; v < s.views.size(); ++v) {
    const View& view = s.views[v];
    json jv;
    std::vector<double> pose;
    const Eigen::Matrix4d m = view.pose.matrix();
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) pose.push_back(m(r, c));
    jv["pose"] = pose;
    const Intrinsics& k = view.intrinsics;
    jv["intrinsics"] = {{"width", k.width}, {"height", k.height}, {"fx", k.fx},
                        {"fy", k.fy},       {"cx", k.cx},         {"cy", k.cy}};
    jv["image"] = view.rgb.empty() ? json(nullptr) : json("views/" + std::to_string(v) + ".png");
    j["views"].push_back(jv);
  }
  return j;
}

// Typed access to views.json members: ParseError naming the file and the member.
struct JsonReader {
  const fs::path& file;
  [[noreturn]] void fail(const std::string& what) const { throw ParseError(what, file.string()); }
  const json& member(const json& j, const char* key, const std::string& ctx) const {
    if (!j.is_object() || !j.contains(key)) fail(ctx + "missing '" + key + "'");
    return j.at(key);
  }
  double number(const json& j, const char* key, const std::string& ctx) const {
    const json& v = member(j, key, ctx);
    if (!v.is_number() || !std::isfinite(v.get<double>()))
      fail(ctx + "'" + key + "' must be a finite number");
    return v.get<double>();
  }
  long long integer(const json& j, const char* key, const std::string& ctx) const {
    const json& v = member(j, key, ctx);
    if (!v.is_number_integer()) fail(ctx + "'" + key + "' must be an integer");
    return v.get<long long>();
  }
  std::string string(const json& j, const char* key, const std::string& ctx) const {
    const json& v = member(j, key, ctx);
    if (!v.is_string()) fail(ctx + "'" + key + "' must be a string");
    return v.get<std::string>();
  }
};

bool safe_relative(const fs::path& p) {
  if (p.empty() || p.is_absolute()) return false;
  for (const auto& part : p)
    if (part == "..") return false;
  return true;
}

void write_views_json(const json& j, const fs::path& file) {
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) throw IoError("cannot open for writing", file.string());
  out << j.dump(2) << "\n";
  out.flush();
  if (!out) throw IoError("write failed", file.string());
}

bool directory_is_empty(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec) && fs::directory_iterator(p, ec) == fs::directory_iterator();
}

}  // namespace

bool is_scene_bundle(const fs::path& path) {
  std::error_code ec;
  return fs::is_directory(path, ec) && fs::is_regular_file(path / kBundleCloud, ec) &&
         fs::is_regular_file(path / kBundleViews, ec);
}

Scene read_scene_bundle(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_directory(path, ec))
    throw IoError("scene bundle folder does not exist", path.string());
  const fs::path views_file = path / kBundleViews;
  const std::string text = io_detail::read_whole_file(views_file);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::parse_error& e) {
    throw ParseError(std::string("invalid JSON: ") + e.what(), views_file.string());
  }
  const JsonReader r{views_file};
  if (!j.is_object()) r.fail("top level must be an object");
  if (r.string(j, "format", "") != kBundleFormat)
    r.fail("'format' is not '" + std::string(kBundleFormat) + "'");
  if (r.integer(j, "version", "") != kBundleVersion)
    r.fail("unsupported bundle version " + std::to_string(r.integer(j, "version", "")));
  const fs::path cloud_file = path / kBundleCloud;
  PointCloudFile cloud = read_point_cloud_file(cloud_file);
  Scene s = std::move(cloud.scene);
  s.kind = r.string(j, "kind", "");
  const long long points = r.integer(j, "points", "");
  if (points != static_cast<long long>(s.size()))
    r.fail("'points' is " + std::to_string(points) + " but cloud.pcd holds " +
           std::to_string(s.size()));
  if (r.integer(j, "width", "") != s.width || r.integer(j, "height", "") != s.height)
    r.fail("'width'/'height' disagree with the organization of cloud.pcd");
  const json& fields = r.member(j, "fields", "");
  if (!fields.is_array() || fields.get<std::vector<json>>().size() != cloud.fields.size())
    r.fail("'fields' disagree with the fields of cloud.pcd");
  for (std::size_t f = 0; f < cloud.fields.size(); ++f)
    if (!fields[f].is_string() || fields[f].get<std::string>() != cloud.fields[f])
      r.fail("'fields' disagree with the fields of cloud.pcd at '" + cloud.fields[f] + "'");
  const json& origin = r.member(j, "sensor_origin", "");
  if (!origin.is_array() || origin.size() != 3) r.fail("'sensor_origin' must be 3 numbers");
  for (int i = 0; i < 3; ++i) {
    if (!origin[i].is_number()) r.fail("'sensor_origin' must be 3 numbers");
    s.sensor_origin[i] = origin[i].get<double>();
  }
  const json& views = r.member(j, "views", "");
  if (!views.is_array()) r.fail("'views' must be an array");
  for (std::size_t v = 0; v < views.size(); ++v) {
    const std::string ctx = "view " + std::to_string(v) + ": ";
    const json& jv = views[v];
    View view;
    const json& pose = r.member(jv, "pose", ctx);
    if (!pose.is_array() || pose.size() != 16) r.fail(ctx + "'pose' must be 16 numbers");
    Eigen::Matrix4d m;
    for (int i = 0; i < 16; ++i) {
      if (!pose[i].is_number()) r.fail(ctx + "'pose' must be 16 numbers");
      m(i / 4, i % 4) = pose[i].get<double>();
    }
    if (!m.allFinite()) r.fail(ctx + "pose is not finite");
    if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 0)
      r.fail(ctx + "pose's last row is not 0 0 0 1");
    view.pose.matrix() = m;
    const json& k = r.member(jv, "intrinsics", ctx);
    const std::string kctx = ctx + "intrinsics: ";
    view.intrinsics.width = static_cast<int>(r.integer(k, "width", kctx));
    view.intrinsics.height = static_cast<int>(r.integer(k, "height", kctx));
    view.intrinsics.fx = r.number(k, "fx", kctx);
    view.intrinsics.fy = r.number(k, "fy", kctx);
    view.intrinsics.cx = r.number(k, "cx", kctx);
    view.intrinsics.cy = r.number(k, "cy", kctx);
    const json& image = r.member(jv, "image", ctx);
    if (image.is_string()) {
      const fs::path rel = image.get<std::string>();
      if (!safe_relative(rel)) r.fail(ctx + "image path '" + rel.string() + "' leaves the bundle");
      const fs::path file = path / rel;
      if (!fs::is_regular_file(file, ec)) r.fail(ctx + "image " + rel.string() + " is missing");
      view.rgb = cv::imread(file.string(), cv::IMREAD_COLOR);
      if (view.rgb.empty()) r.fail(ctx + "image " + rel.string() + " cannot be decoded");
    } else if (!image.is_null()) {
      r.fail(ctx + "'image' must be a file name or null");
    }
    s.views.push_back(std::move(view));
  }
  const std::string fault = scene_fault(s);
  if (!fault.empty()) r.fail(fault);
  return s;
}

void write_scene_bundle(const Scene& scene, const fs::path& path_in) {
  const fs::path path = fs::absolute(path_in).lexically_normal();
  const std::string fault = scene_fault(scene);
  if (!fault.empty()) throw InvalidArgument(fault, path.string());
  if (scene.empty()) throw InvalidArgument("cannot write a scene without points", path.string());
  std::error_code ec;
  const bool exists = fs::exists(path, ec);
  if (exists && !is_scene_bundle(path) && !directory_is_empty(path))
    throw IoError("exists and is not a scene bundle; refusing to replace it", path.string());
  static std::atomic<int> counter{0};
  const std::string suffix = ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
  // Hidden sibling names (built by appending: GCC 12 misreports "." + std::string).
  auto sibling = [&](const std::string& tag) {
    std::string name = ".";
    name.append(path.filename().string()).append(tag).append(suffix);
    return path.parent_path() / name;
  };
  const fs::path tmp = sibling("");
  fs::remove_all(tmp, ec);
  try {
    if (!fs::create_directories(tmp / "views", ec) || ec)
      throw IoError("cannot create temporary folder", tmp.string());
    write_pcd(scene, tmp / kBundleCloud, {PcdEncoding::kBinaryCompressed});
    for (std::size_t v = 0; v < scene.views.size(); ++v) {
      if (scene.views[v].rgb.empty()) continue;
      const fs::path img = tmp / "views" / (std::to_string(v) + ".png");
      bool ok = false;
      try {
        ok = cv::imwrite(img.string(), scene.views[v].rgb);
      } catch (const cv::Exception& e) {
        throw IoError(std::string("cannot write image: ") + e.what(), img.string());
      }
      if (!ok) throw IoError("cannot write image", img.string());
    }
    write_views_json(to_json(scene), tmp / kBundleViews);
    if (!exists) {
      fs::rename(tmp, path, ec);
      if (ec)
        throw IoError("cannot rename the new bundle into place: " + ec.message(), path.string());
      return;
    }
    // Swap the new folder with the old one in one step, then remove the old one.
    if (::renameat2(AT_FDCWD, tmp.c_str(), AT_FDCWD, path.c_str(), RENAME_EXCHANGE) == 0) {
      fs::remove_all(tmp, ec);
      return;
    }
    const fs::path old = sibling(".old");
    fs::rename(path, old, ec);
    if (ec) throw IoError("cannot move the old bundle aside: " + ec.message(), path.string());
    fs::rename(tmp, path, ec);
    if (ec) {
      std::error_code ec2;
      fs::rename(old, path, ec2);
      throw IoError("cannot rename the new bundle into place: " + ec.message(), path.string());
    }
    fs::remove_all(old, ec);
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
}

}  // namespace scenelab
