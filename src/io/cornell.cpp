// Readers for the Cornell segment-level data: SVM-struct scene files (datas_<n>.txt), the raw
// node feature table (nodefeats.tsv), label/object maps and folds, assembled into a
// SegmentDataset. Every fault is a ParseError or IoError naming file and line.
#include "scenelab/io/cornell.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <unordered_map>

#include "file_util.hpp"
#include "scenelab/core/error.hpp"

namespace scenelab {

namespace fs = std::filesystem;
using io_detail::at_line;
using io_detail::parse_double;
using io_detail::parse_int;
using io_detail::read_whole_file;
using io_detail::split_lines;
using io_detail::split_ws;

const std::vector<std::string>& cornell_node_feature_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (int i = 0; i < 6; ++i) n.push_back("H_hist" + std::to_string(i));
    for (int i = 0; i < 2; ++i) n.push_back("S_hist" + std::to_string(i));
    for (int i = 0; i < 2; ++i) n.push_back("V_hist" + std::to_string(i));
    for (const char* s : {"HAvg", "SAvg", "VAvg", "horizontalExtent", "zExtent", "centroid_z",
                          "normal_z", "linearness", "planarness", "scatter"})
      n.emplace_back(s);
    for (int i = 0; i < 31; ++i) n.push_back("HOG" + std::to_string(i));
    n.emplace_back("distance_from_wall");
    return n;
  }();
  return names;
}

const std::vector<std::string>& cornell_edge_feature_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (int i = 0; i < kCornellRawEdgeFeatures; ++i) n.push_back("edge_" + std::to_string(i));
    return n;
  }();
  return names;
}

