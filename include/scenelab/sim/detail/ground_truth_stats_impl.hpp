// Inline definitions for ground_truth_stats.hpp.
#pragma once

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

#include "scenelab/core/error.hpp"

namespace scenelab::sim {

inline SegmentShape segment_shape(const std::vector<Eigen::Vector3d>& points,
                                  const Eigen::Vector3d& camera) {
  if (points.size() < 3)
    throw InvalidArgument("a segment needs at least 3 points, got " + std::to_string(points.size()),
                          "segment_shape");
  SegmentShape s;
  s.points = points.size();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double zmin = std::numeric_limits<double>::infinity(), zmax = -zmin;
  for (const auto& p : points) {
    mean += p;
    zmin = std::min(zmin, p.z());
    zmax = std::max(zmax, p.z());
  }
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector3d d = p - mean;
    scatter += d * d.transpose();
  }
  scatter /= static_cast<double>(points.size());
  s.centroid_z = mean.z();
  s.z_extent = zmax - zmin;
  // Horizontal extent along the principal axis of the xy projection.
  const Eigen::Matrix2d xy = scatter.topLeftCorner<2, 2>();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig2(xy);
  const Eigen::Vector2d axis = eig2.eigenvectors().col(1);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const auto& p : points) {
    const double t = axis.dot(p.head<2>());
    lo = std::min(lo, t);
    hi = std::max(hi, t);
  }
  s.horizontal_extent = hi - lo;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig3(scatter);
  Eigen::Vector3d n = eig3.eigenvectors().col(0);
  if ((mean - camera).dot(n) > 0.0) n = -n;
  s.normal_z = n.z();
  return s;
}

inline std::vector<SegmentShape> ground_truth_shapes(const Scene& scene, GroupBy group,
                                                     std::size_t min_points) {
  scene.check_consistent();
  if (!scene.has_labels()) throw InvalidArgument("scene has no labels", "ground_truth_shapes");
  if (group == GroupBy::kSegment && !scene.has_segments())
    throw InvalidArgument("scene has no segments", "ground_truth_shapes");
  if (group == GroupBy::kInstanceLabel && !scene.has_instances())
    throw InvalidArgument("scene has no instances", "ground_truth_shapes");
  struct Acc {
    std::vector<Eigen::Vector3d> points;
    Eigen::Vector3d camera_sum = Eigen::Vector3d::Zero();
    std::map<std::int32_t, std::size_t> labels, instances;
    std::int32_t segment = kNone;
  };
  std::map<std::pair<std::int32_t, std::int32_t>, Acc> groups;
  for (std::size_t i = 0; i < scene.size(); ++i) {
    if (scene.label[i] == kNone || !scene.xyz[i].allFinite()) continue;
    const auto key = group == GroupBy::kSegment ? std::make_pair(scene.segment[i], std::int32_t{0})
                                                : std::make_pair(scene.instance[i], scene.label[i]);
    Acc& a = groups[key];
    a.points.push_back(scene.xyz[i].cast<double>());
    if (scene.has_views() && scene.view[i] != kNone)
      a.camera_sum += scene.views[static_cast<std::size_t>(scene.view[i])].pose.translation();
    else
      a.camera_sum += scene.sensor_origin;
    ++a.labels[scene.label[i]];
    if (scene.has_instances()) ++a.instances[scene.instance[i]];
    if (group == GroupBy::kSegment) a.segment = scene.segment[i];
  }
  auto majority = [](const std::map<std::int32_t, std::size_t>& m) {
    std::int32_t best = kNone;
    std::size_t count = 0;
    for (const auto& [k, c] : m)
      if (c > count) best = k, count = c;
    return best;
  };
  std::vector<SegmentShape> out;
  for (auto& [key, a] : groups) {
    if (a.points.size() < std::max<std::size_t>(min_points, 3)) continue;
    SegmentShape s = segment_shape(a.points, a.camera_sum / static_cast<double>(a.points.size()));
    s.segment = a.segment;
    s.label = majority(a.labels);
    s.instance = majority(a.instances);
    out.push_back(s);
  }
  return out;
}

inline double quantile(std::vector<double> values, double q) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double pos = std::clamp(q, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(pos));
  const double f = pos - static_cast<double>(i);
  if (i + 1 >= values.size()) return values.back();
  return values[i] * (1.0 - f) + values[i + 1] * f;
}

}  // namespace scenelab::sim
