#include "ban/recover/backend.hpp"

#include <dlfcn.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <mutex>

#include "ban/error.hpp"
#include "library_dir.hpp"

#ifndef BAN_TORCH_SONAME
#error "BAN_TORCH_SONAME (the file name of libban_torch) must be defined by the build"
#endif

namespace ban {

namespace {

namespace fs = std::filesystem;

std::atomic<const NetworkBackend*> g_backend{nullptr};

const NetworkBackend* load_backend() {
  const std::string path = network_backend_path();
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* why = dlerror();
    throw IoError(std::string("cannot load libban's network backend (libban_torch, LibTorch): ") +
                      (why ? why : "unknown error") + "; install it next to libban_core or set BAN_BACKEND to its path",
                  path);
  }
  using Entry = const NetworkBackend* (*)(int);
  auto entry = reinterpret_cast<Entry>(dlsym(handle, "ban_network_backend_v1"));
  if (!entry) throw IoError("the file is not libban's network backend (no ban_network_backend_v1)", path);
  const NetworkBackend* backend = entry(kNetworkBackendVersion);
  if (!backend)
    throw IoError("the network backend does not speak interface version " + std::to_string(kNetworkBackendVersion),
                  path);
  return backend;  // the module stays loaded for the life of the process
}

}  // namespace

std::string network_backend_path() {
  if (const char* env = std::getenv("BAN_BACKEND"); env && *env) return env;
  const std::string dir = detail::library_dir();
  if (!dir.empty() && fs::exists(fs::path(dir) / BAN_TORCH_SONAME)) return (fs::path(dir) / BAN_TORCH_SONAME).string();
  return BAN_TORCH_SONAME;  // the dynamic loader's search path
}

const NetworkBackend& network_backend() {
  static std::mutex mutex;
  if (const NetworkBackend* b = g_backend.load(std::memory_order_acquire)) return *b;
  std::lock_guard<std::mutex> lock(mutex);
  if (const NetworkBackend* b = g_backend.load(std::memory_order_relaxed)) return *b;
  const NetworkBackend* b = load_backend();
  g_backend.store(b, std::memory_order_release);
  return *b;
}

bool network_backend_loaded() noexcept { return g_backend.load(std::memory_order_acquire) != nullptr; }

}  // namespace ban