namespace {

struct NumberedLine {
  std::size_t number;  // 1-based
  std::string_view text;
};

std::vector<NumberedLine> nonblank_lines(std::string_view text) {
  std::vector<NumberedLine> out;
  auto lines = split_lines(text);
  for (std::size_t i = 0; i < lines.size(); ++i)
    if (lines[i].find_first_not_of(" \t") != std::string_view::npos)
      out.push_back({i + 1, lines[i]});
  return out;
}

int need_int(std::string_view token, const fs::path& file, std::size_t line, const char* what) {
  int v = 0;
  if (!parse_int(token, v))
    throw ParseError(std::string(what) + " '" + std::string(token) + "' is not an integer",
                     at_line(file, line));
  return v;
}

// Parses the sparse `idx:val` tokens [first, end) into row `row` of `m` (binned 0/1 values).
void parse_binned_row(const std::vector<std::string_view>& tokens, std::size_t first,
                      Eigen::MatrixXd& m, int row, const fs::path& file, std::size_t line) {
  const int cols = static_cast<int>(m.cols());
  int last = 0;
  for (std::size_t t = first; t < tokens.size(); ++t) {
    const std::string_view tok = tokens[t];
    const std::size_t colon = tok.find(':');
    int idx = 0;
    double val = 0;
    if (colon == std::string_view::npos || !parse_int(tok.substr(0, colon), idx) ||
        !parse_double(tok.substr(colon + 1), val))
      throw ParseError("malformed feature token '" + std::string(tok) + "' (expected index:value)",
                       at_line(file, line));
    if (idx < 1 || idx > cols)
      throw ParseError(
          "feature index " + std::to_string(idx) + " out of range 1.." + std::to_string(cols),
          at_line(file, line));
    if (idx <= last)
      throw ParseError("feature index " + std::to_string(idx) + " not increasing (after " +
                           std::to_string(last) + ")",
                       at_line(file, line));
    if (!std::isfinite(val))
      throw ParseError("feature " + std::to_string(idx) + " is not finite", at_line(file, line));
    if (val != 0.0 && val != 1.0)
      throw ParseError("binned feature " + std::to_string(idx) + " has value " +
                           std::string(tok.substr(colon + 1)) + " (expected 0 or 1)",
                       at_line(file, line));
    m(row, idx - 1) = val;
    last = idx;
  }
  const int bins = kCornellBinsPerFeature;
  for (int f = 0; f < cols / bins; ++f)
    for (int b = 1; b < bins; ++b)
      if (m(row, f * bins + b) < m(row, f * bins + b - 1))
        throw ParseError("binned feature " + std::to_string(f) + " is not cumulative (column " +
                             std::to_string(f * bins + b + 1) + " is below column " +
                             std::to_string(f * bins + b) + ")",
                         at_line(file, line));
}

struct ParsedScene {
  SegmentScene scene;
  int assoc = 0;
};

ParsedScene parse_scene_file(const fs::path& file, const LabelSet& labels) {
  const std::string text = read_whole_file(file);
  const auto lines = nonblank_lines(text);
  if (lines.empty()) throw ParseError("no header line", file.string());
  const auto head = split_ws(lines[0].text);
  if (head.size() != 4)
    throw ParseError("header must be 'N E K A', got " + std::to_string(head.size()) + " fields",
                     at_line(file, lines[0].number));
  const int n = need_int(head[0], file, lines[0].number, "node count");
  const int e = need_int(head[1], file, lines[0].number, "edge count");
  const int k = need_int(head[2], file, lines[0].number, "class count");
  const int a = need_int(head[3], file, lines[0].number, "associative feature count");
  if (n < 0 || e < 0) throw ParseError("negative node or edge count", at_line(file, 1));
  if (k != labels.size())
    throw ParseError("header gives " + std::to_string(k) + " classes but the " + labels.kind +
                         " label set has " + std::to_string(labels.size()),
                     at_line(file, lines[0].number));
  if (a < 0 || a > kCornellBinnedEdgeColumns)
    throw ParseError("associative feature count " + std::to_string(a) + " out of range 0.." +
                         std::to_string(kCornellBinnedEdgeColumns),
                     at_line(file, lines[0].number));
  const std::size_t expected = 1 + static_cast<std::size_t>(n) + static_cast<std::size_t>(e);
  if (lines.size() < expected)
    throw ParseError("truncated: header announces " + std::to_string(n) + " nodes and " +
                         std::to_string(e) + " edges, but the file has only " +
                         std::to_string(lines.size() - 1) + " data lines",
                     file.string());
  if (lines.size() > expected)
    throw ParseError("header announces " + std::to_string(n) + " nodes and " + std::to_string(e) +
                         " edges, but the file has more data lines (first extra line " +
                         std::to_string(lines[expected].number) + ")",
                     file.string());

  ParsedScene out;
  SegmentScene& s = out.scene;
  out.assoc = a;
  s.name = file.stem().string();
  s.node_features = Eigen::MatrixXd::Zero(n, kCornellBinnedNodeColumns);
  s.edge_features = Eigen::MatrixXd::Zero(e, kCornellBinnedEdgeColumns);
  s.segment_ids.reserve(n);
  s.labels.reserve(n);
  std::unordered_map<int, int> node_of_segment;
  auto need_class = [&](std::string_view tok, std::size_t line) {
    const int c = need_int(tok, file, line, "class");
    if (c < 1 || c > k)
      throw ParseError(
          "unknown class " + std::to_string(c) + " (expected 1.." + std::to_string(k) + ")",
          at_line(file, line));
    return c - 1;
  };
  for (int i = 0; i < n; ++i) {
    const auto& ln = lines[1 + i];
    const auto tok = split_ws(ln.text);
    if (tok.size() < 2)
      throw ParseError("node line needs 'class segment_id features...'", at_line(file, ln.number));
    const int cls = need_class(tok[0], ln.number);
    const int seg = need_int(tok[1], file, ln.number, "segment id");
    if (!node_of_segment.emplace(seg, i).second)
      throw ParseError("duplicate segment id " + std::to_string(seg), at_line(file, ln.number));
    s.segment_ids.push_back(seg);
    s.labels.push_back(cls);
    parse_binned_row(tok, 2, s.node_features, i, file, ln.number);
  }
  s.edges.reserve(e);
  std::set<std::pair<int, int>> seen;
  for (int j = 0; j < e; ++j) {
    const auto& ln = lines[1 + n + j];
    const auto tok = split_ws(ln.text);
    if (tok.size() < 4)
      throw ParseError("edge line needs 'class_i class_j segment_i segment_j features...'",
                       at_line(file, ln.number));
    const int ci = need_class(tok[0], ln.number);
    const int cj = need_class(tok[1], ln.number);
    int ends[2];
    for (int t = 0; t < 2; ++t) {
      const int seg = need_int(tok[2 + t], file, ln.number, "segment id");
      auto it = node_of_segment.find(seg);
      if (it == node_of_segment.end())
        throw ParseError("edge names unknown segment " + std::to_string(seg),
                         at_line(file, ln.number));
      ends[t] = it->second;
    }
    if (ends[0] == ends[1])
      throw ParseError("edge joins segment " + std::string(tok[2]) + " to itself",
                       at_line(file, ln.number));
    if (s.labels[ends[0]] != ci || s.labels[ends[1]] != cj)
      throw ParseError("edge classes " + std::string(tok[0]) + " " + std::string(tok[1]) +
                           " disagree with the node lines of its segments",
                       at_line(file, ln.number));
    if (!seen.emplace(ends[0], ends[1]).second)
      throw ParseError("duplicate edge " + std::string(tok[2]) + " -> " + std::string(tok[3]),
                       at_line(file, ln.number));
    s.edges.push_back({ends[0], ends[1]});
    parse_binned_row(tok, 4, s.edge_features, j, file, ln.number);
  }
  return out;
}

// The dropped-"0" rule of CornellNodeTable::names.
std::vector<std::string> clean_feature_names(const std::vector<std::string>& raw) {
  auto stem = [](const std::string& s) {
    std::size_t end = s.size();
    while (end > 0 && std::isdigit(static_cast<unsigned char>(s[end - 1]))) --end;
    return s.substr(0, end);
  };
  std::map<std::string, int> family;
  for (const auto& name : raw) ++family[stem(name)];
  std::vector<std::string> out;
  for (const auto& name : raw) {
    const std::string st = stem(name);
    if (family[st] == 1 && name.size() == st.size() + 1 && name.back() == '0')
      out.push_back(st);
    else
      out.push_back(name);
  }
  return out;
}

struct LabelMaps {
  LabelSet set;
  std::map<int, int> class_of_raw;  // raw id -> 0-based class
  int raw_label_count = 0;          // 0 when raw_label_names.txt is not available
};

std::vector<std::vector<int>> read_int_rows(const fs::path& file) {
  const std::string text = read_whole_file(file);
  std::vector<std::vector<int>> rows;
  for (const auto& ln : nonblank_lines(text)) {
    std::vector<int> row;
    for (auto tok : split_ws(ln.text)) row.push_back(need_int(tok, file, ln.number, "value"));
    rows.push_back(row);
  }
  return rows;
}

LabelMaps read_label_maps(const fs::path& folder) {
  const fs::path objectmap = folder / "objectmap.txt";
  const fs::path labelmap = folder / "labelmap.txt";
  auto objects = read_int_rows(objectmap);
  for (auto& o : objects)
    for (int& c : o) --c;
  LabelMaps maps;
  bool found = false;
  for (const LabelSet& candidate : {LabelSet::office(), LabelSet::home()})
    if (candidate.objects == objects) {
      maps.set = candidate;
      found = true;
    }
  if (!found)
    throw ParseError("object groups match neither the office nor the home label set",
                     objectmap.string());
  const auto rows = read_int_rows(labelmap);
  std::set<int> classes;
  std::size_t line = 0;
  for (const auto& r : rows) {
    ++line;
    if (r.size() != 2) throw ParseError("expected 'raw_id class_index'", labelmap.string());
    if (r[0] < 1) throw ParseError("raw label id must be >= 1", labelmap.string());
    if (r[1] < 1 || r[1] > maps.set.size())
      throw ParseError("class index " + std::to_string(r[1]) + " out of range 1.." +
                           std::to_string(maps.set.size()),
                       labelmap.string());
    if (!maps.class_of_raw.emplace(r[0], r[1] - 1).second)
      throw ParseError("raw label " + std::to_string(r[0]) + " listed twice", labelmap.string());
    classes.insert(r[1]);
  }
  if (static_cast<int>(classes.size()) != maps.set.size())
    throw ParseError("maps raw labels to " + std::to_string(classes.size()) + " of the " +
                         std::to_string(maps.set.size()) + " classes",
                     labelmap.string());
  std::error_code ec;
  fs::path canonical = fs::weakly_canonical(folder, ec);
  if (canonical.filename().empty()) canonical = canonical.parent_path();  // "home/" -> "home"
  const fs::path names_file = canonical.parent_path() / "raw_label_names.txt";
  if (!ec && fs::is_regular_file(names_file, ec)) {
    std::vector<std::string> raw_names;
    const std::string text = read_whole_file(names_file);
    for (auto ln : split_lines(text)) {
      std::string name(ln);
      while (!name.empty() && (name.back() == ' ' || name.back() == '\t')) name.pop_back();
      raw_names.push_back(name);
    }
    maps.raw_label_count = static_cast<int>(raw_names.size());
    for (int c = 0; c < maps.set.size(); ++c) {
      bool named = false;
      for (const auto& [raw, cls] : maps.class_of_raw) {
        if (raw > maps.raw_label_count)
          throw ParseError("raw label " + std::to_string(raw) + " is not in " +
                               names_file.string() + " (" + std::to_string(maps.raw_label_count) +
                               " names)",
                           labelmap.string());
        if (cls == c && raw_names[raw - 1] == maps.set.names[c]) named = true;
      }
      if (!named)
        throw ParseError("class " + std::to_string(c + 1) + " (" + maps.set.names[c] + " in the " +
                             maps.set.kind + " set) has no raw label of that name",
                         labelmap.string());
    }
  }
  return maps;
}

void check_table_labels(const CornellNodeTable& table, const LabelMaps& maps, const fs::path& tsv) {
  if (maps.raw_label_count == 0) return;
  for (std::size_t r = 0; r < table.raw_label.size(); ++r)
    if (table.raw_label[r] > maps.raw_label_count)
      throw ParseError("unknown raw label " + std::to_string(table.raw_label[r]) + " (" +
                           std::to_string(maps.raw_label_count) + " raw label names)",
                       tsv.string() + " row " + std::to_string(r + 1));
}

void check_table_names(const CornellNodeTable& table, const fs::path& tsv) {
  if (table.names != cornell_node_feature_names())
    throw ParseError("feature columns differ from the 52 Cornell node features in their order",
                     tsv.string());
}

int label_of_raw(const LabelMaps& maps, int raw) {
  auto it = maps.class_of_raw.find(raw);
  return it == maps.class_of_raw.end() ? -1 : it->second;
}

std::vector<int> read_fold_file(const fs::path& file, const std::map<std::string, int>& index) {
  const std::string text = read_whole_file(file);
  std::vector<int> out;
  std::set<int> seen;
  for (const auto& ln : nonblank_lines(text)) {
    const auto tok = split_ws(ln.text);
    if (tok.size() != 1) throw ParseError("expected one scene file name", at_line(file, ln.number));
    auto it = index.find(std::string(tok[0]));
    if (it == index.end())
      throw ParseError("unknown scene '" + std::string(tok[0]) + "'", at_line(file, ln.number));
    if (!seen.insert(it->second).second)
      throw ParseError("scene '" + std::string(tok[0]) + "' listed twice",
                       at_line(file, ln.number));
    out.push_back(it->second);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<Fold> read_folds(const fs::path& folder, const std::map<std::string, int>& index,
                             int num_scenes) {
  std::vector<Fold> folds;
  std::vector<int> test_count(num_scenes, 0);
  for (int k = 1;; ++k) {
    const fs::path train = folder / ("fold" + std::to_string(k) + ".train");
    const fs::path test = folder / ("fold" + std::to_string(k) + ".test");
    std::error_code ec;
    const bool has_train = fs::exists(train, ec), has_test = fs::exists(test, ec);
    if (!has_train && !has_test) break;
    if (!has_train) throw IoError("fold has a test file but no train file", train.string());
    if (!has_test) throw IoError("fold has a train file but no test file", test.string());
    Fold f{read_fold_file(train, index), read_fold_file(test, index)};
    std::vector<int> both;
    std::set_intersection(f.train.begin(), f.train.end(), f.test.begin(), f.test.end(),
                          std::back_inserter(both));
    if (!both.empty())
      throw ParseError("scene index " + std::to_string(both.front()) + " is in both train and test",
                       test.string());
    if (static_cast<int>(f.train.size() + f.test.size()) != num_scenes)
      throw ParseError("train and test together hold " +
                           std::to_string(f.train.size() + f.test.size()) + " of " +
                           std::to_string(num_scenes) + " scenes",
                       test.string());
    for (int s : f.test) ++test_count[s];
    folds.push_back(std::move(f));
  }
  if (!folds.empty())
    for (const auto& [name, s] : index)
      if (test_count[s] != 1)
        throw ParseError("scene " + name + " is in " + std::to_string(test_count[s]) +
                             " test folds (expected exactly one)",
                         folder.string());
  return folds;
}

// True when `name` is "datas_<n>.txt" (n decimal); sets n. (No std::regex: GCC 12 warns inside
// it under the sanitizers.)
bool parse_datas_name(const std::string& name, int& n) {
  const std::string_view prefix = "datas_", suffix = ".txt";
  if (name.size() <= prefix.size() + suffix.size() || name.rfind(prefix, 0) != 0 ||
      name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
    return false;
  const std::string_view digits =
      std::string_view(name).substr(prefix.size(), name.size() - prefix.size() - suffix.size());
  for (char c : digits)
    if (c < '0' || c > '9') return false;
  return parse_int(digits, n);
}

}  // namespace

bool is_cornell_folder(const fs::path& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec) || !fs::is_regular_file(folder / "labelmap.txt", ec))
    return false;
  if (fs::is_regular_file(folder / "nodefeats.tsv", ec)) return true;
  if (!fs::is_directory(folder / "scenes", ec)) return false;
  int n = 0;
  for (const auto& entry : fs::directory_iterator(folder / "scenes", ec))
    if (parse_datas_name(entry.path().filename().string(), n)) return true;
  return false;
}

SegmentScene read_cornell_scene(const fs::path& datas_file, const LabelSet& labels) {
  return parse_scene_file(datas_file, labels).scene;
}

CornellNodeTable read_cornell_nodefeats(const fs::path& tsv) {
  const std::string text = read_whole_file(tsv);
  const auto lines = split_lines(text);
  std::vector<std::string> header;
  std::size_t i = 0;
  bool data = false;
  for (; i < lines.size(); ++i) {
    std::string_view ln = lines[i];
    if (ln.find_first_not_of(" \t") == std::string_view::npos) continue;
    if (ln.front() == '#') {
      std::string name(ln.substr(1));
      while (!name.empty() && (name.back() == ' ' || name.back() == '\t')) name.pop_back();
      header.push_back(name);
    } else if (ln.substr(0, 5) == "@DATA") {
      data = true;
      ++i;
      break;
    } else {
      throw ParseError("expected '#name' or '@DATA' before the data", at_line(tsv, i + 1));
    }
  }
  if (!data) throw ParseError("no @DATA line", tsv.string());
  if (header.size() < 4)
    throw ParseError("need at least 4 '#name' columns (scene, segment, label, features), got " +
                         std::to_string(header.size()),
                     tsv.string());
  const std::size_t cols = header.size();
  const int f = static_cast<int>(cols - 3);
  CornellNodeTable table;
  table.names = clean_feature_names({header.begin() + 3, header.end()});
  std::vector<std::vector<double>> rows;
  std::set<std::pair<int, int>> seen;
  for (; i < lines.size(); ++i) {
    std::string_view ln = lines[i];
    if (ln.find_first_not_of(" \t") == std::string_view::npos) continue;
    const auto tok = split_ws(ln);
    if (tok.size() != cols)
      throw ParseError("row has " + std::to_string(tok.size()) + " columns, header names " +
                           std::to_string(cols),
                       at_line(tsv, i + 1));
    const int scene = need_int(tok[0], tsv, i + 1, "scene number");
    const int segment = need_int(tok[1], tsv, i + 1, "segment id");
    const int raw = need_int(tok[2], tsv, i + 1, "raw label");
    if (raw < 1)
      throw ParseError("unknown raw label " + std::to_string(raw) + " (raw labels start at 1)",
                       at_line(tsv, i + 1));
    if (!seen.emplace(scene, segment).second)
      throw ParseError("duplicate row for scene " + std::to_string(scene) + " segment " +
                           std::to_string(segment),
                       at_line(tsv, i + 1));
    std::vector<double> row(f);
    for (int c = 0; c < f; ++c) {
      if (!parse_double(tok[3 + c], row[c]))
        throw ParseError(
            "feature " + table.names[c] + " = '" + std::string(tok[3 + c]) + "' is not a number",
            at_line(tsv, i + 1));
      if (!std::isfinite(row[c]))
        throw ParseError("feature " + table.names[c] + " is not finite", at_line(tsv, i + 1));
    }
    table.scene.push_back(scene);
    table.segment.push_back(segment);
    table.raw_label.push_back(raw);
    rows.push_back(std::move(row));
  }
  if (rows.empty()) throw ParseError("no data rows after @DATA", tsv.string());
  table.features.resize(static_cast<Eigen::Index>(rows.size()), f);
  for (std::size_t r = 0; r < rows.size(); ++r)
    for (int c = 0; c < f; ++c) table.features(static_cast<Eigen::Index>(r), c) = rows[r][c];
  return table;
}

SegmentDataset read_cornell(const fs::path& folder_in) {
  const fs::path folder = folder_in.lexically_normal();
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) throw IoError("not a folder", folder.string());
  if (!is_cornell_folder(folder))
    throw IoError("not a Cornell folder (needs labelmap.txt and nodefeats.tsv or scenes/)",
                  folder.string());
  const LabelMaps maps = read_label_maps(folder);
  SegmentDataset ds;
  ds.source = folder.string();
  ds.label_set = maps.set;
  ds.node_feature_names = cornell_node_feature_names();
  ds.bins_per_feature = kCornellBinsPerFeature;
  const fs::path tsv = folder / "nodefeats.tsv";
  const bool has_table = fs::is_regular_file(tsv, ec);

