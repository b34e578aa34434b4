#include "ban/runtime.hpp"

#include <dlfcn.h>
#include <malloc.h>
#include <unistd.h>

#include <ATen/Parallel.h>
#include <climits>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <string>

namespace ban {

namespace {

std::string g_policy = "not applied";
bool g_applied = false;

int env_int(const char* name) {
  const char* v = std::getenv(name);
  if (!v || !*v) return 0;
  char* end = nullptr;
  long n = std::strtol(v, &end, 10);
  return (end && *end == '\0' && n > 0 && n < 4096) ? static_cast<int>(n) : 0;
}

int online_cores() {
  long n = sysconf(_SC_NPROCESSORS_ONLN);
  return n > 0 ? static_cast<int>(n) : 1;
}

using SetThreads = void (*)(int);
using GetThreads = int (*)();
using GetConfig = char* (*)();

void set_blas_threads(int n) {
  if (auto f = reinterpret_cast<SetThreads>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))) f(n);
}

}  // namespace

void apply_thread_policy() {
  static std::once_flag once;
  std::call_once(once, [] {
    const char* off = std::getenv("BAN_THREAD_POLICY");
    if (off && std::string(off) == "off") {
      g_policy = "BAN_THREAD_POLICY=off: thread counts left as the process set them";
      return;
    }
    const int cores = online_cores();
    int torch_threads = env_int("BAN_NUM_THREADS");
    const bool torch_from_env = torch_threads > 0;
    if (!torch_from_env) torch_threads = 1;  // measured fastest; see ban/runtime.hpp
    int blas = env_int("BAN_BLAS_THREADS");
    const bool blas_from_env = blas > 0;
    if (!blas_from_env) blas = torch_threads > 1 ? 1 : cores;
    // Keep large per-step tensors in the heap instead of mmap/munmap-ing (and page-faulting)
    // them on every training step: measured ~25 % off a backward pass here.
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 1 << 30);
    at::set_num_threads(torch_threads);
    set_blas_threads(blas);
    g_applied = true;
    g_policy = "torch threads " + std::to_string(torch_threads) +
               (torch_from_env ? " (BAN_NUM_THREADS)" : " (default: fastest for libban's per-step ops)") +
               ", BLAS threads " + std::to_string(blas) +
               (blas_from_env ? " (BAN_BLAS_THREADS)" : " (keeps torch x BLAS <= cores)");
  });
}

RuntimeInfo runtime_info() {
  RuntimeInfo info;
  info.cores = online_cores();
  if (void* sym = dlsym(RTLD_DEFAULT, "sgemm_")) {
    Dl_info dl{};
    if (dladdr(sym, &dl) && dl.dli_fname) {
      std::error_code ec;
      auto real = std::filesystem::canonical(dl.dli_fname, ec);
      info.blas_library = ec ? std::string(dl.dli_fname) : real.string();
    }
  } else {
    info.blas_library = "(sgemm_ not found in the process)";
  }
  if (auto f = reinterpret_cast<GetConfig>(dlsym(RTLD_DEFAULT, "openblas_get_config"))) info.blas_config = f();
  if (auto f = reinterpret_cast<GetThreads>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"))) info.blas_threads = f();
  info.torch_threads = at::get_num_threads();
  info.torch_interop_threads = at::get_num_interop_threads();
  info.policy_applied = g_applied;
  info.policy = g_policy;
  return info;
}

}  // namespace ban
