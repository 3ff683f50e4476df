// PCD and PLY reading into a Scene through PCL (pcl::PCDReader on an in-memory buffer, after
// our own header and size checks; pcl::PLYReader after a header check), and PCD writing through
// pcl::PCDWriter. PCL's console output is silenced while it runs: faults become typed errors.
#include "scenelab/io/point_cloud.hpp"

#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <set>
#include <sstream>

#include "file_util.hpp"
#include "pcl_util.hpp"
#include "scenelab/core/error.hpp"

namespace scenelab {

namespace fs = std::filesystem;
using io_detail::parse_double;
using io_detail::read_whole_file;
using io_detail::split_ws;

namespace io_detail {

std::mutex& pcl_console_mutex() {
  static std::mutex m;
  return m;
}

QuietPcl::QuietPcl() : lock_(pcl_console_mutex()) {
  saved_ = static_cast<int>(pcl::console::getVerbosityLevel());
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
}
QuietPcl::~QuietPcl() {
  pcl::console::setVerbosityLevel(static_cast<pcl::console::VERBOSITY_LEVEL>(saved_));
}

}  // namespace io_detail

namespace {

using io_detail::QuietPcl;

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// ---- PCD header ------------------------------------------------------------------------------

struct PcdHeader {
  std::vector<std::string> fields;
  std::vector<int> size;
  std::vector<char> type;
  std::vector<int> count;
  long long width = -1, height = 1, points = -1;
  std::string data;
  std::size_t data_offset = 0;
  std::size_t point_bytes() const {
    std::size_t b = 0;
    for (std::size_t f = 0; f < fields.size(); ++f)
      b += static_cast<std::size_t>(size[f]) * static_cast<std::size_t>(count[f]);
    return b;
  }
  int values_per_point() const {
    int v = 0;
    for (int c : count) v += c;
    return v;
  }
};

long long need_count(std::string_view tok, const std::string& where, const char* what) {
  long long v = 0;
  auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
  if (ec != std::errc() || p != tok.data() + tok.size() || v < 0)
    throw ParseError(std::string(what) + " '" + std::string(tok) + "' is not a count", where);
  return v;
}

PcdHeader parse_pcd_header(const std::string& bytes, const fs::path& file) {
  PcdHeader h;
  std::size_t pos = 0, line_no = 0;
  bool has_fields = false, has_size = false, has_type = false, has_count = false, has_width = false,
       has_data = false;
  while (pos < bytes.size()) {
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) end = bytes.size();
    std::string_view line(bytes.data() + pos, end - pos);
    ++line_no;
    pos = std::min(end + 1, bytes.size());
    const std::string where = io_detail::at_line(file, line_no);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.empty() || line.front() == '#') continue;
    const auto tok = split_ws(line);
    if (tok.empty()) continue;
    const std::string key(tok[0]);
    std::vector<std::string_view> vals(tok.begin() + 1, tok.end());
    if (key == "VERSION") {
    } else if (key == "FIELDS" || key == "COLUMNS") {
      for (auto v : vals) h.fields.emplace_back(v);
      has_fields = true;
    } else if (key == "SIZE") {
      for (auto v : vals) h.size.push_back(static_cast<int>(need_count(v, where, "SIZE")));
      has_size = true;
    } else if (key == "TYPE") {
      for (auto v : vals) {
        if (v.size() != 1) throw ParseError("unknown field type '" + std::string(v) + "'", where);
        h.type.push_back(v[0]);
      }
      has_type = true;
    } else if (key == "COUNT") {
      for (auto v : vals) h.count.push_back(static_cast<int>(need_count(v, where, "COUNT")));
      has_count = true;
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      if (vals.size() != 1) throw ParseError(key + " needs one value", where);
      const long long v = need_count(vals[0], where, key.c_str());
      (key == "WIDTH" ? h.width : key == "HEIGHT" ? h.height : h.points) = v;
      has_width = has_width || key == "WIDTH";
    } else if (key == "VIEWPOINT") {
      if (vals.size() != 7) throw ParseError("VIEWPOINT needs 7 values", where);
      for (auto v : vals) {
        double d = 0;
        if (!parse_double(v, d) || !std::isfinite(d))
          throw ParseError("VIEWPOINT value '" + std::string(v) + "' is not a finite number",
                           where);
      }
    } else if (key == "DATA") {
      if (vals.size() != 1) throw ParseError("DATA needs one value", where);
      h.data = std::string(vals[0]);
      if (h.data != "ascii" && h.data != "binary" && h.data != "binary_compressed")
        throw ParseError("unknown DATA encoding '" + h.data + "'", where);
      h.data_offset = pos;
      has_data = true;
      break;
    } else {
      throw ParseError("unknown PCD header entry '" + key + "' (not a PCD file?)", where);
    }
  }
  const std::string f = file.string();
  if (!has_data) throw ParseError("no DATA line: not a PCD header", f);
  if (!has_fields || h.fields.empty()) throw ParseError("header has no FIELDS", f);
  if (!has_size || !has_type) throw ParseError("header lacks SIZE or TYPE", f);
  if (!has_width) throw ParseError("header lacks WIDTH", f);
  if (!has_count) h.count.assign(h.fields.size(), 1);
  if (h.size.size() != h.fields.size() || h.type.size() != h.fields.size() ||
      h.count.size() != h.fields.size())
    throw ParseError("FIELDS names " + std::to_string(h.fields.size()) + " fields but SIZE/TYPE/" +
                         "COUNT give " + std::to_string(h.size.size()) + "/" +
                         std::to_string(h.type.size()) + "/" + std::to_string(h.count.size()),
                     f);
  std::set<std::string> names;
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    const char t = h.type[i];
    const int s = h.size[i];
    const bool ok = ((t == 'I' || t == 'U') && (s == 1 || s == 2 || s == 4 || s == 8)) ||
                    (t == 'F' && (s == 4 || s == 8));
    if (!ok)
      throw ParseError("unknown field type " + std::string(1, t) + std::to_string(s) +
                           " of field '" + h.fields[i] + "'",
                       f);
    if (h.count[i] < 1) throw ParseError("field '" + h.fields[i] + "' has COUNT 0", f);
    if (h.fields[i] != "_" && !names.insert(h.fields[i]).second)
      throw ParseError("field '" + h.fields[i] + "' appears twice", f);
  }
  if (h.height < 1) throw ParseError("HEIGHT must be at least 1", f);
  constexpr long long kMaxSide = std::numeric_limits<std::int32_t>::max();
  if (h.width > kMaxSide || h.height > kMaxSide || h.width * h.height > kMaxSide)
    throw ParseError("WIDTH x HEIGHT " + std::to_string(h.width) + "x" + std::to_string(h.height) +
                         " exceeds 2^31 points",
                     f);
  if (h.points < 0) h.points = h.width * h.height;
  if (h.points != h.width * h.height)
    throw ParseError("POINTS " + std::to_string(h.points) +
                         " differs from WIDTH*HEIGHT = " + std::to_string(h.width * h.height),
                     f);
  return h;
}

