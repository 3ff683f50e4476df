// Inline definitions for model_file.hpp. Layout, one item per line:
//   scenelab-model <version> / variant / label_space / bias / edge_scale / label_set <kind> <K>
//   <names> / objects <n> then one line each / node_features / node_given_binned / bins /
//   node_binning <F> <bins> then F lines / edges <num_edge_columns> <num_assoc_edge_columns> /
//   weights <D> then D lines / checksum <fnv1a-64 of everything before this line>
#pragma once

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <system_error>

#include "scenelab/core/error.hpp"

namespace scenelab {
namespace detail {

inline std::uint64_t fnv1a64(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

inline void write_double(std::ostream& out, double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  out << buf;
}

}  // namespace detail

inline std::string model_to_text(const Model& model) {
  std::ostringstream out;
  out << "scenelab-model " << kModelFileVersion << "\n";
  out << "variant " << to_string(model.variant) << "\n";
  out << "label_space " << (model.label_space == LabelSpace::classes ? "classes" : "attributes")
      << "\n";
  out << "bias " << (model.bias ? 1 : 0) << "\n";
  out << "edge_scale ";
  detail::write_double(out, model.edge_scale);
  out << "\n";
  const LabelSet& ls = model.label_set;
  out << "label_set " << (ls.kind.empty() ? "-" : ls.kind) << " " << ls.size() << "\n";
  for (const auto& n : ls.names) out << n << "\n";
  out << "objects " << ls.objects.size() << "\n";
  for (const auto& o : ls.objects) {
    out << o.size();
    for (int k : o) out << " " << k;
    out << "\n";
  }
  out << "attributes " << ls.attribute_names.size() << "\n";
  for (std::size_t a = 0; a < ls.attribute_names.size(); ++a) out << ls.attribute_names[a] << "\n";
  for (std::size_t k = 0; k < ls.class_attributes.size(); ++k) {
    out << ls.class_attributes[k].size();
    for (int a : ls.class_attributes[k]) out << " " << a;
    out << "\n";
  }
  const FeatureSpec& fs = model.features;
  if (!fs.node_real_features.empty())
    throw ModelError("real-valued node inputs (stacked scores) cannot be saved in a model file");
  out << "node_features " << fs.node_features.size();
  for (int f : fs.node_features) out << " " << f;
  out << "\n";
  out << "node_given_binned " << (fs.node_given_binned ? 1 : 0) << " " << fs.bins_per_feature << " "
      << fs.num_raw_node_features << "\n";
  out << "node_binning " << fs.node_binning.num_raw_features() << " "
      << fs.node_binning.bins_per_feature << "\n";
  for (const auto& th : fs.node_binning.thresholds) {
    for (std::size_t b = 0; b < th.size(); ++b) {
      if (b) out << " ";
      detail::write_double(out, th[b]);
    }
    out << "\n";
  }
  out << "edges " << fs.num_edge_columns << " " << fs.num_assoc_edge_columns << "\n";
  out << "weights " << model.w.size() << "\n";
  for (Eigen::Index t = 0; t < model.w.size(); ++t) {
    detail::write_double(out, model.w[t]);
    out << "\n";
  }
  std::string body = out.str();
  std::ostringstream sum;
  sum << "checksum " << std::hex << std::setw(16) << std::setfill('0') << detail::fnv1a64(body)
      << "\n";
  return body + sum.str();
}

inline Model model_from_text(const std::string& text, const std::string& where) {
  const auto pos = text.rfind("checksum ");
  if (pos == std::string::npos || (pos > 0 && text[pos - 1] != '\n'))
    throw ModelError("no checksum line (truncated file?)", where);
  {
    std::istringstream sum(text.substr(pos + 9));
    std::string hex;
    sum >> hex;
    std::ostringstream want;
    want << std::hex << std::setw(16) << std::setfill('0') << detail::fnv1a64(text.substr(0, pos));
    if (hex != want.str()) throw ModelError("checksum mismatch (file corrupted or edited)", where);
  }
  std::istringstream in(text.substr(0, pos));
  int line_no = 0;
  std::string line;
  auto next = [&](const std::string& key) {
    if (!std::getline(in, line))
      throw ModelError("unexpected end of file, expected '" + key + "'", where);
    ++line_no;
    std::istringstream ls(line);
    if (!key.empty()) {
      std::string got;
      ls >> got;
      if (got != key)
        throw ModelError("expected '" + key + "', found '" + got + "'",
                         where + ":" + std::to_string(line_no));
    }
    return ls;
  };
  auto fail = [&](const std::string& what) {
    throw ModelError(what, where + ":" + std::to_string(line_no));
  };
  Model model;
  int version = 0;
  if (!(next("scenelab-model") >> version)) fail("bad version line");
  if (version != kModelFileVersion)
    fail("model file version " + std::to_string(version) + ", this scenelab reads version " +
         std::to_string(kModelFileVersion));
  std::string s;
  if (!(next("variant") >> s)) fail("bad variant");
  try {
    model.variant = parse_variant(s);
  } catch (const InvalidArgument& e) {
    fail(e.what());
  }
  if (!(next("label_space") >> s) || (s != "classes" && s != "attributes")) fail("bad label_space");
  model.label_space = s == "classes" ? LabelSpace::classes : LabelSpace::attributes;
  int flag = 0;
  if (!(next("bias") >> flag)) fail("bad bias");
  model.bias = flag != 0;
  if (!(next("edge_scale") >> model.edge_scale)) fail("bad edge_scale");
  int K = 0;
  {
    auto ls = next("label_set");
    if (!(ls >> model.label_set.kind >> K) || K < 1 || K > 10000) fail("bad label_set");
  }
  if (model.label_set.kind == "-") model.label_set.kind.clear();
  for (int k = 0; k < K; ++k) {
    std::string name;
    if (!(next("") >> name)) fail("missing class name");
    model.label_set.names.push_back(name);
  }
  auto read_list = [&](int limit) {
    auto ls = next("");
    int n = 0;
    if (!(ls >> n) || n < 0 || n > limit) fail("bad list");
    std::vector<int> v(static_cast<std::size_t>(n));
    for (int& x : v)
      if (!(ls >> x) || x < 0 || x >= limit) fail("bad list entry");
    return v;
  };
  int n = 0;
  if (!(next("objects") >> n) || n < 0 || n > K) fail("bad objects");
  for (int o = 0; o < n; ++o) model.label_set.objects.push_back(read_list(K));
  if (!(next("attributes") >> n) || n < 0 || n > 1000) fail("bad attributes");
  for (int a = 0; a < n; ++a) {
    std::string name;
    if (!(next("") >> name)) fail("missing attribute name");
    model.label_set.attribute_names.push_back(name);
  }
  for (int k = 0; k < K; ++k) model.label_set.class_attributes.push_back(read_list(n));
  FeatureSpec& fs = model.features;
  {
    auto ls = next("node_features");
    if (!(ls >> n) || n < 0 || n > 100000) fail("bad node_features");
    fs.node_features.resize(static_cast<std::size_t>(n));
    for (int& f : fs.node_features)
      if (!(ls >> f) || f < 0) fail("bad node feature index");
  }
  {
    auto ls = next("node_given_binned");
    if (!(ls >> flag >> fs.bins_per_feature >> fs.num_raw_node_features) ||
        fs.bins_per_feature < 1 || fs.num_raw_node_features < 0)
      fail("bad node_given_binned");
    fs.node_given_binned = flag != 0;
  }
  for (int f : fs.node_features)
    if (f >= fs.num_raw_node_features) fail("node feature index out of range");
  int nb = 0, bins = 0;
  if (!(next("node_binning") >> nb >> bins) || nb < 0 || bins < 1) fail("bad node_binning");
  fs.node_binning.bins_per_feature = bins;
  for (int f = 0; f < nb; ++f) {
    auto ls = next("");
    std::vector<double> th(static_cast<std::size_t>(bins));
    for (double& t : th)
      if (!(ls >> t)) fail("bad threshold");
    fs.node_binning.thresholds.push_back(th);
  }
  {
    auto ls = next("edges");
    if (!(ls >> fs.num_edge_columns >> fs.num_assoc_edge_columns)) fail("bad edges");
  }
  long D = 0;
  if (!(next("weights") >> D) || D < 0) fail("bad weights count");
  Model layout;
  try {
    layout = make_model(model.variant, model.label_space, model.label_set, fs, model.bias,
                        model.edge_scale);
  } catch (const InvalidArgument& e) {
    fail(e.what());
  }
  if (layout.num_weights() != D)
    fail("file has " + std::to_string(D) + " weights, the layout needs " +
         std::to_string(layout.num_weights()));
  if (!fs.node_given_binned &&
      fs.node_binning.num_raw_features() != static_cast<int>(layout.features.node_features.size()))
    fail("node binning does not match the node features");
  for (long t = 0; t < D; ++t)
    if (!(next("") >> layout.w[t])) fail("bad weight");
  if (std::getline(in, line)) {
    ++line_no;
    fail("unexpected content after the weights");
  }
  return layout;
}

inline void save_model(const Model& model, const std::filesystem::path& path) {
  const std::string text = model_to_text(model);
  std::filesystem::path tmp = path;
  tmp += ".tmp" + std::to_string(static_cast<unsigned long long>(detail::fnv1a64(text) & 0xffff));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError("cannot write", tmp.string());
    out << text;
    out.flush();
    if (!out) throw IoError("write failed", tmp.string());
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw IoError("cannot rename the temporary file into place", path.string());
  }
}

inline Model load_model(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open model file", path.string());
  std::ostringstream buf;
  buf << in.rdbuf();
  return model_from_text(buf.str(), path.string());
}

}  // namespace scenelab
