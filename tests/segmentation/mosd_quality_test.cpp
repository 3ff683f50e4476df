// Segmentation quality on real Kinect frames (mOSD, per-point part labels): scenelab's region
// growing in several settings side by side with pcl::RegionGrowing and pcl::RegionGrowingRGB at
// their tutorial settings. Prints a markdown table and writes it to build/segmentation_quality.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "scenelab/segmentation/quality.hpp"
#include "scenelab/segmentation/segmentation.hpp"
#include "segmentation/pcl_baselines.hpp"

namespace scenelab {
namespace {

const std::filesystem::path kMosd = "../shared/data/kinect/mosd-learn";

/// The learn<N>.pcd frames present (11 here: boxes, stacked boxes, occluded objects, cylinders),
/// by N. SCENELAB_MOSD_FRAMES=all runs all of them (the docs' table); otherwise every third
/// (learn0, 17, 28, 40) to keep CI's release pass short.
std::vector<int> frames() {
  std::vector<int> all;
  for (const auto& e : std::filesystem::directory_iterator(kMosd)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("learn", 0) == 0 && e.path().extension() == ".pcd")
      all.push_back(std::stoi(name.substr(5)));
  }
  std::sort(all.begin(), all.end());
  const char* env = std::getenv("SCENELAB_MOSD_FRAMES");
  if (env != nullptr && std::string(env) == "all") return all;
  std::vector<int> out;
  for (std::size_t k = 0; k < all.size(); k += 3) out.push_back(all[k]);
  return out;
}

struct Method {
  std::string name;
  std::function<std::vector<std::int32_t>(const Scene&)> run;
};

struct Sum {
  double ue = 0, os = 0, f1 = 0, pure = 0, unassigned = 0, segments = 0, truth = 0, seconds = 0;
  int n = 0;
};

std::vector<std::int32_t> ours(const Scene& s, const SegmentationParams& prm) {
  return segment_scene(s, prm).segment;
}

TEST(SlowMosdQuality, ScenelabVersusPclRegionGrowing) {
  ASSERT_TRUE(std::filesystem::exists(kMosd)) << "run from the repository root";
  SegmentationParams general;
  general.use_organized_fast_path = false;
  SegmentationParams paper_text;
  paper_text.distance_factor = 0.1;
  SegmentationParams no_curvature;
  no_curvature.curvature_threshold = kPaperCurvatureThreshold;
  SegmentationParams curvature_seeds;
  curvature_seeds.seed_order = SeedOrder::lowest_curvature;
  auto pcl_run = [](bool rgb) {
    return [rgb](const Scene& s) {
      pcl::PointCloud<pcl::PointXYZRGB>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZRGB>);
      std::vector<std::uint32_t> index;
      testing::to_pcl(s, *cloud, index);
      return rgb ? testing::pcl_region_growing_rgb(cloud, index, s.size())
                 : testing::pcl_region_growing(cloud, index, s.size());
    };
  };
  const std::vector<Method> methods = {
      {"scenelab defaults (organized path)", [](const Scene& s) { return ours(s, {}); }},
      {"scenelab general 3D path", [&](const Scene& s) { return ours(s, general); }},
      {"scenelab, lowest-curvature seeds",
       [&](const Scene& s) { return ours(s, curvature_seeds); }},
      {"scenelab, paper text 0.1 d", [&](const Scene& s) { return ours(s, paper_text); }},
      {"scenelab, no curvature test (paper rule)",
       [&](const Scene& s) { return ours(s, no_curvature); }},
      {"pcl::RegionGrowing (tutorial settings)", pcl_run(false)},
      {"pcl::RegionGrowingRGB (tutorial settings)", pcl_run(true)},
  };
  std::vector<Sum> sums(methods.size());
  for (int k : frames()) {
    const Scene s = testing::load_mosd(kMosd / ("learn" + std::to_string(k) + ".pcd"));
    ASSERT_EQ(s.size(), 640u * 480u);
    for (std::size_t m = 0; m < methods.size(); ++m) {
      const auto t0 = std::chrono::steady_clock::now();
      const std::vector<std::int32_t> seg = methods[m].run(s);
      const double sec =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::cerr << "learn" << k << " " << methods[m].name << " " << sec << " s\n";
      const SegmentationQuality q = evaluate_segmentation(s.label, seg, s.width, s.height);
      ASSERT_GT(q.points, 10000u);
      EXPECT_GE(q.under_segmentation_error, 0.0);
      EXPECT_LE(q.under_segmentation_error, 1.0);
      EXPECT_GE(q.boundary_f1, 0.0);
      EXPECT_LE(q.boundary_f1, 1.0);
      Sum& z = sums[m];
      z.ue += q.under_segmentation_error;
      z.os += q.over_segmentation_count;
      z.f1 += q.boundary_f1;
      z.pure += q.pure_point_fraction;
      z.unassigned += q.unassigned_fraction;
      z.segments += q.predicted_segments;
      z.truth += q.truth_segments;
      z.seconds += sec;
      ++z.n;
    }
  }
  std::ostringstream table;
  table << std::fixed << std::setprecision(3);
  table << "| method | under-seg. error | over-seg. count | boundary F1 | pure-point share | "
           "unassigned | segments (truth) | seconds/frame |\n|---|---|---|---|---|---|---|---|\n";
  for (std::size_t m = 0; m < methods.size(); ++m) {
    const Sum& z = sums[m];
    const double n = z.n;
    table << "| " << methods[m].name << " | " << z.ue / n << " | " << std::setprecision(1)
          << z.os / n << " | " << std::setprecision(3) << z.f1 / n << " | " << z.pure / n << " | "
          << z.unassigned / n << " | " << std::setprecision(1) << z.segments / n << " ("
          << z.truth / n << ") | " << std::setprecision(3) << z.seconds / n << " |\n";
  }
  table << "\nMeans over " << sums[0].n << " frames:";
  for (int k : frames()) table << " learn" << k;
  table << ".\n";
  std::cout << table.str();
  std::ofstream(std::filesystem::path(SCENELAB_BINARY_DIR) / "segmentation_quality.md")
      << table.str();
  // Regression guards for the defaults, set below the measured means in docs/segmentation.md.
  const Sum& d = sums[0];
  EXPECT_LT(d.ue / d.n, 0.08);
  EXPECT_GT(d.f1 / d.n, 0.6);
}

}  // namespace
}  // namespace scenelab