void check_pcd_data(const std::string& bytes, const PcdHeader& h, const fs::path& file) {
  const std::string f = file.string();
  const std::size_t have = bytes.size() - h.data_offset;
  const std::size_t need = static_cast<std::size_t>(h.points) * h.point_bytes();
  if (h.data == "binary") {
    if (have < need)
      throw ParseError("truncated binary data: header announces " + std::to_string(h.points) +
                           " points (" + std::to_string(need) + " bytes), file holds " +
                           std::to_string(have) + " bytes",
                       f);
    // Surplus bytes are allowed: PCL's own binary writer pads the file.
  } else if (h.data == "binary_compressed") {
    if (h.points == 0) return;
    if (have < 8) throw ParseError("truncated compressed data: no size words", f);
    std::uint32_t sizes[2];
    std::memcpy(sizes, bytes.data() + h.data_offset, 8);
    if (sizes[1] != need)
      throw ParseError("compressed block unpacks to " + std::to_string(sizes[1]) +
                           " bytes, header announces " + std::to_string(h.points) + " points (" +
                           std::to_string(need) + " bytes)",
                       f);
    if (sizes[0] == 0 || have - 8 < sizes[0])
      throw ParseError("truncated compressed data: block of " + std::to_string(sizes[0]) +
                           " bytes, file holds " + std::to_string(have - 8),
                       f);
  } else {  // ascii: one line per point, values_per_point numbers each
    std::size_t pos = h.data_offset, line_no = 0;
    long long rows = 0;
    const auto per_point = static_cast<std::size_t>(h.values_per_point());
    for (std::size_t i = 0; i < h.data_offset; ++i) line_no += bytes[i] == '\n';
    while (pos < bytes.size()) {
      std::size_t end = bytes.find('\n', pos);
      if (end == std::string::npos) end = bytes.size();
      std::string_view line(bytes.data() + pos, end - pos);
      ++line_no;
      pos = end + 1;
      const auto tok = split_ws(line.substr(0, line.find_last_not_of("\r") + 1));
      if (tok.empty()) continue;
      if (rows == h.points)
        throw ParseError(
            "more data lines than the " + std::to_string(h.points) + " points the header announces",
            io_detail::at_line(file, line_no));
      if (tok.size() != per_point)
        throw ParseError("point has " + std::to_string(tok.size()) + " values, header gives " +
                             std::to_string(per_point),
                         io_detail::at_line(file, line_no));
      std::size_t t = 0;
      for (std::size_t fi = 0; fi < h.fields.size(); ++fi)
        for (int c = 0; c < h.count[fi]; ++c, ++t) {
          double d = 0;
          if (!parse_double(tok[t], d) && lower(std::string(tok[t])) != "nan")
            throw ParseError("value '" + std::string(tok[t]) + "' of field '" + h.fields[fi] +
                                 "' is not a number",
                             io_detail::at_line(file, line_no));
          if (h.type[fi] != 'F' && d != std::floor(d))
            throw ParseError("value '" + std::string(tok[t]) + "' of integer field '" +
                                 h.fields[fi] + "' is not an integer",
                             io_detail::at_line(file, line_no));
        }
      ++rows;
    }
    if (rows < h.points)
      throw ParseError("truncated ASCII data: header announces " + std::to_string(h.points) +
                           " points, file has " + std::to_string(rows),
                       file.string());
  }
}

