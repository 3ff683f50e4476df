// LabelSet: the built-in sets match the Cornell label maps and object groups.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "scenelab/core/error.hpp"
#include "scenelab/core/label_set.hpp"

namespace scenelab {
namespace {

std::vector<std::vector<int>> read_objectmap(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::vector<int>> objects;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::vector<int> parts;
    for (int k; fields >> k;) parts.push_back(k - 1);
    if (!parts.empty()) objects.push_back(parts);
  }
  return objects;
}

TEST(LabelSet, BuiltinSetsHaveSeventeenClasses) {
  EXPECT_EQ(LabelSet::office().size(), 17);
  EXPECT_EQ(LabelSet::home().size(), 17);
  EXPECT_EQ(LabelSet::office().names[0], "wall");
  EXPECT_EQ(LabelSet::office().names[1], "tableTop");
  EXPECT_EQ(LabelSet::home().names[16], "tableDrawer");
  EXPECT_EQ(LabelSet::builtin("home").kind, "home");
  EXPECT_THROW(LabelSet::builtin("garage"), InvalidArgument);
}

TEST(LabelSet, ObjectsMatchCornellObjectMaps) {
  for (const std::string kind : {"office", "home"}) {
    auto expected = read_objectmap("../shared/data/cornell/" + kind + "/objectmap.txt");
    ASSERT_FALSE(expected.empty()) << kind;
    EXPECT_EQ(LabelSet::builtin(kind).objects, expected) << kind;
  }
}

TEST(LabelSet, SameObjectIsSymmetricAndReflexive) {
  const LabelSet office = LabelSet::office();
  const int top = office.index_of("tableTop"), leg = office.index_of("tableLeg");
  const int monitor = office.index_of("monitor");
  EXPECT_TRUE(office.same_object(top, leg));
  EXPECT_TRUE(office.same_object(leg, top));
  EXPECT_TRUE(office.same_object(monitor, monitor));
  EXPECT_FALSE(office.same_object(top, monitor));
  EXPECT_EQ(office.index_of("no such class"), -1);
}

TEST(LabelSet, EachKindUsesEightAttributes) {
  for (const std::string kind : {"office", "home"}) {
    const LabelSet set = LabelSet::builtin(kind);
    std::vector<bool> used(set.attribute_names.size(), false);
    for (const auto& attrs : set.class_attributes) {
      EXPECT_FALSE(attrs.empty());
      for (int a : attrs) used[a] = true;
    }
    EXPECT_EQ(std::count(used.begin(), used.end(), true), 8) << kind;
  }
  EXPECT_EQ(attribute_names().size(), 10u);
}

}  // namespace
}  // namespace scenelab
