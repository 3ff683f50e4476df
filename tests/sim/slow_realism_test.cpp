// Slow simulator tests: the realism rule (per class, the medians of centroid_z, zExtent,
// horizontalExtent and normal_z over simulated ground-truth segments fall inside the real
// Cornell interquartile range for at least 14 of 17 classes, both kinds) and class coverage
// over 24 captured scenes. With SCENELAB_SIM_DOCS=<dir> set, also writes the markdown tables and
// example views for docs/simulator.md into <dir>.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>

#include "cornell_reference.hpp"
#include "scenelab/sim/renderer.hpp"
#include "scenelab/sim/simulate.hpp"

namespace scenelab::sim {
namespace {

constexpr int kScenes = 24;
constexpr std::uint64_t kFirstSeed = 1000;

struct KindRun {
  std::vector<SegmentShape> shapes;
  std::vector<int> scenes_with_class;
};

KindRun run_kind(const std::string& kind) {
  const LabelSet labels = LabelSet::builtin(kind);
  KindRun r;
  r.scenes_with_class.assign(labels.size(), 0);
  for (int i = 0; i < kScenes; ++i) {
    SimParams p;
    p.kind = kind;
    p.seed = kFirstSeed + static_cast<std::uint64_t>(i);
    const Scene s = simulate_scene(p);
    const auto shapes = ground_truth_shapes(s);
    r.shapes.insert(r.shapes.end(), shapes.begin(), shapes.end());
    std::set<int> present;
    for (const auto& sh : shapes) present.insert(sh.label);
    for (int l : present) ++r.scenes_with_class[l];
  }
  return r;
}

const char* docs_dir() { return std::getenv("SCENELAB_SIM_DOCS"); }

class SlowSimRealism : public ::testing::TestWithParam<std::string> {};

TEST_P(SlowSimRealism, MediansInsideRealIqrForAtLeast14Of17Classes) {
  const std::string kind = GetParam();
  const KindRun run = run_kind(kind);
  const auto rows = testing::compare_to_real(kind, run.shapes);
  int pass = 0;
  for (const auto& r : rows) pass += r.pass ? 1 : 0;
  const std::string table = testing::comparison_markdown(rows);
  std::cout << table << kind << ": " << pass << " of " << rows.size() << " classes inside\n";
  EXPECT_GE(pass, 14) << table;
  // Coverage: every class in at least 5 of the 24 captured scenes (as a segment of at least
  // ground_truth_shapes' default 200 points).
  const LabelSet labels = LabelSet::builtin(kind);
  for (int k = 0; k < labels.size(); ++k)
    EXPECT_GE(run.scenes_with_class[k], 5) << kind << " " << labels.names[k];
  if (const char* dir = docs_dir()) {
    std::ofstream out(std::string(dir) + "/realism_" + kind + ".md");
    out << table << "\n"
        << pass << " of " << rows.size() << " classes inside.\n\nScenes per class: ";
    for (int k = 0; k < labels.size(); ++k)
      out << labels.names[k] << " " << run.scenes_with_class[k]
          << (k + 1 < labels.size() ? ", " : "\n");
  }
}

INSTANTIATE_TEST_SUITE_P(Kinds, SlowSimRealism, ::testing::Values("office", "home"));

// Example views for the docs (into SCENELAB_SIM_DOCS, or the build folder by default): RGB and
// label-coloured 320x240 images of two views per kind.
TEST(SimDocs, WritesExampleViews) {
  const std::string dir = docs_dir() != nullptr ? docs_dir() : SCENELAB_BINARY_DIR;
  for (const char* kind : {"office", "home"}) {
    SimParams p;
    p.kind = kind;
    p.seed = kFirstSeed;
    const RoomModel room = generate_room(kind, p.seed);
    const auto plans = plan_views(room, p);
    const Renderer renderer(room);
    // The two views that show the most classes.
    std::vector<std::pair<int, int>> order;  // (-classes, view)
    std::vector<RenderedView> rendered;
    for (std::size_t v = 0; v < plans.size(); ++v) {
      rendered.push_back(renderer.render(plans[v].true_pose, p.kinect, 99));
      std::set<int> classes;
      for (std::size_t i = 0; i < rendered.back().face.size(); ++i)
        if (rendered.back().face[i] != kNone && rendered.back().depth[i] > 0)
          classes.insert(renderer.faces()[rendered.back().face[i]].label);
      order.emplace_back(-static_cast<int>(classes.size()), static_cast<int>(v));
    }
    std::sort(order.begin(), order.end());
    for (int rank = 0; rank < 2; ++rank) {
      const int v = order[rank].second;
      const RenderedView& view = rendered[v];
      cv::Mat rgb, labels, depth8;
      cv::resize(view.rgb, rgb, cv::Size(320, 240), 0, 0, cv::INTER_AREA);
      cv::resize(label_image(view, renderer), labels, cv::Size(320, 240), 0, 0, cv::INTER_NEAREST);
      const std::string base = dir + "/sim_" + kind + "_" + std::to_string(rank);
      ASSERT_TRUE(cv::imwrite(base + "_rgb.png", rgb));
      ASSERT_TRUE(cv::imwrite(base + "_labels.png", labels));
    }
  }
}

}  // namespace
}  // namespace scenelab::sim