// ---- PLY header ------------------------------------------------------------------------------

struct PlyHeader {
  std::string format;
  long long vertices = -1;
  std::vector<std::string> vertex_properties;
  std::vector<std::string> vertex_types;
  std::size_t vertex_bytes = 0;  // binary: bytes per vertex (0 when a list property is present)
  std::size_t data_offset = 0;
  std::size_t bytes_before_vertices = 0;  // binary: fixed-size elements before "vertex"
  bool fixed_before = true;
};

int ply_type_size(const std::string& t) {
  static const std::pair<const char*, int> kTypes[] = {
      {"char", 1},  {"uchar", 1},   {"int8", 1},   {"uint8", 1},  {"short", 2}, {"ushort", 2},
      {"int16", 2}, {"uint16", 2},  {"int", 4},    {"uint", 4},   {"int32", 4}, {"uint32", 4},
      {"float", 4}, {"float32", 4}, {"double", 8}, {"float64", 8}};
  for (const auto& [name, size] : kTypes)
    if (t == name) return size;
  return 0;
}

// Value range of a PLY integer type; {0, 0} for floating-point types.
std::pair<double, double> ply_integer_range(const std::string& t) {
  if (t == "char" || t == "int8") return {-128, 127};
  if (t == "uchar" || t == "uint8") return {0, 255};
  if (t == "short" || t == "int16") return {-32768, 32767};
  if (t == "ushort" || t == "uint16") return {0, 65535};
  if (t == "int" || t == "int32") return {-2147483648.0, 2147483647.0};
  if (t == "uint" || t == "uint32") return {0, 4294967295.0};
  return {0, 0};
}

