// A tiny fork-join helper for segmentation/: runs a function over contiguous chunks of an index
// range on a few std::threads. Results must not depend on the split (each index is written by
// exactly one chunk), so the output is the same for any thread count.
#pragma once

#include <algorithm>
#include <cstddef>
#include <thread>
#include <vector>

namespace scenelab::detail {

/// Runs f(begin, end) over [0, n) split into `threads` contiguous chunks of at least `grain`.
template <class F>
void parallel_for(std::size_t n, int threads, std::size_t grain, F&& f) {
  const std::size_t t = std::max<std::size_t>(
      1, std::min<std::size_t>(static_cast<std::size_t>(threads), n / grain + 1));
  if (t == 1) {
    f(std::size_t{0}, n);
    return;
  }
  std::vector<std::thread> pool;
  const std::size_t chunk = (n + t - 1) / t;
  for (std::size_t k = 1; k < t; ++k) {
    const std::size_t b = std::min(n, k * chunk), e = std::min(n, (k + 1) * chunk);
    pool.emplace_back([&f, b, e] { f(b, e); });
  }
  f(std::size_t{0}, std::min(n, chunk));
  for (auto& th : pool) th.join();
}

}  // namespace scenelab::detail
