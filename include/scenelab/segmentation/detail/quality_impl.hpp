// Inline definitions for quality.hpp.
#pragma once

#include <algorithm>
#include <string>
#include <unordered_map>

#include "scenelab/core/error.hpp"
#include "scenelab/core/scene.hpp"

namespace scenelab {

inline SegmentationQuality evaluate_segmentation(const std::vector<std::int32_t>& truth,
                                                 const std::vector<std::int32_t>& predicted,
                                                 int width, int height,
                                                 const QualityParams& params) {
  if (truth.size() != predicted.size())
    throw InvalidArgument("truth has " + std::to_string(truth.size()) + " entries, predicted " +
                              std::to_string(predicted.size()),
                          "evaluate_segmentation");
  const bool organized = width > 0 && height > 0;
  if (organized &&
      static_cast<std::size_t>(width) * static_cast<std::size_t>(height) != truth.size())
    throw InvalidArgument("width*height does not match the point count", "evaluate_segmentation");
  SegmentationQuality q;
  // Dense ids for truth parts and predicted segments.
  std::unordered_map<std::int32_t, int> truth_id, pred_id;
  std::vector<int> t_of(truth.size(), -1), p_of(truth.size(), -1);
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (truth[i] == kNone) continue;
    ++q.points;
    t_of[i] = truth_id.emplace(truth[i], static_cast<int>(truth_id.size())).first->second;
    if (predicted[i] != kNone)
      p_of[i] = pred_id.emplace(predicted[i], static_cast<int>(pred_id.size())).first->second;
  }
  q.truth_segments = static_cast<int>(truth_id.size());
  q.predicted_segments = static_cast<int>(pred_id.size());
  if (q.points == 0) return q;
  const std::size_t nt = truth_id.size(), np = pred_id.size();
  std::unordered_map<std::uint64_t, std::size_t> overlap;  // (p, t) -> count
  std::vector<std::size_t> p_size(np, 0);
  std::size_t unassigned = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (t_of[i] < 0) continue;
    if (p_of[i] < 0) {
      ++unassigned;
      continue;
    }
    ++p_size[static_cast<std::size_t>(p_of[i])];
    ++overlap[(static_cast<std::uint64_t>(p_of[i]) << 32) | static_cast<std::uint32_t>(t_of[i])];
  }
  double ue = 0.0;
  std::vector<std::size_t> majority_count(np, 0);
  std::vector<int> majority(np, -1);
  for (const auto& [key, c] : overlap) {
    const std::size_t p = key >> 32, t = key & 0xffffffffu;
    ue += static_cast<double>(std::min(c, p_size[p] - c));
    if (c > majority_count[p] || (c == majority_count[p] && static_cast<int>(t) < majority[p])) {
      majority_count[p] = c;
      majority[p] = static_cast<int>(t);
    }
  }
  const double n = static_cast<double>(q.points);
  q.under_segmentation_error = ue / n;
  std::vector<int> n_g(nt, 0);
  std::size_t pure = 0;
  for (std::size_t p = 0; p < np; ++p) {
    ++n_g[static_cast<std::size_t>(majority[p])];
    if (static_cast<double>(majority_count[p]) >= params.purity * static_cast<double>(p_size[p]))
      pure += p_size[p];
  }
  for (std::size_t t = 0; t < nt; ++t) {
    q.over_segmentation_count += std::max(0, n_g[t] - 1);
    q.missed_truth_segments += n_g[t] == 0 ? 1 : 0;
  }
  q.pure_point_fraction = static_cast<double>(pure) / n;
  q.unassigned_fraction = static_cast<double>(unassigned) / n;
  if (!organized) return q;
  // Boundary maps over E.
  const std::size_t total = truth.size();
  std::vector<std::uint8_t> tb(total, 0), pb(total, 0);
  auto mark = [&](std::size_t a, std::size_t b) {
    if (t_of[a] < 0 || t_of[b] < 0) return;
    if (t_of[a] != t_of[b]) tb[a] = tb[b] = 1;
    if (p_of[a] != p_of[b]) pb[a] = pb[b] = 1;
  };
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * width + u;
      if (u + 1 < width) mark(i, i + 1);
      if (v + 1 < height) mark(i, i + static_cast<std::size_t>(width));
    }
  const int r = std::max(0, params.boundary_tolerance);
  auto dilate = [&](const std::vector<std::uint8_t>& in) {
    std::vector<std::uint8_t> rows(total, 0), out(total, 0);
    for (int v = 0; v < height; ++v)
      for (int u = 0; u < width; ++u) {
        std::uint8_t any = 0;
        for (int du = std::max(0, u - r); du <= std::min(width - 1, u + r) && !any; ++du)
          any = in[static_cast<std::size_t>(v) * width + du];
        rows[static_cast<std::size_t>(v) * width + u] = any;
      }
    for (int v = 0; v < height; ++v)
      for (int u = 0; u < width; ++u) {
        std::uint8_t any = 0;
        for (int dv = std::max(0, v - r); dv <= std::min(height - 1, v + r) && !any; ++dv)
          any = rows[static_cast<std::size_t>(dv) * width + u];
        out[static_cast<std::size_t>(v) * width + u] = any;
      }
    return out;
  };
  const std::vector<std::uint8_t> tbd = dilate(tb), pbd = dilate(pb);
  std::size_t t_count = 0, t_hit = 0, p_count = 0, p_hit = 0;
  for (std::size_t i = 0; i < total; ++i) {
    if (tb[i]) {
      ++t_count;
      t_hit += pbd[i];
    }
    if (pb[i]) {
      ++p_count;
      p_hit += tbd[i];
    }
  }
  q.boundary_recall = t_count ? static_cast<double>(t_hit) / t_count : 1.0;
  q.boundary_precision = p_count ? static_cast<double>(p_hit) / p_count : 1.0;
  const double s = q.boundary_precision + q.boundary_recall;
  q.boundary_f1 = s > 0.0 ? 2.0 * q.boundary_precision * q.boundary_recall / s : 0.0;
  return q;
}

}  // namespace scenelab