PlyHeader parse_ply_header(const std::string& bytes, const fs::path& file) {
  PlyHeader h;
  std::size_t pos = 0, line_no = 0;
  std::string element;
  long long element_count = 0;
  std::size_t element_bytes = 0;
  bool element_fixed = true, seen_vertex = false, ended = false;
  while (pos < bytes.size()) {
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) end = bytes.size();
    std::string_view line(bytes.data() + pos, end - pos);
    pos = std::min(end + 1, bytes.size());
    ++line_no;
    const std::string where = io_detail::at_line(file, line_no);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const auto tok = split_ws(line);
    if (line_no == 1) {
      if (tok.size() != 1 || tok[0] != "ply")
        throw ParseError("not a PLY file (no 'ply' line)", where);
      continue;
    }
    if (tok.empty()) continue;
    const std::string key(tok[0]);
    auto close_element = [&] {
      if (element.empty() || seen_vertex) return;
      if (!element_fixed) h.fixed_before = false;
      h.bytes_before_vertices += static_cast<std::size_t>(element_count) * element_bytes;
    };
    if (key == "format") {
      if (tok.size() != 3) throw ParseError("format line needs 'format TYPE VERSION'", where);
      h.format = std::string(tok[1]);
      if (h.format != "ascii" && h.format != "binary_little_endian" &&
          h.format != "binary_big_endian")
        throw ParseError("unknown PLY format '" + h.format + "'", where);
    } else if (key == "comment" || key == "obj_info") {
    } else if (key == "element") {
      if (tok.size() != 3) throw ParseError("element line needs 'element NAME COUNT'", where);
      if (element == "vertex") seen_vertex = true;
      close_element();
      element = std::string(tok[1]);
      element_count = need_count(tok[2], where, "element count");
      element_bytes = 0;
      element_fixed = true;
      if (element == "vertex") h.vertices = element_count;
    } else if (key == "property") {
      if (element.empty()) throw ParseError("property before any element", where);
      if (tok.size() == 5 && tok[1] == "list") {
        if (!ply_type_size(std::string(tok[2])) || !ply_type_size(std::string(tok[3])))
          throw ParseError("unknown PLY list type in '" + std::string(line) + "'", where);
        element_fixed = false;
        if (element == "vertex")
          throw ParseError("list property in the vertex element is not supported", where);
      } else if (tok.size() == 3) {
        const int s = ply_type_size(std::string(tok[1]));
        if (!s) throw ParseError("unknown PLY property type '" + std::string(tok[1]) + "'", where);
        element_bytes += static_cast<std::size_t>(s);
        if (element == "vertex") {
          const std::string type(tok[1]), name(tok[2]);
          // PCL packs colour channels into 8 bits and silently truncates wider values.
          if ((name == "red" || name == "green" || name == "blue" || name == "alpha") &&
              type != "uchar" && type != "uint8")
            throw ParseError("colour property '" + name + "' has type " + type +
                                 " (only uchar/uint8 colour is supported)",
                             where);
          h.vertex_properties.push_back(name);
          h.vertex_types.push_back(type);
        }
      } else {
        throw ParseError("malformed property line", where);
      }
    } else if (key == "end_header") {
      if (element == "vertex") seen_vertex = true;
      close_element();
      if (element == "vertex") h.vertex_bytes = element_bytes;
      ended = true;
      h.data_offset = pos;
      break;
    } else {
      throw ParseError("unknown PLY header entry '" + key + "'", where);
    }
    if (element == "vertex") h.vertex_bytes = element_bytes;
  }
  const std::string f = file.string();
  if (!ended) throw ParseError("no end_header line", f);
  if (h.format.empty()) throw ParseError("no format line", f);
  if (h.vertices < 0) throw ParseError("no vertex element", f);
  for (const char* c : {"x", "y", "z"})
    if (std::find(h.vertex_properties.begin(), h.vertex_properties.end(), c) ==
        h.vertex_properties.end())
      throw ParseError(std::string("vertex element has no '") + c + "' property", f);
  if (h.format != "ascii" && h.fixed_before) {
    const std::size_t need =
        h.bytes_before_vertices + static_cast<std::size_t>(h.vertices) * h.vertex_bytes;
    const std::size_t have = bytes.size() - h.data_offset;
    if (have < need)
      throw ParseError("truncated binary data: " + std::to_string(h.vertices) + " vertices need " +
                           std::to_string(need) + " bytes, file holds " + std::to_string(have),
                       f);
  }
  if (h.format == "ascii" && h.fixed_before && h.bytes_before_vertices == 0) {
    // Vertex lines come first: check their count and width.
    std::size_t p = h.data_offset, line_no2 = line_no;
    long long rows = 0;
    while (p < bytes.size() && rows < h.vertices) {
      std::size_t end = bytes.find('\n', p);
      if (end == std::string::npos) end = bytes.size();
      std::string_view line(bytes.data() + p, end - p);
      p = end + 1;
      ++line_no2;
      const auto tok = split_ws(line.substr(0, line.find_last_not_of("\r") + 1));
      if (tok.empty()) continue;
      if (tok.size() != h.vertex_properties.size())
        throw ParseError("vertex has " + std::to_string(tok.size()) + " values, header gives " +
                             std::to_string(h.vertex_properties.size()),
                         io_detail::at_line(file, line_no2));
      for (std::size_t k = 0; k < tok.size(); ++k) {
        double d = 0;
        const std::string t(tok[k]);
        if (!parse_double(t, d) && lower(t) != "nan")
          throw ParseError(
              "value '" + t + "' of property '" + h.vertex_properties[k] + "' is not a number",
              io_detail::at_line(file, line_no2));
        const auto [lo, hi] = ply_integer_range(h.vertex_types[k]);
        if (lo < hi && (!(d >= lo && d <= hi) || d != std::floor(d)))
          throw ParseError("value '" + t + "' of property '" + h.vertex_properties[k] +
                               "' is not a " + h.vertex_types[k],
                           io_detail::at_line(file, line_no2));
      }
      ++rows;
    }
    if (rows < h.vertices)
      throw ParseError("truncated ASCII data: header announces " + std::to_string(h.vertices) +
                           " vertices, file has " + std::to_string(rows),
                       f);
  }
  return h;
}

