// Cornell readers on the real data (counts, label mapping, folds, raw-feature join) and on
// small malformed files written into a temporary folder (one test per fault).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "scenelab/core/error.hpp"
#include "scenelab/io/cornell.hpp"
#include "test_util.hpp"

namespace scenelab {
namespace {

namespace fs = std::filesystem;
const fs::path kHome = "../shared/data/cornell/home";
const fs::path kOffice = "../shared/data/cornell/office";

TEST(CornellHome, CountsMatchTheReadme) {
  ASSERT_TRUE(is_cornell_folder(kHome));
  const SegmentDataset ds = read_cornell(kHome);
  EXPECT_EQ(ds.label_set.kind, "home");
  EXPECT_EQ(ds.label_set.size(), 17);
  ASSERT_EQ(ds.scenes.size(), 28u);
  EXPECT_EQ(ds.num_nodes(), 800);
  EXPECT_EQ(ds.num_edges(), 6330);
  EXPECT_EQ(ds.num_labelled_nodes(), 800);
  EXPECT_TRUE(ds.node_binned);
  EXPECT_TRUE(ds.edge_binned);
  EXPECT_EQ(ds.bins_per_feature, 10);
  EXPECT_EQ(ds.num_assoc_edge_features, 10);
  EXPECT_EQ(ds.node_feature_names.size(), 52u);
  EXPECT_EQ(ds.node_feature_names[10], "HAvg");
  EXPECT_EQ(ds.node_feature_names[15], "centroid_z");
  EXPECT_EQ(ds.node_feature_names[51], "distance_from_wall");
  EXPECT_EQ(ds.edge_feature_names.size(), 43u);
  // Scenes sorted by number: datas_1, datas_2, ..., datas_34.
  EXPECT_EQ(ds.scenes.front().name, "datas_1");
  EXPECT_EQ(ds.scenes[1].name, "datas_2");
  EXPECT_EQ(ds.scenes.back().name, "datas_34");
  const SegmentScene& s1 = ds.scenes.front();
  EXPECT_EQ(s1.num_nodes(), 52);
  EXPECT_EQ(s1.num_edges(), 481);
  EXPECT_EQ(s1.node_features.cols(), 520);
  EXPECT_EQ(s1.edge_features.cols(), 430);
  EXPECT_EQ(s1.segment_ids[0], 2769);
  EXPECT_EQ(s1.labels[0], 15);  // class 16 in the file: tableLeg
  EXPECT_EQ(ds.label_set.names[s1.labels[0]], "tableLeg");
  // First edge line of datas_1: "16 11 266 300 ...".
  EXPECT_EQ(s1.segment_ids[s1.edges[0].i], 266);
  EXPECT_EQ(s1.segment_ids[s1.edges[0].j], 300);
  EXPECT_EQ(s1.labels[s1.edges[0].i], 15);
  EXPECT_EQ(s1.labels[s1.edges[0].j], 10);
}

TEST(CornellHome, BinnedIndicatorsAreCumulativeAndBinary) {
  const SegmentDataset ds = read_cornell(kHome);
  for (const auto& s : ds.scenes) {
    for (const Eigen::MatrixXd* m : {&s.node_features, &s.edge_features}) {
      ASSERT_TRUE(((m->array() == 0.0) || (m->array() == 1.0)).all());
      for (Eigen::Index r = 0; r < m->rows(); ++r)
        for (Eigen::Index f = 0; f < m->cols() / 10; ++f)
          for (int b = 1; b < 10; ++b) ASSERT_GE((*m)(r, f * 10 + b), (*m)(r, f * 10 + b - 1));
    }
  }
}

TEST(CornellHome, RawFeaturesJoinedAndAgreeWithBins) {
  const SegmentDataset ds = read_cornell(kHome);
  const CornellNodeTable table = read_cornell_nodefeats(kHome / "nodefeats.tsv");
  EXPECT_EQ(table.features.rows(), 1387);
  for (const auto& s : ds.scenes) {
    ASSERT_EQ(s.raw_node_features.rows(), s.num_nodes());
    ASSERT_EQ(s.raw_node_features.cols(), 52);
  }
  // Larger raw value never has more ones in its bins (bin b = [x <= t_b]): check per feature
  // across all nodes of all scenes.
  for (int f = 0; f < 52; ++f) {
    std::vector<std::pair<double, int>> v;
    for (const auto& s : ds.scenes)
      for (int i = 0; i < s.num_nodes(); ++i)
        v.emplace_back(s.raw_node_features(i, f),
                       static_cast<int>(s.node_features.row(i).segment(f * 10, 10).sum()));
    std::sort(v.begin(), v.end());
    for (std::size_t k = 1; k < v.size(); ++k)
      if (v[k].first > v[k - 1].first) {
        ASSERT_LE(v[k].second, v[k - 1].second) << "feature " << f;
      }
  }
}

TEST(CornellHome, FoldsPartitionTheScenes) {
  const SegmentDataset ds = read_cornell(kHome);
  ASSERT_EQ(ds.folds.size(), 4u);
  std::vector<int> in_test(ds.scenes.size(), 0);
  for (const auto& f : ds.folds) {
    EXPECT_EQ(f.train.size() + f.test.size(), ds.scenes.size());
    for (int s : f.test) ++in_test[s];
  }
  for (int c : in_test) EXPECT_EQ(c, 1);
}

TEST(CornellOffice, CountsAndFolds) {
  ASSERT_TRUE(is_cornell_folder(kOffice));
  const SegmentDataset ds = read_cornell(kOffice);
  EXPECT_EQ(ds.label_set.kind, "office");
  ASSERT_EQ(ds.scenes.size(), 24u);
  EXPECT_EQ(ds.num_nodes(), 1108);
  EXPECT_EQ(ds.num_labelled_nodes(), 690);
  EXPECT_EQ(ds.num_edges(), 0);
  EXPECT_FALSE(ds.node_binned);
  EXPECT_EQ(ds.scenes.front().name, "scene 1");
  EXPECT_EQ(ds.scenes.back().name, "scene 25");
  for (const auto& s : ds.scenes) {
    EXPECT_EQ(s.node_features.cols(), 52);
    EXPECT_EQ(s.edge_features.cols(), 0);
    for (int l : s.labels) EXPECT_TRUE(l >= -1 && l < 17);
  }
  ASSERT_EQ(ds.folds.size(), 4u);
  for (int g = 0; g < 4; ++g) {
    ASSERT_EQ(ds.folds[g].test.size(), 6u);
    EXPECT_EQ(ds.folds[g].test.front(), 6 * g);
    EXPECT_EQ(ds.folds[g].train.size(), 18u);
  }
  // First row of office/nodefeats.tsv is scene 1; raw label 1 (wall) -> class 0.
  const CornellNodeTable t = read_cornell_nodefeats(kOffice / "nodefeats.tsv");
  EXPECT_EQ(t.features.rows(), 1108);
  EXPECT_EQ(t.names, cornell_node_feature_names());
}

TEST(CornellFolder, RawLabelNamesFoundWithTrailingSlash) {
  // The folder copy has a raw_label_names.txt next to it that contradicts labelmap.txt: it must
  // be found (and rejected) whether or not the path ends in a separator.
  test::TempDir dir;
  fs::create_directories(dir.path() / "office");
  for (const char* f : {"labelmap.txt", "objectmap.txt", "nodefeats.tsv"})
    fs::copy_file(kOffice / f, dir.path() / "office" / f);
  test::write_file(dir.path() / "raw_label_names.txt", "floor\nwall\n");
  for (const std::string suffix : {"", "/"})
    test::expect_error<ParseError>([&] { read_cornell(dir.path().string() + "/office" + suffix); },
                                   {"labelmap.txt"});
  fs::remove(dir.path() / "raw_label_names.txt");
  EXPECT_EQ(read_cornell(dir.path().string() + "/office/").scenes.size(), 24u);
}

TEST(CornellFolder, RecognisedByFilesNotName) {
  EXPECT_FALSE(is_cornell_folder("../shared/data/kinect"));
  EXPECT_FALSE(is_cornell_folder("../shared/data/does-not-exist"));
  test::TempDir dir;
  // A copy of office named "home" is still read as office (the object map decides).
  fs::create_directories(dir.path() / "home");
  for (const char* f : {"labelmap.txt", "objectmap.txt", "nodefeats.tsv"})
    fs::copy_file(kOffice / f, dir.path() / "home" / f);
  ASSERT_TRUE(is_cornell_folder(dir.path() / "home"));
  EXPECT_EQ(read_cornell(dir.path() / "home").label_set.kind, "office");
}

// ---- malformed input --------------------------------------------------------------------------

// Joins tokens with single spaces (appends only: GCC 12 warns on chains of operator+).
std::string join(const std::vector<std::string>& tokens) {
  std::string s;
  for (const auto& t : tokens) {
    if (!s.empty()) s.push_back(' ');
    s.append(t);
  }
  return s;
}
std::string node_line(int cls, int seg, int ones_from = 5) {
  std::vector<std::string> t{std::to_string(cls), std::to_string(seg)};
  for (int c = 1; c <= 520; ++c) {
    std::string tok = std::to_string(c);
    tok.append((c - 1) % 10 >= ones_from ? ":1" : ":0");
    t.push_back(tok);
  }
  return join(t);
}
std::string edge_line(int ci, int cj, int si, int sj) {
  std::vector<std::string> t{std::to_string(ci), std::to_string(cj), std::to_string(si),
                             std::to_string(sj)};
  for (int c = 1; c <= 430; ++c) {
    std::string tok = std::to_string(c);
    tok.append(":0");
    t.push_back(tok);
  }
  return join(t);
}

class CornellBadScene : public ::testing::Test {
 protected:
  fs::path write(const std::string& text) {
    const fs::path p = dir_.path() / "datas_1.txt";
    test::write_file(p, text);
    return p;
  }
  void expect_parse_error(const std::string& text, const std::string& needle) {
    const fs::path p = write(text);
    test::expect_error<ParseError>([&] { read_cornell_scene(p, LabelSet::home()); },
                                   {p.string(), needle});
  }
  test::TempDir dir_;
};

TEST_F(CornellBadScene, ValidSmallFileReads) {
  const fs::path p = write("2 2 17 10\n" + node_line(1, 7) + "\n" + node_line(3, 9) + "\n" +
                           edge_line(1, 3, 7, 9) + "\n" + edge_line(3, 1, 9, 7) + "\n");
  const SegmentScene s = read_cornell_scene(p, LabelSet::home());
  EXPECT_EQ(s.num_nodes(), 2);
  EXPECT_EQ(s.num_edges(), 2);
  EXPECT_EQ(s.labels, (std::vector<int>{0, 2}));
  EXPECT_EQ(s.edges[1], (Edge{1, 0}));
  EXPECT_EQ(s.node_features(0, 5), 1.0);
  EXPECT_EQ(s.node_features(0, 4), 0.0);
}

TEST_F(CornellBadScene, MissingFile) {
  test::expect_error<IoError>(
      [&] { read_cornell_scene(dir_.path() / "nope.txt", LabelSet::home()); },
      {"nope.txt", "does not exist"});
}
TEST_F(CornellBadScene, EmptyFile) {
  const fs::path p = write("");
  test::expect_error<IoError>([&] { read_cornell_scene(p, LabelSet::home()); }, {"empty"});
}
TEST_F(CornellBadScene, MalformedHeader) { expect_parse_error("2 2 17\n", "header"); }
TEST_F(CornellBadScene, ClassCountDisagreesWithLabelSet) {
  expect_parse_error("1 0 12 10\n" + node_line(1, 7) + "\n", "12 classes");
}
TEST_F(CornellBadScene, TooFewLines) {
  expect_parse_error("2 1 17 10\n" + node_line(1, 7) + "\n" + node_line(3, 9) + "\n", "truncated");
}
TEST_F(CornellBadScene, TooManyLines) {
  expect_parse_error("1 0 17 10\n" + node_line(1, 7) + "\n" + node_line(3, 9) + "\n",
                     "more data lines");
}
TEST_F(CornellBadScene, UnknownClass) {
  expect_parse_error("1 0 17 10\n" + node_line(18, 7) + "\n", "unknown class 18");
}
TEST_F(CornellBadScene, FeatureIndexOutOfRange) {
  expect_parse_error("1 0 17 10\n" + node_line(1, 7) + " 521:1\n", "out of range");
}
TEST_F(CornellBadScene, NonBinaryValue) {
  expect_parse_error("1 0 17 10\n1 7 1:0.5\n", "expected 0 or 1");
}
TEST_F(CornellBadScene, NaNValue) { expect_parse_error("1 0 17 10\n1 7 1:nan\n", "not finite"); }
TEST_F(CornellBadScene, NotCumulative) {
  expect_parse_error("1 0 17 10\n1 7 1:1 2:0\n", "not cumulative");
}
TEST_F(CornellBadScene, EdgeNamesUnknownSegment) {
  expect_parse_error("2 1 17 10\n" + node_line(1, 7) + "\n" + node_line(3, 9) + "\n" +
                         edge_line(1, 3, 7, 8) + "\n",
                     "unknown segment 8");
}
TEST_F(CornellBadScene, EdgeClassDisagreesWithNodes) {
  expect_parse_error("2 1 17 10\n" + node_line(1, 7) + "\n" + node_line(3, 9) + "\n" +
                         edge_line(2, 3, 7, 9) + "\n",
                     "disagree");
}
TEST_F(CornellBadScene, DuplicateSegment) {
  expect_parse_error("2 0 17 10\n" + node_line(1, 7) + "\n" + node_line(3, 7) + "\n",
                     "duplicate segment id 7");
}
TEST_F(CornellBadScene, MalformedToken) {
  expect_parse_error("1 0 17 10\n1 7 1-0\n", "malformed feature token");
}

class CornellBadTable : public ::testing::Test {
 protected:
  std::string header(int features) {
    std::string h = "#Scene_number\n#Segment_number\n#Segment_label\n";
    for (int f = 0; f < features; ++f) h += "#F" + std::to_string(f) + "\n";
    return h + "@DATA\n";
  }
  void expect_parse_error(const std::string& text, const std::string& needle) {
    const fs::path p = dir_.path() / "nodefeats.tsv";
    test::write_file(p, text);
    test::expect_error<ParseError>([&] { read_cornell_nodefeats(p); }, {p.string(), needle});
  }
  test::TempDir dir_;
};

TEST_F(CornellBadTable, ValidSmallTableReads) {
  const fs::path p = dir_.path() / "nodefeats.tsv";
  test::write_file(p, header(2) + "1\t5\t3\t0.5\t-2\t\n2\t5\t1\t1e-3\t4\n");
  const CornellNodeTable t = read_cornell_nodefeats(p);
  EXPECT_EQ(t.scene, (std::vector<int>{1, 2}));
  EXPECT_EQ(t.raw_label, (std::vector<int>{3, 1}));
  EXPECT_EQ(t.names, (std::vector<std::string>{"F0", "F1"}));
  EXPECT_DOUBLE_EQ(t.features(0, 1), -2.0);
  EXPECT_DOUBLE_EQ(t.features(1, 0), 1e-3);
}
TEST_F(CornellBadTable, SingleColumnNamesLoseTheirZero) {
  const fs::path p = dir_.path() / "nodefeats.tsv";
  test::write_file(p, "#a\n#b\n#c\n#HOG0\n#HOG1\n#centroid_z0\n@DATA\n1\t1\t1\t0\t0\t0\n");
  EXPECT_EQ(read_cornell_nodefeats(p).names,
            (std::vector<std::string>{"HOG0", "HOG1", "centroid_z"}));
}
TEST_F(CornellBadTable, WrongColumnCount) {
  expect_parse_error(header(2) + "1\t5\t3\t0.5\n", "columns");
}
TEST_F(CornellBadTable, NotANumber) { expect_parse_error(header(2) + "1\t5\t3\t0.5\tx\n", "F1"); }
TEST_F(CornellBadTable, InfiniteFeature) {
  expect_parse_error(header(2) + "1\t5\t3\t0.5\tinf\n", "not finite");
}
TEST_F(CornellBadTable, BadRawLabel) {
  expect_parse_error(header(2) + "1\t5\t0\t0.5\t1\n", "unknown raw label 0");
}
TEST_F(CornellBadTable, DuplicateRow) {
  expect_parse_error(header(2) + "1\t5\t3\t0.5\t1\n1\t5\t3\t0.5\t1\n", "duplicate row");
}
TEST_F(CornellBadTable, NoDataSection) { expect_parse_error("#a\n#b\n#c\n#d\n", "@DATA"); }
TEST_F(CornellBadTable, NoRows) { expect_parse_error(header(2), "no data rows"); }

class CornellBadFolder : public ::testing::Test {
 protected:
  // A copy of the real home folder with `scenes` trimmed to the first files.
  void SetUp() override {
    home_ = dir_.path() / "home";
    fs::create_directories(home_ / "scenes");
    for (const auto& e : fs::directory_iterator(kHome))
      if (e.is_regular_file()) fs::copy_file(e.path(), home_ / e.path().filename());
    for (const auto& e : fs::directory_iterator(kHome / "scenes"))
      fs::copy_file(e.path(), home_ / "scenes" / e.path().filename());
  }
  test::TempDir dir_;
  fs::path home_;
};

TEST_F(CornellBadFolder, CopyReadsLikeTheOriginal) {
  EXPECT_EQ(read_cornell(home_).num_edges(), 6330);
}
TEST_F(CornellBadFolder, SceneInTwoTestFolds) {
  std::ofstream(home_ / "fold2.test", std::ios::app) << "datas_1.txt\n";
  test::expect_error<ParseError>([&] { read_cornell(home_); }, {"fold2.test"});
}
TEST_F(CornellBadFolder, FoldNamesUnknownScene) {
  std::ofstream(home_ / "fold1.test", std::ios::app) << "datas_99.txt\n";
  test::expect_error<ParseError>([&] { read_cornell(home_); }, {"fold1.test", "datas_99"});
}
TEST_F(CornellBadFolder, MissingTrainFile) {
  fs::remove(home_ / "fold3.train");
  test::expect_error<IoError>([&] { read_cornell(home_); }, {"fold3.train"});
}
TEST_F(CornellBadFolder, ObjectMapMatchesNoLabelSet) {
  test::write_file(home_ / "objectmap.txt", "1 2\n3\n");
  test::expect_error<ParseError>([&] { read_cornell(home_); }, {"objectmap.txt", "neither"});
}
TEST_F(CornellBadFolder, LabelMapClassOutOfRange) {
  std::ofstream(home_ / "labelmap.txt", std::ios::app) << "99 18\n";
  test::expect_error<ParseError>([&] { read_cornell(home_); }, {"labelmap.txt", "18"});
}
TEST_F(CornellBadFolder, RawLabelDisagreesWithSceneClass) {
  // Change the raw label of scene 1 segment 2769 (tableLeg, raw 10) to wall (raw 1).
  const fs::path tsv = home_ / "nodefeats.tsv";
  std::ifstream in(tsv);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  const auto pos = text.find("\n1\t2769\t10\t");
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, 11, "\n1\t2769\t1\t");
  test::write_file(tsv, text);
  test::expect_error<ParseError>([&] { read_cornell(home_); }, {"nodefeats.tsv", "2769"});
}

}  // namespace
}  // namespace scenelab
