// LabelSet: the classes a model labels, which classes are parts of one object (for
// object-associative potentials) and which attributes each class carries. The paper's office and
// home sets (the 17 classes of ../shared/data/cornell/) are built in.
#pragma once

#include <string>
#include <vector>

namespace scenelab {

struct LabelSet {
  std::string kind;                          ///< "office", "home", or a user's name
  std::vector<std::string> names;            ///< class k (0-based) is names[k]
  std::vector<std::vector<int>> objects;     ///< each object: the 0-based classes of its parts
  std::vector<std::string> attribute_names;  ///< attribute a is attribute_names[a]
  std::vector<std::vector<int>> class_attributes;  ///< class k carries these attributes

  int size() const { return static_cast<int>(names.size()); }
  /// 0-based index of a class name, or -1.
  int index_of(const std::string& name) const;
  /// True when l and k are parts of one object (or l == k): the object-associative pairs T_oa.
  bool same_object(int l, int k) const;

  /// The paper's 17 office classes, in the class order of cornell/office/labelmap.txt.
  static LabelSet office();
  /// The paper's 17 home classes, in the class order of cornell/home/labelmap.txt.
  static LabelSet home();
  /// office() or home() by name; throws InvalidArgument otherwise.
  static LabelSet builtin(const std::string& kind);
};

/// The paper's ten attributes, in a fixed order shared by both kinds.
const std::vector<std::string>& attribute_names();

}  // namespace scenelab

#include "scenelab/core/detail/label_set_impl.hpp"
