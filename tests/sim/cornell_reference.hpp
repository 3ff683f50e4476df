// Test helper: per-class quartiles of the real Cornell node features (centroid_z, zExtent,
// horizontalExtent, normal_z) from ../shared/data/cornell/<kind>/, and the sim-versus-real
// comparison behind the realism test and the table in docs/simulator.md. The features come from
// io/'s read_cornell_nodefeats; classes from the folder's labelmap.txt.
#pragma once

#include <array>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "scenelab/core/error.hpp"
#include "scenelab/core/label_set.hpp"
#include "scenelab/io/cornell.hpp"
#include "scenelab/sim/ground_truth_stats.hpp"

namespace scenelab::sim::testing {

inline constexpr std::array<const char*, 4> kShapeColumns = {"centroid_z", "zExtent",
                                                             "horizontalExtent", "normal_z"};

inline std::array<double, 4> shape_values(const SegmentShape& s) {
  return {s.centroid_z, s.z_extent, s.horizontal_extent, s.normal_z};
}

/// Real per-class values of the four columns: values[class][column] (0-based classes).
struct RealShapes {
  std::vector<std::array<std::vector<double>, 4>> values;
  std::vector<int> scenes;  ///< number of scenes in which the class occurs
};

inline RealShapes read_real_shapes(const std::string& kind) {
  const std::string dir = "../shared/data/cornell/" + kind + "/";
  std::map<int, int> labelmap;  // raw label -> 0-based class
  {
    std::ifstream in(dir + "labelmap.txt");
    if (!in) throw IoError("cannot open", dir + "labelmap.txt");
    int raw = 0, cls = 0;
    while (in >> raw >> cls) labelmap[raw] = cls - 1;
  }
  const CornellNodeTable table = read_cornell_nodefeats(dir + "nodefeats.tsv");
  std::array<int, 4> col{};
  for (int c = 0; c < 4; ++c) {
    col[c] = -1;
    for (std::size_t j = 0; j < table.names.size(); ++j)
      if (table.names[j] == kShapeColumns[c]) col[c] = static_cast<int>(j);
    if (col[c] < 0) throw ParseError(std::string("no column ") + kShapeColumns[c], dir);
  }
  const int k = LabelSet::builtin(kind).size();
  RealShapes r;
  r.values.resize(k);
  std::vector<std::map<int, int>> seen(k);
  for (std::size_t row = 0; row < table.raw_label.size(); ++row) {
    auto it = labelmap.find(table.raw_label[row]);
    if (it == labelmap.end()) continue;
    for (int c = 0; c < 4; ++c)
      r.values[it->second][c].push_back(table.features(static_cast<Eigen::Index>(row), col[c]));
    seen[it->second][table.scene[row]] = 1;
  }
  for (const auto& s : seen) r.scenes.push_back(static_cast<int>(s.size()));
  return r;
}

struct ClassComparison {
  std::string name;
  std::size_t real_segments = 0, sim_segments = 0;
  std::array<double, 4> real_q1{}, real_q3{}, sim_median{};
  std::array<bool, 4> inside{};
  bool pass = false;  ///< all four medians inside the real IQR
};

inline std::vector<ClassComparison> compare_to_real(const std::string& kind,
                                                    const std::vector<SegmentShape>& sim) {
  const RealShapes real = read_real_shapes(kind);
  const LabelSet labels = LabelSet::builtin(kind);
  std::vector<ClassComparison> out;
  for (int k = 0; k < labels.size(); ++k) {
    ClassComparison c;
    c.name = labels.names[k];
    std::array<std::vector<double>, 4> sv;
    for (const auto& s : sim)
      if (s.label == k) {
        const auto v = shape_values(s);
        for (int j = 0; j < 4; ++j) sv[j].push_back(v[j]);
      }
    c.real_segments = real.values[k][0].size();
    c.sim_segments = sv[0].size();
    c.pass = c.sim_segments > 0;
    for (int j = 0; j < 4; ++j) {
      c.real_q1[j] = quantile(real.values[k][j], 0.25);
      c.real_q3[j] = quantile(real.values[k][j], 0.75);
      c.sim_median[j] = quantile(sv[j], 0.5);
      c.inside[j] = c.sim_median[j] >= c.real_q1[j] && c.sim_median[j] <= c.real_q3[j];
      c.pass = c.pass && c.inside[j];
    }
    out.push_back(c);
  }
  return out;
}

inline std::string comparison_markdown(const std::vector<ClassComparison>& rows) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(3);
  os << "| class | real / sim segments |";
  for (const char* c : kShapeColumns) os << " " << c << " real IQR | sim median |";
  os << " all inside |\n|---|---|";
  for (int j = 0; j < 4; ++j) os << "---|---|";
  os << "---|\n";
  for (const auto& r : rows) {
    os << "| " << r.name << " | " << r.real_segments << " / " << r.sim_segments << " |";
    for (int j = 0; j < 4; ++j)
      os << " [" << r.real_q1[j] << ", " << r.real_q3[j] << "] | " << r.sim_median[j]
         << (r.inside[j] ? "" : " (out)") << " |";
    os << (r.pass ? " yes" : " **no**") << " |\n";
  }
  return os.str();
}

}  // namespace scenelab::sim::testing