// ---- PCLPointCloud2 -> Scene -----------------------------------------------------------------

double scalar_at(const std::uint8_t* p, std::uint8_t datatype) {
  using F = pcl::PCLPointField;
  switch (datatype) {
    case F::INT8: {
      std::int8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case F::UINT8: {
      std::uint8_t v;
      std::memcpy(&v, p, 1);
      return v;
    }
    case F::INT16: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case F::UINT16: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return v;
    }
    case F::INT32: {
      std::int32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case F::UINT32: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case F::INT64: {
      std::int64_t v;
      std::memcpy(&v, p, 8);
      return static_cast<double>(v);
    }
    case F::UINT64: {
      std::uint64_t v;
      std::memcpy(&v, p, 8);
      return static_cast<double>(v);
    }
    case F::FLOAT32: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case F::FLOAT64: {
      double v;
      std::memcpy(&v, p, 8);
      return v;
    }
    default:
      return std::numeric_limits<double>::quiet_NaN();
  }
}

int datatype_size(std::uint8_t datatype) {
  using F = pcl::PCLPointField;
  switch (datatype) {
    case F::INT8:
    case F::UINT8:
      return 1;
    case F::INT16:
    case F::UINT16:
      return 2;
    case F::INT32:
    case F::UINT32:
    case F::FLOAT32:
      return 4;
    case F::INT64:
    case F::UINT64:
    case F::FLOAT64:
      return 8;
    default:
      return 0;
  }
}

const pcl::PCLPointField* find_field(const pcl::PCLPointCloud2& c, const std::string& name,
                                     const fs::path& file) {
  for (const auto& f : c.fields)
    if (f.name == name) {
      if (f.count != 1)
        throw ParseError(
            "field '" + name + "' has count " + std::to_string(f.count) + " (expected 1)",
            file.string());
      const int s = datatype_size(f.datatype);
      if (s == 0 || f.offset + static_cast<std::size_t>(s) > c.point_step)
        throw ParseError("field '" + name + "' has an unknown type or lies outside the point",
                         file.string());
      return &f;
    }
  return nullptr;
}

Scene scene_from_cloud2(const pcl::PCLPointCloud2& c, const Eigen::Vector4f& origin,
                        const fs::path& file, std::size_t expected_points) {
  const std::string fname = file.string();
  const std::size_t n = static_cast<std::size_t>(c.width) * c.height;
  if (n != expected_points)
    throw ParseError("read " + std::to_string(n) + " points, header announces " +
                         std::to_string(expected_points),
                     fname);
  if (c.data.size() < n * c.point_step)
    throw ParseError("data holds " + std::to_string(c.data.size()) + " bytes for " +
                         std::to_string(n) + " points of " + std::to_string(c.point_step),
                     fname);
  const pcl::PCLPointField* fx = find_field(c, "x", file);
  const pcl::PCLPointField* fy = find_field(c, "y", file);
  const pcl::PCLPointField* fz = find_field(c, "z", file);
  if (!fx || !fy || !fz) throw ParseError("cloud lacks x, y or z", fname);
  for (const auto* f : {fx, fy, fz})
    if (f->datatype != pcl::PCLPointField::FLOAT32 && f->datatype != pcl::PCLPointField::FLOAT64)
      throw ParseError("coordinate field '" + f->name + "' is not float or double", fname);
  Scene s;
  s.sensor_origin = origin.head<3>().cast<double>();
  if (!s.sensor_origin.allFinite()) throw ParseError("sensor origin is not finite", fname);
  const bool organized = c.height > 1;
  if (organized) {
    s.width = static_cast<int>(c.width);
    s.height = static_cast<int>(c.height);
  }
  s.xyz.resize(n);
  const std::uint8_t* base = c.data.data();
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = base + i * c.point_step;
    Eigen::Vector3f& q = s.xyz[i];
    q = {static_cast<float>(scalar_at(p + fx->offset, fx->datatype)),
         static_cast<float>(scalar_at(p + fy->offset, fy->datatype)),
         static_cast<float>(scalar_at(p + fz->offset, fz->datatype))};
    if (!q.allFinite()) {
      if (std::isinf(q.x()) || std::isinf(q.y()) || std::isinf(q.z()))
        throw ParseError("point " + std::to_string(i) + " has an infinite coordinate", fname);
      if (!organized)
        throw ParseError("point " + std::to_string(i) +
                             " has a NaN coordinate (allowed only in organized clouds)",
                         fname);
    }
  }
  // Colour: rgb / rgba packed, or separate red/green/blue.
  const pcl::PCLPointField* frgb = find_field(c, "rgb", file);
  if (!frgb) frgb = find_field(c, "rgba", file);
  if (frgb) {
    if (datatype_size(frgb->datatype) != 4)
      throw ParseError("field '" + frgb->name + "' must be 4 bytes (packed colour)", fname);
    s.rgb.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      std::uint32_t v;
      std::memcpy(&v, base + i * c.point_step + frgb->offset, 4);
      s.rgb[i] = {static_cast<std::uint8_t>((v >> 16) & 0xff),
                  static_cast<std::uint8_t>((v >> 8) & 0xff), static_cast<std::uint8_t>(v & 0xff)};
    }
  } else {
    const auto* fr = find_field(c, "red", file);
    const auto* fg = find_field(c, "green", file);
    const auto* fb = find_field(c, "blue", file);
    if (fr && fg && fb) {
      s.rgb.resize(n);
      for (std::size_t i = 0; i < n; ++i) {
        const std::uint8_t* p = base + i * c.point_step;
        auto ch = [&](const pcl::PCLPointField* f) {
          const double v = scalar_at(p + f->offset, f->datatype);
          if (!std::isfinite(v) || v < 0 || v > 255 || v != std::floor(v))
            throw ParseError("colour field '" + f->name + "' of point " + std::to_string(i) +
                                 " is not an integer in 0..255",
                             fname);
          return static_cast<std::uint8_t>(v);
        };
        s.rgb[i] = {ch(fr), ch(fg), ch(fb)};
      }
    }
  }
  auto int_field = [&](const char* name, std::vector<std::int32_t>& out) {
    const pcl::PCLPointField* f = find_field(c, name, file);
    if (!f) return;
    out.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const double v = scalar_at(base + i * c.point_step + f->offset, f->datatype);
      if (!std::isfinite(v) || v != std::floor(v) || v < std::numeric_limits<std::int32_t>::min() ||
          v > std::numeric_limits<std::int32_t>::max())
        throw ParseError("field '" + std::string(name) + "' of point " + std::to_string(i) +
                             " is not an int32 value",
                         fname);
      out[i] = static_cast<std::int32_t>(v);
    }
  };
  int_field("label", s.label);
  int_field("instance", s.instance);
  int_field("segment", s.segment);
  int_field("view", s.view);
  int_field("u", s.pixel_u);
  int_field("v", s.pixel_v);
  return s;
}

