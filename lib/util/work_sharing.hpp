// Lending idle threads to a long job (private; not installed, but exported from libban_core so
// that libban_torch can use it).
//
// The default ensemble fills its members on two threads, costliest first: the network member
// (loading LibTorch, then its windows) on one, SR-L1 and the small members on the other, which
// runs out of work first and used to wait. A job that can be split (the network's batches of
// windows) calls share(loop): `loop` takes the next piece of work until none is left, and runs
// on the calling thread and on every thread that is inside lend_until() at the time. Who ran
// which piece never changes a result as long as each piece writes only its own output.
#pragma once

#include <functional>

#include "ban/export.hpp"

namespace ban::detail {

// Runs `loop` on this thread and lets lending threads run it too; returns when every thread
// that entered it has left it. The first exception thrown in any of them is rethrown here.
// `loop` must be safe to run concurrently and return once no work is left.
BAN_API void share(const std::function<void()>& loop);

// Runs shared loops (on this thread) until done() is true. done() is read under the module's
// lock; whoever makes it true must call wake_lenders() afterwards.
BAN_API void lend_until(const std::function<bool()>& done);
BAN_API void wake_lenders();

// True on a thread of a parallel_for(..., lend = true) (marked by LendingWorker): a job there
// gets its helpers from the pool and must not start threads of its own.
BAN_API bool in_lending_pool();
class BAN_API LendingWorker {
 public:
  LendingWorker();
  ~LendingWorker();
  LendingWorker(const LendingWorker&) = delete;
  LendingWorker& operator=(const LendingWorker&) = delete;

 private:
  bool before_;
};

// Runs `job` (which shares its work) with up to `helpers` extra threads lending themselves until
// it returns; none where the caller is already a pool thread. Rethrows what `job` throws.
BAN_API void run_with_helpers(std::size_t helpers, const std::function<void()>& job);

}  // namespace ban::detail
