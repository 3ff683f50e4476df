// The round-based absorption shared by both growth methods (src/segmentation/absorb_rounds.hpp):
// regions fill from their borders inward, one ring per round, each item taking the label of its
// best-scoring neighbour settled in an earlier round; scores at or above the limit never count.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "../../src/segmentation/absorb_rounds.hpp"

namespace scenelab {
namespace {

using detail::absorb_in_rounds;
using detail::kUnsettled;

/// A chain 0 - 1 - ... - (n-1).
struct Chain {
  int n;
  template <class F>
  void operator()(std::uint32_t c, F&& visit) const {
    if (c > 0) visit(c - 1);
    if (static_cast<int>(c) + 1 < n) visit(c + 1);
  }
};

TEST(AbsorbRounds, FillsFromBothEndsOneRingPerRound) {
  std::vector<std::int32_t> label{7, -1, -1, -1, -1, 9};
  std::vector<int> settled(6, kUnsettled);
  settled[0] = settled[5] = 0;
  int round = 0;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> log;
  const std::size_t n = absorb_in_rounds(
      {1, 2, 3, 4}, label, settled, round, 10.0f, Chain{6},
      [](std::uint32_t, std::uint32_t) { return 1.0f; },
      [&](std::uint32_t c, std::uint32_t q) { log.emplace_back(c, q); });
  EXPECT_EQ(n, 4u);
  EXPECT_EQ(label, (std::vector<std::int32_t>{7, 7, 7, 9, 9, 9}));
  EXPECT_EQ(settled, (std::vector<int>{0, 1, 2, 2, 1, 0}));
  EXPECT_EQ(round, 2);  // no unsettled neighbour is left after the second round
  ASSERT_EQ(log.size(), 4u);
  EXPECT_EQ(log[0], std::make_pair(1u, 0u));
  EXPECT_EQ(log[1], std::make_pair(4u, 5u));
}

TEST(AbsorbRounds, LowestScoreWinsAndTheLimitHolds) {
  // Item 1 between settled 0 (score 2) and settled 2 (score 1): it takes 2's label.
  std::vector<std::int32_t> label{3, -1, 4};
  std::vector<int> settled{0, kUnsettled, 0};
  int round = 0;
  auto score = [](std::uint32_t, std::uint32_t q) { return q == 0 ? 2.0f : 1.0f; };
  auto nothing = [](std::uint32_t, std::uint32_t) {};
  EXPECT_EQ(absorb_in_rounds({1}, label, settled, round, 10.0f, Chain{3}, score, nothing), 1u);
  EXPECT_EQ(label[1], 4);
  // With the limit at 1 no neighbour qualifies (scores must be below it): nothing changes.
  std::vector<std::int32_t> label2{3, -1, 4};
  std::vector<int> settled2{0, kUnsettled, 0};
  int round2 = 0;
  EXPECT_EQ(absorb_in_rounds({1}, label2, settled2, round2, 1.0f, Chain{3}, score, nothing), 0u);
  EXPECT_EQ(label2[1], -1);
  EXPECT_EQ(settled2[1], kUnsettled);
}

TEST(AbsorbRounds, LaterCallsSeeEarlierSettlementsAsOlder) {
  // First call: nothing qualifies for item 2 (limit), item 1 settles in round 1. Second call
  // with the same round counter: item 2 may join item 1 at once.
  std::vector<std::int32_t> label{5, -1, -1};
  std::vector<int> settled{0, kUnsettled, kUnsettled};
  int round = 0;
  auto nothing = [](std::uint32_t, std::uint32_t) {};
  auto strict = [](std::uint32_t c, std::uint32_t) { return c == 2 ? 5.0f : 0.0f; };
  EXPECT_EQ(absorb_in_rounds({1, 2}, label, settled, round, 1.0f, Chain{3}, strict, nothing), 1u);
  EXPECT_EQ(settled[2], kUnsettled);
  const int before = round;
  EXPECT_EQ(absorb_in_rounds({2}, label, settled, round, 10.0f, Chain{3}, strict, nothing), 1u);
  EXPECT_EQ(label[2], 5);
  EXPECT_GT(settled[2], before);
}

}  // namespace
}  // namespace scenelab
