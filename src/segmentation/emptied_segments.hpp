// The voxel method's last step (docs/segmentation.md, step 7, "emptied segments"): the border
// points move single points between segments, and a segment whose voxels all lie at borders can
// keep only a handful of its points, or one. Such a remnant is not a segment a robot should get.
#pragma once

#include <algorithm>
#include <cstdint>
#include <map>
#include <utility>
#include <vector>

namespace scenelab::detail {

/// `whole[p]` is the segment of point p's voxel (segments made of whole voxels), `rank[p]` its
/// segment after the points moved (both kNone = -1 for invalid points; ids below num_ranks). A
/// segment is emptied when the moves took it below `min_size` points: it holds fewer than that
/// and fewer than its voxels hold (a small segment that lost nothing, or gained as much as it
/// lost, stays as the small-segment policy kept it). Its remaining points go to the segment that
/// took most of its points (the lower id on ties), following a chain of emptied segments to its
/// end; in a cycle of emptied segments the lowest id keeps its points (even below `min_size`) and
/// the others go into it. Returns how many segments gave their points away.
inline int absorb_emptied_segments(const std::vector<std::int32_t>& whole, int num_ranks,
                                   int min_size, std::vector<std::int32_t>& rank) {
  const auto nr = static_cast<std::size_t>(std::max(num_ranks, 0));
  std::vector<std::int64_t> before(nr, 0), after(nr, 0);
  for (std::size_t p = 0; p < whole.size(); ++p) {
    if (whole[p] >= 0) ++before[static_cast<std::size_t>(whole[p])];
    if (rank[p] >= 0) ++after[static_cast<std::size_t>(rank[p])];
  }
  const auto emptied = [&](std::size_t r) { return after[r] < min_size && after[r] < before[r]; };
  std::vector<std::int32_t> to(nr, -1);
  bool any = false;
  for (std::size_t r = 0; r < nr && !any; ++r) any = emptied(r);
  if (!any) return 0;
  // Points moved out of each emptied segment, by the segment they went to.
  std::map<std::pair<std::int32_t, std::int32_t>, std::int64_t> moved;
  for (std::size_t p = 0; p < whole.size(); ++p) {
    const std::int32_t from = whole[p], into = rank[p];
    if (from < 0 || into < 0 || from == into || !emptied(static_cast<std::size_t>(from))) continue;
    ++moved[{from, into}];
  }
  std::vector<std::int64_t> best(nr, 0);
  for (const auto& [key, count] : moved) {  // ordered by (from, into): ties keep the lower id
    const auto from = static_cast<std::size_t>(key.first);
    if (count > best[from]) {
      best[from] = count;
      to[from] = key.second;
    }
  }
  // The receivers form a graph of out-degree one: in each cycle the lowest id keeps its points
  // (a path is walked until it meets a segment seen before; a cycle is closed on this path).
  std::vector<std::uint8_t> state(nr, 0);  // 0 unseen, 1 on the current path, 2 done
  std::vector<std::size_t> path;
  for (std::size_t r = 0; r < nr; ++r) {
    if (state[r] != 0) continue;
    path.clear();
    std::size_t x = r;
    while (state[x] == 0 && to[x] >= 0) {
      state[x] = 1;
      path.push_back(x);
      x = static_cast<std::size_t>(to[x]);
    }
    if (state[x] == 1) {  // x lies on this path: the cycle runs from x to the path's end
      const auto from = std::find(path.begin(), path.end(), x);
      to[*std::min_element(from, path.end())] = -1;
    }
    for (std::size_t y : path) state[y] = 2;
    state[r] = 2;
  }
  // Now every chain ends in a segment that keeps its points: each receiver is that end.
  int n = 0;
  for (std::size_t r = 0; r < nr; ++r) {
    if (to[r] < 0) continue;
    std::int32_t end = to[r];
    while (to[static_cast<std::size_t>(end)] >= 0) end = to[static_cast<std::size_t>(end)];
    to[r] = end;
    ++n;
  }
  for (std::int32_t& r : rank)
    if (r >= 0 && to[static_cast<std::size_t>(r)] >= 0) r = to[static_cast<std::size_t>(r)];
  return n;
}

}  // namespace scenelab::detail
