// Round-based absorption of unsettled items (points or voxels of small segments) into the labels
// of their settled neighbours, shared by both growth methods: the points method scores a
// neighbour by squared distance, the voxel method by plane distance and colour
// (docs/segmentation.md).
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

namespace scenelab::detail {

/// settled_round value of an item that has not been settled.
inline constexpr int kUnsettled = std::numeric_limits<int>::max();

/// Round k settles every unsettled candidate c that has a neighbour q settled before round k
/// (settled_round[q] < k) with score(c, q) < max_score: c takes label[q] of the neighbour with
/// the lowest score (the first one met on ties), and on_settle(c, q) is called. The candidates
/// of the next round are the unsettled neighbours of the items settled in this round (sorted),
/// so a region fills from its border inward; rounds go on until one settles nothing.
/// for_each_neighbour(c, f) calls f(q) for every neighbour q of c (a symmetric relation).
/// `round` is the last round used so far (0 at first); it is advanced so that later calls with
/// the same settled_round see earlier settlements as older. Returns the number of items settled.
template <class ForEachNeighbour, class Score, class OnSettle>
std::size_t absorb_in_rounds(std::vector<std::uint32_t> candidates,
                             std::vector<std::int32_t>& label, std::vector<int>& settled_round,
                             int& round, float max_score, ForEachNeighbour&& for_each_neighbour,
                             Score&& score, OnSettle&& on_settle) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> found;  // (item, neighbour it joins)
  std::vector<std::uint32_t> next;
  std::vector<int> stamp;
  std::size_t settled = 0;
  while (!candidates.empty()) {
    ++round;
    found.clear();
    for (std::uint32_t c : candidates) {
      if (settled_round[c] != kUnsettled) continue;
      float best = max_score;
      std::uint32_t best_q = c;
      for_each_neighbour(c, [&](std::uint32_t q) {
        if (settled_round[q] >= round) return;
        const float s = score(c, q);
        if (s < best) {
          best = s;
          best_q = q;
        }
      });
      if (best_q != c) found.emplace_back(c, best_q);
    }
    if (found.empty()) break;
    for (const auto& [c, q] : found) {
      label[c] = label[q];
      settled_round[c] = round;
      on_settle(c, q);
    }
    settled += found.size();
    if (stamp.size() < settled_round.size()) stamp.assign(settled_round.size(), 0);
    next.clear();
    for (const auto& [c, q] : found)
      for_each_neighbour(c, [&](std::uint32_t t) {
        if (settled_round[t] != kUnsettled || stamp[t] == round) return;
        stamp[t] = round;
        next.push_back(t);
      });
    std::sort(next.begin(), next.end());
    candidates.swap(next);
  }
  return settled;
}

}  // namespace scenelab::detail
