// Built-in label sets and the class-to-attribute map. Class order and part groups follow
// ../shared/data/cornell/<kind>/labelmap.txt and objectmap.txt (converted to 0-based indices).
// The attribute map is ours (the paper names the ten attributes but not the map); it is
// documented here and in docs/learning.md.
#pragma once

#include <algorithm>
#include <map>

#include "scenelab/core/error.hpp"

namespace scenelab {

inline const std::vector<std::string>& attribute_names() {
  static const std::vector<std::string> names = {
      "wall",          "floor",         "flat-horizontal-surfaces", "furniture",  "fabric", "heavy",
      "seating-areas", "small-objects", "table-top-objects",        "electronics"};
  return names;
}

namespace detail {

inline LabelSet make_label_set(std::string kind, std::vector<std::string> names,
                               std::vector<std::vector<int>> objects_1based,
                               const std::map<std::string, std::vector<std::string>>& attrs) {
  LabelSet set;
  set.kind = std::move(kind);
  set.names = std::move(names);
  for (auto& object : objects_1based) {
    for (int& k : object) --k;
    set.objects.push_back(object);
  }
  set.attribute_names = attribute_names();
  set.class_attributes.resize(set.names.size());
  for (std::size_t k = 0; k < set.names.size(); ++k) {
    const auto& list = attrs.at(set.names[k]);
    for (const auto& a : list) {
      auto it = std::find(set.attribute_names.begin(), set.attribute_names.end(), a);
      set.class_attributes[k].push_back(static_cast<int>(it - set.attribute_names.begin()));
    }
    std::sort(set.class_attributes[k].begin(), set.class_attributes[k].end());
  }
  return set;
}

}  // namespace detail

inline int LabelSet::index_of(const std::string& name) const {
  auto it = std::find(names.begin(), names.end(), name);
  return it == names.end() ? -1 : static_cast<int>(it - names.begin());
}

inline bool LabelSet::same_object(int l, int k) const {
  if (l == k) return true;
  for (const auto& object : objects) {
    bool has_l = std::find(object.begin(), object.end(), l) != object.end();
    bool has_k = std::find(object.begin(), object.end(), k) != object.end();
    if (has_l && has_k) return true;
  }
  return false;
}

inline LabelSet LabelSet::office() {
  // Office: 8 attributes (no fabric, no small-objects).
  static const LabelSet set = detail::make_label_set(
      "office",
      {"wall", "tableTop", "floor", "monitor", "chairBackRest", "chairBase", "tableLeg", "keyboard",
       "tableDrawer", "cpuFront", "chairBack", "cpuSide", "cpuTop", "paper", "printerSide",
       "printerFront", "book"},
      {{1}, {2, 7, 9}, {3}, {4}, {5, 6, 11}, {8}, {10, 12, 13}, {14}, {15, 16}, {17}},
      {{"wall", {"wall", "heavy"}},
       {"tableTop", {"flat-horizontal-surfaces", "furniture", "heavy"}},
       {"floor", {"floor"}},
       {"monitor", {"table-top-objects", "electronics"}},
       {"chairBackRest", {"furniture", "seating-areas"}},
       {"chairBase", {"flat-horizontal-surfaces", "furniture", "seating-areas"}},
       {"tableLeg", {"furniture", "heavy"}},
       {"keyboard", {"table-top-objects", "electronics"}},
       {"tableDrawer", {"furniture", "heavy"}},
       {"cpuFront", {"heavy", "electronics"}},
       {"chairBack", {"furniture", "seating-areas"}},
       {"cpuSide", {"heavy", "electronics"}},
       {"cpuTop", {"flat-horizontal-surfaces", "heavy", "electronics"}},
       {"paper", {"table-top-objects"}},
       {"printerSide", {"heavy", "electronics"}},
       {"printerFront", {"heavy", "electronics"}},
       {"book", {"table-top-objects"}}});
  return set;
}

inline LabelSet LabelSet::home() {
  // Home: 8 attributes (no table-top-objects, no electronics).
  static const LabelSet set = detail::make_label_set(
      "home",
      {"wall", "floor", "tableTop", "bed", "shelfRack", "bedSide", "pillow", "sofaBackRest",
       "sofaBase", "chairBackRest", "chairBase", "quilt", "sofaArm", "book", "laptopScreen",
       "tableLeg", "tableDrawer"},
      {{1}, {2}, {3, 16, 17}, {4, 6}, {5}, {7}, {8, 9, 13}, {10, 11}, {12}, {14}, {15}},
      {{"wall", {"wall", "heavy"}},
       {"floor", {"floor"}},
       {"tableTop", {"flat-horizontal-surfaces", "furniture", "heavy"}},
       {"bed", {"flat-horizontal-surfaces", "furniture", "fabric", "heavy", "seating-areas"}},
       {"shelfRack", {"flat-horizontal-surfaces", "furniture", "heavy"}},
       {"bedSide", {"furniture", "heavy"}},
       {"pillow", {"fabric", "small-objects"}},
       {"sofaBackRest", {"furniture", "fabric", "heavy"}},
       {"sofaBase", {"furniture", "fabric", "heavy", "seating-areas"}},
       {"chairBackRest", {"furniture", "seating-areas"}},
       {"chairBase", {"flat-horizontal-surfaces", "furniture", "seating-areas"}},
       {"quilt", {"fabric"}},
       {"sofaArm", {"furniture", "fabric", "heavy"}},
       {"book", {"small-objects"}},
       {"laptopScreen", {"small-objects"}},
       {"tableLeg", {"furniture", "heavy"}},
       {"tableDrawer", {"furniture", "heavy"}}});
  return set;
}

inline LabelSet LabelSet::builtin(const std::string& kind) {
  if (kind == "office") return office();
  if (kind == "home") return home();
  throw InvalidArgument("unknown label set '" + kind + "' (expected office or home)");
}

}  // namespace scenelab
