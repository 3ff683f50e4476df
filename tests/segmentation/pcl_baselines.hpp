// PCL baselines for the comparison test and the benchmarks ONLY (never the library), plus loading
// a mOSD frame (io's reader); the baselines are pcl::NormalEstimationOMP + pcl::RegionGrowing /
// RegionGrowingRGB at the settings of PCL's own tutorials, returning a per-point segment id (kNone:
// unassigned).
#pragma once

#include <pcl/features/normal_3d_omp.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/region_growing.h>
#include <pcl/segmentation/region_growing_rgb.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "scenelab/core/error.hpp"
#include "scenelab/core/scene.hpp"
#include "scenelab/io/point_cloud.hpp"

namespace scenelab::testing {

/// A mOSD frame (FIELDS label x y z rgba, organized) read by io's reader, with the part label
/// 0 (invalid) turned into kNone so that it is left out of the quality figures.
inline Scene load_mosd(const std::filesystem::path& path) {
  Scene s = read_point_cloud(path);
  for (std::size_t i = 0; i < s.label.size(); ++i)
    if (s.label[i] == 0 || !s.xyz[i].allFinite()) s.label[i] = kNone;
  return s;
}

/// The valid points of a Scene as a PCL cloud plus their scene indices.
inline void to_pcl(const Scene& s, pcl::PointCloud<pcl::PointXYZRGB>& cloud,
                   std::vector<std::uint32_t>& index) {
  cloud.clear();
  index.clear();
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!s.xyz[i].allFinite()) continue;
    pcl::PointXYZRGB p;
    p.x = s.xyz[i].x();
    p.y = s.xyz[i].y();
    p.z = s.xyz[i].z();
    if (s.has_rgb()) {
      p.r = s.rgb[i][0];
      p.g = s.rgb[i][1];
      p.b = s.rgb[i][2];
    }
    cloud.push_back(p);
    index.push_back(static_cast<std::uint32_t>(i));
  }
  cloud.width = static_cast<std::uint32_t>(cloud.size());
  cloud.height = 1;
  cloud.is_dense = true;
}

inline std::vector<std::int32_t> to_labels(const std::vector<pcl::PointIndices>& clusters,
                                           const std::vector<std::uint32_t>& index, std::size_t n) {
  std::vector<std::int32_t> out(n, kNone);
  for (std::size_t c = 0; c < clusters.size(); ++c)
    for (int k : clusters[c].indices)
      out[index[static_cast<std::size_t>(k)]] = static_cast<std::int32_t>(c);
  return out;
}

/// pcl::NormalEstimationOMP (KSearch 50) + pcl::RegionGrowing at the settings of PCL's region
/// growing tutorial: min cluster 50, max 1e6, 30 neighbours, smoothness 3 degrees, curvature 1.
inline std::vector<std::int32_t> pcl_region_growing(
    const pcl::PointCloud<pcl::PointXYZRGB>::Ptr& cloud, const std::vector<std::uint32_t>& index,
    std::size_t n, int threads = 2) {
  auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZRGB>>();
  pcl::PointCloud<pcl::Normal>::Ptr normals(new pcl::PointCloud<pcl::Normal>);
  pcl::NormalEstimationOMP<pcl::PointXYZRGB, pcl::Normal> ne(threads);
  ne.setSearchMethod(tree);
  ne.setInputCloud(cloud);
  ne.setKSearch(50);
  ne.compute(*normals);
  pcl::RegionGrowing<pcl::PointXYZRGB, pcl::Normal> reg;
  reg.setMinClusterSize(50);
  reg.setMaxClusterSize(1000000);
  reg.setSearchMethod(tree);
  reg.setNumberOfNeighbours(30);
  reg.setInputCloud(cloud);
  reg.setInputNormals(normals);
  reg.setSmoothnessThreshold(static_cast<float>(3.0 / 180.0 * M_PI));
  reg.setCurvatureThreshold(1.0);
  std::vector<pcl::PointIndices> clusters;
  reg.extract(clusters);
  return to_labels(clusters, index, n);
}

/// pcl::RegionGrowingRGB at the settings of PCL's colour-based region growing tutorial:
/// distance 10, point colour 6, region colour 5, min cluster 600 (no normals).
inline std::vector<std::int32_t> pcl_region_growing_rgb(
    const pcl::PointCloud<pcl::PointXYZRGB>::Ptr& cloud, const std::vector<std::uint32_t>& index,
    std::size_t n) {
  auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZRGB>>();
  pcl::RegionGrowingRGB<pcl::PointXYZRGB> reg;
  reg.setInputCloud(cloud);
  reg.setSearchMethod(tree);
  reg.setDistanceThreshold(10);
  reg.setPointColorThreshold(6);
  reg.setRegionColorThreshold(5);
  reg.setMinClusterSize(600);
  std::vector<pcl::PointIndices> clusters;
  reg.extract(clusters);
  return to_labels(clusters, index, n);
}

}  // namespace scenelab::testing
