// Thread and BLAS policy, and what `ban doctor` reports about the running process.
//
// Debian's LibTorch calls whatever libblas.so.3 the alternatives system selects. Torch's
// intra-op threads and BLAS threads multiply: above the core count, recurrent loops slowed by
// up to 25x here. libban therefore sets one policy, once, before its first heavy call:
//   torch intra-op threads = BAN_NUM_THREADS, else 1: libban's recurrences run many small
//   per-step ops, where OpenMP fork/join costs more than it saves (idle 2-core machine, `ban
//   bench`: training step 0.28 s with 1 thread, 0.55 s with 2; recovery 5,900 against 2,300
//   frames/s; docs/model.md);
//   BLAS threads = BAN_BLAS_THREADS, else 1 when torch itself runs > 1 thread (torch
//   parallelises around BLAS calls), else the number of cores.
// Set BAN_THREAD_POLICY=off to leave both untouched (the process's own settings win).
#pragma once

#include "ban/export.hpp"

#include <string>

namespace ban {

struct BAN_API RuntimeInfo {
  std::string blas_library;  // file that serves sgemm_ in this process (resolved path)
  std::string blas_config;   // openblas_get_config() when available
  int blas_threads = -1;     // -1 when the BLAS does not report it
  int torch_threads = 0;     // at::get_num_threads()
  int torch_interop_threads = 0;
  int cores = 0;
  bool policy_applied = false;
  std::string policy;  // a one-line description of what was set and why
};

// Applies the policy above once per process (later calls do nothing). Thread-safe.
BAN_API void apply_thread_policy();
BAN_API RuntimeInfo runtime_info();

}  // namespace ban
