// Lending idle threads to a shared job (lib/util/work_sharing.hpp) and parallel_for's lend mode:
// every piece runs exactly once, a lent thread really runs pieces, errors reach the owner.
#include <catch2/catch.hpp>
#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "../lib/util/parallel.hpp"
#include "../lib/util/work_sharing.hpp"

namespace {

using namespace std::chrono_literals;

// A job of `pieces` pieces; the first piece the owner takes waits (up to 10 s) until a second
// thread has entered the loop, so a lender that never comes fails the test instead of passing
// by luck.
struct PieceJob {
  explicit PieceJob(std::size_t pieces) : runs(pieces) {
    for (auto& r : runs) r = 0;
  }
  std::vector<std::atomic<int>> runs;
  std::atomic<std::size_t> next{0};
  std::atomic<int> inside{0};
  std::mutex mutex;
  std::set<std::thread::id> threads;

  void loop(bool wait_for_company) {
    ++inside;
    {
      std::lock_guard<std::mutex> lock(mutex);
      threads.insert(std::this_thread::get_id());
    }
    for (std::size_t i; (i = next.fetch_add(1)) < runs.size();) {
      if (i == 0 && wait_for_company) {
        const auto deadline = std::chrono::steady_clock::now() + 10s;
        while (inside.load() < 2 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(1ms);
      }
      ++runs[i];
      std::this_thread::sleep_for(100us);
    }
    --inside;
  }
};

}  // namespace

TEST_CASE("share with nobody lending runs the whole loop on the caller") {
  PieceJob job(50);
  ban::detail::share([&] { job.loop(false); });
  for (const auto& r : job.runs) CHECK(r.load() == 1);
  CHECK(job.threads.size() == 1);
}

TEST_CASE("a thread out of items lends itself to the item that shares its work") {
  PieceJob job(400);
  std::thread::id owner;
  ban::detail::parallel_for(
      2, 2,
      [&](std::size_t i) {
        if (i != 0) return;  // item 1 ends at once: its thread lends itself to item 0
        owner = std::this_thread::get_id();
        ban::detail::share([&] { job.loop(std::this_thread::get_id() == owner); });
      },
      /*lend=*/true);
  for (const auto& r : job.runs) CHECK(r.load() == 1);
  CHECK(job.threads.size() == 2);
}

TEST_CASE("without lend, parallel_for's idle thread does not take shared work") {
  PieceJob job(100);
  ban::detail::parallel_for(2, 2, [&](std::size_t i) {
    if (i == 0) ban::detail::share([&] { job.loop(false); });
  });
  for (const auto& r : job.runs) CHECK(r.load() == 1);
  CHECK(job.threads.size() == 1);
}

TEST_CASE("an exception thrown in a lent thread reaches the owner of the shared job") {
  std::atomic<int> entered{0};
  std::atomic<bool> lender_threw{false};
  std::thread::id owner;
  auto run = [&] {
    ban::detail::parallel_for(
        2, 2,
        [&](std::size_t i) {
          if (i != 0) return;
          owner = std::this_thread::get_id();
          ban::detail::share([&] {
            ++entered;
            if (std::this_thread::get_id() != owner) {
              lender_threw = true;
              throw std::runtime_error("lent piece failed");
            }
            const auto deadline = std::chrono::steady_clock::now() + 10s;
            while (!lender_threw.load() && std::chrono::steady_clock::now() < deadline)
              std::this_thread::sleep_for(1ms);
          });
        },
        /*lend=*/true);
  };
  CHECK_THROWS_WITH(run(), "lent piece failed");
  CHECK(entered.load() == 2);
}

TEST_CASE("a failing item releases the lending threads") {
  // Item 0 throws while item 1's thread is lending: parallel_for must still return (and rethrow).
  auto run = [] {
    ban::detail::parallel_for(
        3, 2,
        [](std::size_t i) {
          if (i == 0) {
            std::this_thread::sleep_for(20ms);
            throw std::runtime_error("member failed");
          }
        },
        /*lend=*/true);
  };
  CHECK_THROWS_WITH(run(), "member failed");
}