PointCloudFile read_pcd(const fs::path& file) {
  const std::string bytes = read_whole_file(file);
  const PcdHeader h = parse_pcd_header(bytes, file);
  check_pcd_data(bytes, h, file);
  pcl::PCLPointCloud2 cloud;
  Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
  int version = 0, data_type = 0;
  unsigned int data_idx = 0;
  {
    QuietPcl quiet;
    pcl::PCDReader reader;
    std::istringstream stream(bytes);
    if (reader.readHeader(stream, cloud, origin, orientation, version, data_type, data_idx) < 0)
      throw ParseError("PCL rejected the header", file.string());
    if (data_idx != h.data_offset)
      throw ParseError("header parsed differently by PCL (data offset)", file.string());
    int rc = 0;
    if (data_type == 0) {
      stream.clear();
      stream.seekg(static_cast<std::streamoff>(data_idx));
      rc = reader.readBodyASCII(stream, cloud, version);
    } else if (h.points > 0) {
      rc = reader.readBodyBinary(reinterpret_cast<const unsigned char*>(bytes.data()), cloud,
                                 version, data_type == 2, data_idx);
    }
    if (rc < 0) throw ParseError("PCL could not decode the " + h.data + " data", file.string());
  }
  PointCloudFile out;
  out.scene = scene_from_cloud2(cloud, origin, file, static_cast<std::size_t>(h.points));
  for (const auto& f : h.fields)
    if (f != "_") out.fields.push_back(f);
  out.format = "pcd " + h.data;
  return out;
}

