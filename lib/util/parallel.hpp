// A parallel loop for the torch-free fillers (private; not installed): fn(i) for every i in
// [0, n) on up to `threads` threads (0 = one per core), each taking the next index in turn. The
// calling thread works too. The first exception thrown by fn is rethrown after every thread has
// stopped; indices not started by then are skipped. fn must be safe to call concurrently.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "work_sharing.hpp"

namespace ban::detail {

inline std::size_t thread_count(std::size_t wanted, std::size_t n) {
  std::size_t t = wanted ? wanted : std::max<std::size_t>(1, std::thread::hardware_concurrency());
  return std::max<std::size_t>(1, std::min(t, n));
}

// With lend = true, a thread that finds no index left lends itself (work_sharing.hpp) to any
// job shared by the fn(i) still running, until every fn(i) has returned.
template <typename Fn>
void parallel_for(std::size_t n, std::size_t threads, Fn&& fn, bool lend = false) {
  const std::size_t T = thread_count(threads, n);
  if (T <= 1) {
    std::optional<LendingWorker> mark;  // one thread asked for: no job here starts helpers
    if (lend) mark.emplace();
    for (std::size_t i = 0; i < n; ++i) fn(i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::atomic<std::size_t> finished{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&] {
    std::optional<LendingWorker> mark;
    if (lend) mark.emplace();
    for (std::size_t i; !failed.load() && (i = next.fetch_add(1)) < n;) {
      try {
        fn(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        failed = true;
      }
      if (lend && (++finished == n || failed.load())) wake_lenders();
    }
    if (lend) lend_until([&] { return finished.load() == n || failed.load(); });
  };
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < T; ++t) pool.emplace_back(work);
  work();
  for (std::thread& th : pool) th.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace ban::detail
