#include "ban/train/progress.hpp"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <cstring>

#include "ban/error.hpp"

namespace ban {

JsonlLog::JsonlLog(const std::string& path) : path_(path) {
  if (path.empty()) return;
  file_ = std::fopen(path.c_str(), "a");
  if (!file_) throw IoError(std::string("cannot open log for appending: ") + std::strerror(errno), path);
}

JsonlLog::~JsonlLog() {
  if (file_) std::fclose(file_);
}

JsonlLog::JsonlLog(JsonlLog&& other) noexcept : file_(other.file_), path_(std::move(other.path_)) {
  other.file_ = nullptr;
}

JsonlLog& JsonlLog::operator=(JsonlLog&& other) noexcept {
  if (this != &other) {
    if (file_) std::fclose(file_);
    file_ = other.file_;
    path_ = std::move(other.path_);
    other.file_ = nullptr;
  }
  return *this;
}

void JsonlLog::write(const std::string& json_object) {
  if (!file_) return;
  if (std::fputs(json_object.c_str(), file_) < 0 || std::fputc('\n', file_) < 0 || std::fflush(file_) != 0) {
    throw IoError(std::string("cannot write log: ") + std::strerror(errno), path_);
  }
}

std::string format_duration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%02ld:%02ld", s / 60, s % 60);
  return buf;
}

ProgressLine::ProgressLine(std::int64_t first_step, std::int64_t total_steps, double max_seconds, bool enabled)
    : first_step_(first_step),
      total_steps_(total_steps),
      max_seconds_(max_seconds),
      enabled_(enabled && ::isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()),
      last_print_(start_ - std::chrono::seconds(10)) {}

void ProgressLine::update(std::int64_t step, double loss, const std::string& extra) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_print_ < std::chrono::milliseconds(250)) return;
  last_print_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? static_cast<double>(step - first_step_) / elapsed : 0.0;
  double eta = -1;
  if (total_steps_ > 0 && rate > 0) eta = static_cast<double>(total_steps_ - step) / rate;
  if (max_seconds_ > 0) eta = eta < 0 ? max_seconds_ - elapsed : std::min(eta, max_seconds_ - elapsed);
  char head[64];
  if (total_steps_ > 0)
    std::snprintf(head, sizeof head, "step %lld/%lld", static_cast<long long>(step),
                  static_cast<long long>(total_steps_));
  else
    std::snprintf(head, sizeof head, "step %lld", static_cast<long long>(step));
  std::fprintf(stderr, "\r%s  loss %.5f  %s%s%.2f step/s  ETA %s\033[K", head, loss, extra.c_str(),
               extra.empty() ? "" : "  ", rate, format_duration(eta).c_str());
  std::fflush(stderr);
}

void ProgressLine::finish() {
  if (enabled_) std::fputc('\n', stderr);
}

namespace {
std::atomic<int> g_stop_signal{0};

extern "C" void on_stop_signal(int sig) {
  if (g_stop_signal.exchange(sig) != 0) {
    std::signal(sig, SIG_DFL);  // second signal: let it kill the process
    std::raise(sig);
  }
}
}  // namespace

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

bool stop_requested() noexcept { return g_stop_signal.load() != 0; }
int stop_signal() noexcept { return g_stop_signal.load(); }
void reset_stop_request() noexcept { g_stop_signal.store(0); }

}  // namespace ban