  if (fs::is_directory(folder / "scenes", ec)) {
    std::vector<std::pair<int, fs::path>> files;
    for (const auto& entry : fs::directory_iterator(folder / "scenes", ec)) {
      int n = 0;
      if (parse_datas_name(entry.path().filename().string(), n))
        files.emplace_back(n, entry.path());
    }
    if (ec) throw IoError("cannot list the folder: " + ec.message(), (folder / "scenes").string());
    std::sort(files.begin(), files.end());
    std::map<std::string, int> index;
    std::optional<int> assoc;
    for (const auto& [n, path] : files) {
      ParsedScene p = parse_scene_file(path, maps.set);
      if (assoc && *assoc != p.assoc)
        throw ParseError("associative feature count " + std::to_string(p.assoc) +
                             " differs from the other scene files (" + std::to_string(*assoc) + ")",
                         path.string());
      assoc = p.assoc;
      index[path.filename().string()] = static_cast<int>(ds.scenes.size());
      ds.scenes.push_back(std::move(p.scene));
    }
    ds.node_binned = ds.edge_binned = true;
    ds.num_assoc_edge_features = assoc.value_or(0);
    ds.edge_feature_names = cornell_edge_feature_names();
    if (has_table) {
      const CornellNodeTable table = read_cornell_nodefeats(tsv);
      check_table_names(table, tsv);
      check_table_labels(table, maps, tsv);
      std::map<std::pair<int, int>, int> row_of;
      for (std::size_t r = 0; r < table.scene.size(); ++r)
        row_of[{table.scene[r], table.segment[r]}] = static_cast<int>(r);
      bool all_found = true;
      for (std::size_t s = 0; s < files.size() && all_found; ++s)
        for (int seg : ds.scenes[s].segment_ids)
          if (!row_of.count({files[s].first, seg})) all_found = false;
      if (all_found) {
        for (std::size_t s = 0; s < files.size(); ++s) {
          SegmentScene& sc = ds.scenes[s];
          sc.raw_node_features.resize(sc.num_nodes(), table.features.cols());
          for (int i = 0; i < sc.num_nodes(); ++i) {
            const int r = row_of.at({files[s].first, sc.segment_ids[i]});
            if (label_of_raw(maps, table.raw_label[r]) != sc.labels[i])
              throw ParseError("raw label " + std::to_string(table.raw_label[r]) + " of scene " +
                                   std::to_string(files[s].first) + " segment " +
                                   std::to_string(sc.segment_ids[i]) + " disagrees with class " +
                                   std::to_string(sc.labels[i] + 1) + " in " +
                                   files[s].second.string(),
                               tsv.string());
            sc.raw_node_features.row(i) = table.features.row(r);
          }
        }
      }
    }
    ds.folds = read_folds(folder, index, static_cast<int>(ds.scenes.size()));
    return ds;
  }

