// A small job runner shared by the experiment code (private to src/eval): runs job(0..jobs-1)
// on a few std::threads, each job once. Jobs write their results by index, so the outcome does
// not depend on the schedule.
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <thread>
#include <vector>

namespace scenelab::detail {

// Runs job(0..jobs-1) on `threads` threads (the caller's included); the first exception stops
// the remaining jobs and is rethrown after every thread has joined.
template <typename Job>
void run_jobs(int jobs, int threads, const Job& job) {
  threads = std::max(1, std::min(threads, jobs));
  std::atomic<int> next{0};
  std::vector<std::exception_ptr> errors(static_cast<std::size_t>(threads));
  auto worker = [&](int t) {
    try {
      for (int j = next++; j < jobs; j = next++) job(j);
    } catch (...) {
      errors[static_cast<std::size_t>(t)] = std::current_exception();
      next = jobs;
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker, t);
  worker(0);
  for (auto& th : pool) th.join();
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace scenelab::detail