PointCloudFile read_ply(const fs::path& file) {
  const std::string bytes = read_whole_file(file);
  const PlyHeader h = parse_ply_header(bytes, file);
  pcl::PCLPointCloud2 cloud;
  Eigen::Vector4f origin = Eigen::Vector4f::Zero();
  Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
  int version = 0;
  {
    QuietPcl quiet;
    pcl::PLYReader reader;
    if (reader.read(file.string(), cloud, origin, orientation, version) < 0)
      throw ParseError("PCL could not read the PLY data (malformed or truncated)", file.string());
  }
  PointCloudFile out;
  out.scene = scene_from_cloud2(cloud, origin, file, static_cast<std::size_t>(h.vertices));
  for (const auto& f : cloud.fields) out.fields.push_back(f.name);
  out.format = "ply " + h.format;
  return out;
}

}  // namespace

PointCloudFile read_point_cloud_file(const fs::path& path) {
  const std::string ext = lower(path.extension().string());
  if (ext == ".pcd") return read_pcd(path);
  if (ext == ".ply") return read_ply(path);
  throw IoError(
      "unknown point cloud extension '" + path.extension().string() + "' (expected .pcd or .ply)",
      path.string());
}

Scene read_point_cloud(const fs::path& path) { return read_point_cloud_file(path).scene; }

