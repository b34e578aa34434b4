#include "work_sharing.hpp"

#include <atomic>
#include <condition_variable>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace ban::detail {

namespace {

struct Job {
  const std::function<void()>* loop;
  int inside = 0;    // threads running the loop now (the owner included)
  bool open = true;  // lenders may still enter (until the owner's own run returns)
  std::exception_ptr error;
};

struct Registry {
  std::mutex mutex;
  std::condition_variable changed;
  std::deque<std::shared_ptr<Job>> jobs;  // open jobs, oldest first
};

Registry& registry() {
  static Registry r;
  return r;
}

void run(Job& job) {
  try {
    (*job.loop)();
  } catch (...) {
    Registry& r = registry();
    std::lock_guard<std::mutex> lock(r.mutex);
    if (!job.error) job.error = std::current_exception();
  }
}

}  // namespace

void share(const std::function<void()>& loop) {
  Registry& r = registry();
  auto job = std::make_shared<Job>();
  job->loop = &loop;
  {
    std::lock_guard<std::mutex> lock(r.mutex);
    job->inside = 1;
    r.jobs.push_back(job);
  }
  r.changed.notify_all();
  run(*job);
  std::unique_lock<std::mutex> lock(r.mutex);
  // The owner's loop ran out of work: nobody new may enter, and those inside finish their piece.
  job->open = false;
  for (auto it = r.jobs.begin(); it != r.jobs.end(); ++it) {
    if (*it == job) {
      r.jobs.erase(it);
      break;
    }
  }
  --job->inside;
  r.changed.wait(lock, [&] { return job->inside == 0; });
  if (job->error) std::rethrow_exception(job->error);
}

void lend_until(const std::function<bool()>& done) {
  Registry& r = registry();
  std::unique_lock<std::mutex> lock(r.mutex);
  for (;;) {
    r.changed.wait(lock, [&] { return done() || !r.jobs.empty(); });
    if (done()) return;
    std::shared_ptr<Job> job = r.jobs.front();
    ++job->inside;
    lock.unlock();
    run(*job);
    lock.lock();
    --job->inside;
    // The job stays listed until its owner returns; a lender that finds nothing more in it
    // waits for the next one instead of spinning on it.
    if (job->open) {
      for (auto it = r.jobs.begin(); it != r.jobs.end(); ++it) {
        if (*it == job) {
          r.jobs.erase(it);
          break;
        }
      }
    }
    r.changed.notify_all();
  }
}

namespace {
thread_local bool t_in_pool = false;
}  // namespace

bool in_lending_pool() { return t_in_pool; }
LendingWorker::LendingWorker() : before_(t_in_pool) { t_in_pool = true; }
LendingWorker::~LendingWorker() { t_in_pool = before_; }

void run_with_helpers(std::size_t helpers, const std::function<void()>& job) {
  if (helpers == 0 || in_lending_pool()) {
    job();
    return;
  }
  std::atomic<bool> done{false};
  std::vector<std::thread> pool;
  auto finish = [&] {
    done = true;
    wake_lenders();
    for (std::thread& t : pool) t.join();
  };
  try {
    for (std::size_t i = 0; i < helpers; ++i)
      pool.emplace_back([&] {
        LendingWorker mark;
        lend_until([&] { return done.load(); });
      });
    job();
  } catch (...) {
    finish();
    throw;
  }
  finish();
}

void wake_lenders() {
  Registry& r = registry();
  { std::lock_guard<std::mutex> lock(r.mutex); }
  r.changed.notify_all();
}

}  // namespace ban::detail
