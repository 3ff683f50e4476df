// `scenelab info` through the real binary (SCENELAB_CLI): the acceptance figures of the
// foundation issue on the Cornell folders and a mOSD frame, a scene bundle, and bad input
// (non-zero exit, exactly one line on stderr, nothing on stdout).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <nlohmann/json.hpp>

#include "scenelab/io/scene_bundle.hpp"
#include "test_util.hpp"

namespace scenelab {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

CliRun run_cli(const std::string& args) {
  test::TempDir dir;
  const fs::path out = dir.path() / "out", err = dir.path() / "err";
  const std::string cmd = std::string("'") + SCENELAB_CLI + "' " + args + " >'" + out.string() +
                          "' 2>'" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = test::read_file(out);
  r.err = test::read_file(err);
  return r;
}

nlohmann::json run_json(const std::string& args) {
  const CliRun r = run_cli(args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  return nlohmann::json::parse(r.out);
}

std::size_t count_lines(const std::string& s) { return std::count(s.begin(), s.end(), '\n'); }

TEST(CliInfo, CornellHome) {
  const auto j = run_json("info ../shared/data/cornell/home --json");
  EXPECT_EQ(j["kind"], "cornell");
  EXPECT_EQ(j["label_set"], "home");
  EXPECT_EQ(j["scenes"], 28);
  EXPECT_EQ(j["nodes"], 800);
  EXPECT_EQ(j["edges"], 6330);
  EXPECT_EQ(j["classes"], 17);
  EXPECT_EQ(j["folds"], 4);
  EXPECT_EQ(j["labelled_nodes"], 800);
}

TEST(CliInfo, CornellOffice) {
  const auto j = run_json("info ../shared/data/cornell/office --json");
  EXPECT_EQ(j["label_set"], "office");
  EXPECT_EQ(j["scenes"], 24);
  EXPECT_EQ(j["nodes"], 1108);
  EXPECT_EQ(j["labelled_nodes"], 690);
  EXPECT_EQ(j["edges"], 0);
  EXPECT_EQ(j["folds"], 4);
}

TEST(CliInfo, MosdFrame) {
  const auto j = run_json("info ../shared/data/kinect/mosd-learn/learn0.pcd --json");
  EXPECT_EQ(j["kind"], "point_cloud");
  EXPECT_EQ(j["points"], 307200);
  // Counted independently of PCL by a small Python LZF decoder over the raw file.
  EXPECT_EQ(j["valid_points"], 182292);
  EXPECT_EQ(j["fields"], (nlohmann::json{"label", "x", "y", "z", "rgba"}));
  EXPECT_EQ(j["labels"], (nlohmann::json{0, 1, 20, 30}));
  EXPECT_EQ(j["organized"], true);
  EXPECT_EQ(j["width"], 640);
  EXPECT_EQ(j["height"], 480);
}

TEST(CliInfo, SceneBundle) {
  test::TempDir dir;
  Scene s;
  s.kind = "home";
  s.views.resize(1);
  for (int i = 0; i < 30; ++i) {
    s.xyz.emplace_back(i, 0, 1);
    s.view.push_back(0);
    s.segment.push_back(i % 4);
    s.label.push_back(i % 3);
  }
  write_scene_bundle(s, dir.path() / "b");
  const auto j = run_json("info '" + (dir.path() / "b").string() + "' --json");
  EXPECT_EQ(j["kind"], "scene_bundle");
  EXPECT_EQ(j["scene_kind"], "home");
  EXPECT_EQ(j["points"], 30);
  EXPECT_EQ(j["views"], 1);
  EXPECT_EQ(j["segments"], 4);
  EXPECT_EQ(j["labels"], (nlohmann::json{0, 1, 2}));
}

TEST(CliInfo, HumanSummary) {
  const CliRun r = run_cli("info ../shared/data/cornell/home");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("scenes 28"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("edges 6330"), std::string::npos) << r.out;
}

TEST(CliInfo, TruncatedFileFailsWithOneLine) {
  test::TempDir dir;
  const fs::path bad = dir.path() / "bad.pcd";
  const std::string bytes = test::read_file("../shared/data/kinect/mosd-learn/learn0.pcd");
  test::write_file(bad, bytes.substr(0, 5000));
  const CliRun r = run_cli("info '" + bad.string() + "' --json");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(count_lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find(bad.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("truncated"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "");
}

TEST(CliInfo, MalformedCornellSceneFailsWithOneLine) {
  test::TempDir dir;
  const fs::path home = dir.path() / "home";
  fs::create_directories(home / "scenes");
  for (const char* f : {"labelmap.txt", "objectmap.txt"})
    fs::copy_file(fs::path("../shared/data/cornell/home") / f, home / f);
  test::write_file(home / "scenes" / "datas_1.txt", "1 1 17 10\n1 5 1:0\n1 1 5 6 1:0\n");
  const CliRun r = run_cli("info '" + home.string() + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(count_lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("datas_1.txt:3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("unknown segment 6"), std::string::npos) << r.err;
}

TEST(CliInfo, MissingPathFailsWithOneLine) {
  const CliRun r = run_cli("info ../shared/data/no-such-thing --json");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(count_lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace scenelab