std::vector<std::string> pcd_fields_for(const Scene& scene) {
  std::vector<std::string> f{"x", "y", "z"};
  if (scene.has_rgb()) f.emplace_back("rgb");
  if (scene.has_views()) f.emplace_back("view");
  if (!scene.pixel_u.empty()) f.emplace_back("u");
  if (!scene.pixel_v.empty()) f.emplace_back("v");
  if (scene.has_labels()) f.emplace_back("label");
  if (scene.has_instances()) f.emplace_back("instance");
  if (scene.has_segments()) f.emplace_back("segment");
  return f;
}

void write_pcd(const Scene& scene, const fs::path& path, const PcdWriteOptions& options) {
  scene.check_consistent();
  if (scene.empty()) throw InvalidArgument("cannot write an empty cloud", path.string());
  const std::size_t n = scene.size();
  pcl::PCLPointCloud2 c;
  const auto names = pcd_fields_for(scene);
  std::uint32_t offset = 0;
  for (const auto& name : names) {
    pcl::PCLPointField f;
    f.name = name;
    f.offset = offset;
    f.count = 1;
    f.datatype = (name == "x" || name == "y" || name == "z" || name == "rgb")
                     ? pcl::PCLPointField::FLOAT32
                     : pcl::PCLPointField::INT32;
    offset += 4;
    c.fields.push_back(f);
  }
  c.point_step = offset;
  if (scene.organized()) {
    c.width = static_cast<std::uint32_t>(scene.width);
    c.height = static_cast<std::uint32_t>(scene.height);
  } else {
    c.width = static_cast<std::uint32_t>(n);
    c.height = 1;
  }
  c.row_step = c.point_step * c.width;
  c.is_dense = scene.valid_points() == n;
  c.data.resize(n * c.point_step);
  for (std::size_t i = 0; i < n; ++i) {
    std::uint8_t* p = c.data.data() + i * c.point_step;
    auto put = [&](const void* v) {
      std::memcpy(p, v, 4);
      p += 4;
    };
    put(&scene.xyz[i].x());
    put(&scene.xyz[i].y());
    put(&scene.xyz[i].z());
    if (scene.has_rgb()) {
      const std::uint32_t v = (std::uint32_t{scene.rgb[i][0]} << 16) |
                              (std::uint32_t{scene.rgb[i][1]} << 8) | scene.rgb[i][2];
      put(&v);
    }
    for (const auto* a : {&scene.view, &scene.pixel_u, &scene.pixel_v, &scene.label,
                          &scene.instance, &scene.segment})
      if (!a->empty()) put(&(*a)[i]);
  }
  const Eigen::Vector4f origin(static_cast<float>(scene.sensor_origin.x()),
                               static_cast<float>(scene.sensor_origin.y()),
                               static_cast<float>(scene.sensor_origin.z()), 0.0f);
  const Eigen::Quaternionf orientation = Eigen::Quaternionf::Identity();
  const fs::path tmp = path.string() + ".tmp." + std::to_string(::getpid());
  int rc = 0;
  {
    QuietPcl quiet;
    pcl::PCDWriter writer;
    switch (options.encoding) {
      case PcdEncoding::kAscii:
        rc = writer.writeASCII(tmp.string(), c, origin, orientation, 9);
        break;
      case PcdEncoding::kBinary:
        rc = writer.writeBinary(tmp.string(), c, origin, orientation);
        break;
      case PcdEncoding::kBinaryCompressed:
        rc = writer.writeBinaryCompressed(tmp.string(), c, origin, orientation);
        break;
    }
  }
  std::error_code ec;
  if (rc < 0) {
    fs::remove(tmp, ec);
    throw IoError("PCL could not write the PCD file", path.string());
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw IoError("cannot rename temporary file into place", path.string());
  }
}

}  // namespace scenelab
