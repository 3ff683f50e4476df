// Tests of the step-following partition of the region split (SegmentationParams::
// voxel_split_cut_smoothness, session 6, s6-cut): a floor made of a flat plane and, 8 mm above it
// across a gentle ramp, a second plane that tilts up 3 cm/m away from the step. With the default
// two-means partition the region stays whole (the guards refuse its partition); with the minimum
// cut of the two planes' distances it is split at the step. A flat and a curved surface stay
// whole with the cut; the output is deterministic and thread-independent; the parameter is
// validated.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "scenelab/segmentation/segmentation.hpp"

namespace scenelab {
namespace {

float noise(std::uint64_t i, float a) {
  std::uint64_t z = i * 0x2545F4914F6CDD1Dull + 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return a * (2.0f * static_cast<float>(z >> 11) / static_cast<float>(1ull << 53) - 1.0f);
}

/// A 1.2 m x 0.6 m grey surface (points every 5 mm) of height z(x), noise +-1 mm, seen from 2 m.
template <class Height>
Scene surface(Height z) {
  Scene s;
  s.sensor_origin = Eigen::Vector3d(0.6, 0.3, 2.0);
  std::uint64_t k = 0;
  for (int i = 0; i < 240; ++i)
    for (int j = 0; j < 120; ++j, ++k) {
      const float x = 0.0025f + 0.005f * static_cast<float>(i);
      const float y = 0.0025f + 0.005f * static_cast<float>(j);
      s.xyz.emplace_back(x, y, z(x) + noise(k, 0.001f));
      s.rgb.push_back(Rgb{128, 128, 128});
    }
  return s;
}

/// Flat for x < 0.57 m; a ramp to `step` at x = 0.63 m; beyond, a plane rising by `slope` per
/// metre of x.
float tilted_step(float x, float step, float slope) {
  const float ramp = step * std::clamp((x - 0.57f) / 0.06f, 0.0f, 1.0f);
  return ramp + slope * std::max(0.0f, x - 0.63f);
}

/// The largest segment's share of the points with x in [x0, x1) (and that segment).
double majority_share(const Scene& s, const Segmentation& seg, float x0, float x1,
                      std::int32_t& label) {
  std::vector<int> count(static_cast<std::size_t>(seg.num_segments), 0);
  int total = 0;
  for (std::size_t p = 0; p < s.size(); ++p)
    if (s.xyz[p].x() >= x0 && s.xyz[p].x() < x1) {
      ++count[static_cast<std::size_t>(seg.segment[p])];
      ++total;
    }
  const auto it = std::max_element(count.begin(), count.end());
  label = static_cast<std::int32_t>(it - count.begin());
  return total > 0 ? static_cast<double>(*it) / total : 0.0;
}

TEST(VoxelRegionSplitCut, TiltedSecondPlaneIsSplitByTheCutOnly) {
  // The second plane rises 3 cm per metre (1.7 degrees): 8 mm above the first at the step, 25 mm
  // at the far end.
  const Scene s = surface([](float x) { return tilted_step(x, 0.008f, 0.03f); });
  SegmentationParams prm = SegmentationParams::fused_scene();
  EXPECT_EQ(prm.voxel_split_cut_smoothness, 0.0);  // off by default
  const Segmentation two_means = segment_scene(s, prm);
  EXPECT_EQ(two_means.num_segments, 1);
  prm.voxel_split_cut_smoothness = 0.5;
  const Segmentation cut = segment_scene(s, prm);
  std::int32_t low = kNone, high = kNone;
  EXPECT_GT(majority_share(s, cut, 0.0f, 0.54f, low), 0.98);
  EXPECT_GT(majority_share(s, cut, 0.66f, 1.2f, high), 0.98);
  EXPECT_NE(low, high);
  EXPECT_GE(cut.num_segments, 2);
  EXPECT_LE(cut.num_segments, 3);
  // Without the split at all the region is one segment (the growth crosses the ramp).
  prm.voxel_split_step = 0.0;
  EXPECT_EQ(segment_scene(s, prm).num_segments, 1);
}

TEST(VoxelRegionSplitCut, FlatAndCurvedSurfacesAreNotSplit) {
  SegmentationParams prm = SegmentationParams::fused_scene();
  prm.voxel_split_cut_smoothness = 0.5;
  const Scene flat = surface([](float) { return 0.0f; });
  EXPECT_EQ(segment_scene(flat, prm).num_segments, 1);
  // A cylinder of radius 2 m (90 mm of sagitta over the 1.2 m).
  const Scene arc = surface([](float x) {
    const float u = x - 0.6f;
    return std::sqrt(4.0f - u * u) - 2.0f;
  });
  EXPECT_EQ(segment_scene(arc, prm).num_segments, 1);
}

TEST(VoxelRegionSplitCut, DeterministicAndThreadIndependent) {
  const Scene s = surface([](float x) { return tilted_step(x, 0.008f, 0.03f); });
  SegmentationParams prm = SegmentationParams::fused_scene();
  prm.voxel_split_cut_smoothness = 0.5;
  prm.threads = 1;
  const Segmentation a = segment_scene(s, prm);
  const Segmentation b = segment_scene(s, prm);
  prm.threads = 2;
  const Segmentation c = segment_scene(s, prm);
  EXPECT_EQ(a.segment, b.segment);
  EXPECT_EQ(a.segment, c.segment);
  EXPECT_GE(a.num_segments, 2);
}

TEST(VoxelRegionSplitCut, BadParameter) {
  const Scene s = surface([](float) { return 0.0f; });
  SegmentationParams prm = SegmentationParams::fused_scene();
  prm.voxel_split_cut_smoothness = -0.1;
  EXPECT_THROW(segment_scene(s, prm), InvalidArgument);
  prm.voxel_split_cut_smoothness = 101.0;
  EXPECT_THROW(segment_scene(s, prm), InvalidArgument);
  prm.voxel_split_cut_smoothness = std::nan("");
  EXPECT_THROW(segment_scene(s, prm), InvalidArgument);
}

}  // namespace
}  // namespace scenelab
