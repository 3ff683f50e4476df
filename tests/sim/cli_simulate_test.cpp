// Tests of `scenelab simulate`: bundles + manifest written, bit-for-bit identical for the same
// arguments, different for another seed, readable as scenes with ground truth; bad input exits
// non-zero with one line on stderr.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "scenelab/io/scene_bundle.hpp"

namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::path(SCENELAB_BINARY_DIR) / "test_sim_cli" / name;
  fs::remove_all(d);
  return d;
}

int run(const std::string& args, const fs::path& err = {}) {
  std::string cmd = std::string(SCENELAB_CLI) + " " + args + " > /dev/null";
  if (!err.empty()) cmd += " 2> " + err.string();
  return std::system(cmd.c_str());
}

// All regular files under d, relative path -> content.
std::map<std::string, std::string> tree(const fs::path& d) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(d))
    if (e.is_regular_file()) out[fs::relative(e.path(), d).string()] = slurp(e.path());
  return out;
}

TEST(SimCli, WritesReproducibleBundlesAndManifest) {
  const fs::path a = fresh_dir("a"), b = fresh_dir("b"), c = fresh_dir("c");
  const std::string args = "simulate --kind home --scenes 2 --seed 7 --single-view --out ";
  ASSERT_EQ(run(args + a.string()), 0);
  ASSERT_EQ(run(args + b.string()), 0);
  ASSERT_EQ(run("simulate --kind home --scenes 1 --seed 8 --single-view --out " + c.string()), 0);
  const auto ta = tree(a), tb = tree(b), tc = tree(c);
  ASSERT_TRUE(ta.count("manifest.json"));
  ASSERT_TRUE(ta.count("scene_000/cloud.pcd"));
  ASSERT_TRUE(ta.count("scene_001/views.json"));
  EXPECT_EQ(ta, tb);  // bit for bit
  EXPECT_NE(ta.at("scene_000/cloud.pcd"), tc.at("scene_000/cloud.pcd"));
  const auto manifest = nlohmann::json::parse(ta.at("manifest.json"));
  EXPECT_EQ(manifest["kind"], "home");
  EXPECT_EQ(manifest["scenes"].size(), 2u);
  const scenelab::Scene s = scenelab::read_scene_bundle(a / "scene_001");
  EXPECT_EQ(s.kind, "home");
  EXPECT_EQ(s.views.size(), 1u);
  EXPECT_EQ(manifest["scenes"][1]["points"].get<std::size_t>(), s.size());
  EXPECT_TRUE(s.has_labels() && s.has_instances() && s.has_segments() && s.has_views());
}

TEST(SimCli, RejectsBadArguments) {
  const fs::path d = fresh_dir("bad"), err = fresh_dir("err.txt");
  fs::create_directories(err.parent_path());
  EXPECT_NE(run("simulate --kind garage --scenes 1 --seed 1 --out " + d.string(), err), 0);
  const std::string msg = slurp(err);
  EXPECT_NE(msg.find("office or home"), std::string::npos) << msg;
  EXPECT_NE(run("simulate --kind office --scenes 0 --seed 1 --out " + d.string(), err), 0);
  EXPECT_NE(run("simulate --kind office --scenes 1 --seed 1 --views 99 --out " + d.string(), err),
            0);
  EXPECT_FALSE(fs::exists(d / "manifest.json"));
}

}  // namespace