  // Office layout: the raw node table only.
  const CornellNodeTable table = read_cornell_nodefeats(tsv);
  check_table_names(table, tsv);
  check_table_labels(table, maps, tsv);
  std::map<int, std::vector<int>> rows_of_scene;
  for (std::size_t r = 0; r < table.scene.size(); ++r)
    rows_of_scene[table.scene[r]].push_back(static_cast<int>(r));
  for (const auto& [n, rows] : rows_of_scene) {
    SegmentScene sc;
    sc.name = "scene " + std::to_string(n);
    sc.node_features.resize(static_cast<Eigen::Index>(rows.size()), table.features.cols());
    for (std::size_t i = 0; i < rows.size(); ++i) {
      sc.segment_ids.push_back(table.segment[rows[i]]);
      sc.labels.push_back(label_of_raw(maps, table.raw_label[rows[i]]));
      sc.node_features.row(static_cast<Eigen::Index>(i)) = table.features.row(rows[i]);
    }
    sc.edge_features.resize(0, 0);
    ds.scenes.push_back(std::move(sc));
  }
  const int n = static_cast<int>(ds.scenes.size());
  constexpr int kFolds = 4;
  if (n >= kFolds) {
    for (int g = 0; g < kFolds; ++g) {
      Fold f;
      const int lo = g * n / kFolds, hi = (g + 1) * n / kFolds;
      for (int s = 0; s < n; ++s) (s >= lo && s < hi ? f.test : f.train).push_back(s);
      ds.folds.push_back(std::move(f));
    }
  }
  return ds;
}

}  // namespace scenelab
