#include "huge_pages.hpp"

#include <malloc.h>
#include <unistd.h>

#include <cstdlib>
#include <algorithm>
#include <fstream>
#include <string>

namespace ban::cli {

namespace {

constexpr const char* kTunable = "glibc.malloc.hugetlb";
constexpr const char* kMarker = "BAN_HUGE_PAGES_REEXECUTED";

// The kernel's mode, the bracketed word of /sys/kernel/mm/transparent_hugepage/enabled
// ("always [madvise] never"); empty when the file is missing or unreadable.
std::string huge_page_mode() {
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  if (!std::getline(in, line)) return {};
  const auto open = line.find('['), close = line.find(']');
  if (open == std::string::npos || close == std::string::npos || close < open) return {};
  return line.substr(open + 1, close - open - 1);
}

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

// The value GLIBC_TUNABLES gives glibc.malloc.hugetlb ("name=value" items joined by ':'), or
// empty when it names no such item.
std::string tunable_value(const std::string& tunables) {
  std::size_t begin = 0;
  while (begin <= tunables.size()) {
    const std::size_t end = std::min(tunables.find(':', begin), tunables.size());
    const std::string item = tunables.substr(begin, end - begin);
    const std::string key = std::string(kTunable) + "=";
    if (item.rfind(key, 0) == 0) return item.substr(key.size());
    begin = end + 1;
  }
  return {};
}

}  // namespace

void reexec_with_huge_pages(char** argv) {
  // Set for the re-executed process only: where glibc drops GLIBC_TUNABLES (a set-user-ID
  // install), the tunable would never be seen and the executable would re-execute forever.
  if (std::getenv(kMarker)) {
    unsetenv(kMarker);
    return;
  }
  if (env("BAN_HUGE_PAGES") == "0") return;
  const char* old = std::getenv("GLIBC_TUNABLES");
  const std::string before = old ? old : "";
  if (before.find(kTunable) != std::string::npos) return;
  if (huge_page_mode() != "madvise") return;
  const std::string tunables = (before.empty() ? "" : before + ":") + kTunable + "=1";
  if (setenv("GLIBC_TUNABLES", tunables.c_str(), 1) != 0 || setenv(kMarker, "1", 1) != 0) return;
  execv("/proc/self/exe", argv);
  // Still here: the exec failed (no /proc, say). Go on as we are, with the caller's environment.
  unsetenv(kMarker);
  if (old) {
    setenv("GLIBC_TUNABLES", before.c_str(), 1);
  } else {
    unsetenv("GLIBC_TUNABLES");
  }
}

namespace {

constexpr const char* kTopPad = "glibc.malloc.top_pad";

bool caller_sets_top_pad() { return env("GLIBC_TUNABLES").find(kTopPad) != std::string::npos; }

}  // namespace

void pad_heap_top() {
  if (!caller_sets_top_pad()) mallopt(M_TOP_PAD, 64 << 20);
}

std::string heap_top_pad_status() {
  if (caller_sets_top_pad()) return "the caller's (GLIBC_TUNABLES names " + std::string(kTopPad) + ")";
  return "64 MiB (mallopt M_TOP_PAD)";
}

std::string huge_pages_status() {
  const std::string mode = huge_page_mode();
  const std::string kernel = "kernel transparent huge pages: " + (mode.empty() ? std::string("unknown") : mode);
  if (mode == "always") return "on (" + kernel + ")";
  if (mode != "madvise") return "off (" + kernel + ")";
  const std::string value = tunable_value(env("GLIBC_TUNABLES"));
  if (value == "1" || value == "2") return "on (" + std::string(kTunable) + "=" + value + "; " + kernel + ")";
  if (!value.empty()) return "off (GLIBC_TUNABLES sets " + std::string(kTunable) + "=" + value + "; " + kernel + ")";
  if (env("BAN_HUGE_PAGES") == "0") return "off (BAN_HUGE_PAGES=0; " + kernel + ")";
  return "off (" + kernel + "; this process was not started by the ban executable)";
}

}  // namespace ban::cli
