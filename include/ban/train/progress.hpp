// Small pieces of the trainer that are not about tensors: a JSONL log, a terminal progress
// line with ETA, and SIGINT/SIGTERM turned into a polite stop request.
#pragma once

#include "ban/export.hpp"

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace ban {

// Appends one JSON object per line and flushes each line, so a killed run loses nothing logged.
class BAN_API JsonlLog {
 public:
  JsonlLog() = default;
  // Empty path: a disabled log. Opens for append (resume continues the same file).
  explicit JsonlLog(const std::string& path);
  ~JsonlLog();
  JsonlLog(const JsonlLog&) = delete;
  JsonlLog& operator=(const JsonlLog&) = delete;
  JsonlLog(JsonlLog&& other) noexcept;
  JsonlLog& operator=(JsonlLog&& other) noexcept;

  bool enabled() const noexcept { return file_ != nullptr; }
  // `json_object` must be one complete JSON object without a newline.
  void write(const std::string& json_object);

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
};

// "step 1200/5000  loss 0.0123  val 4.21 cm  12.3 step/s  ETA 05:12" on one terminal line.
class BAN_API ProgressLine {
 public:
  // total_steps 0 = unknown; max_seconds 0 = none (the ETA uses whichever ends first).
  ProgressLine(std::int64_t first_step, std::int64_t total_steps, double max_seconds, bool enabled);
  void update(std::int64_t step, double loss, const std::string& extra = {});
  void finish();

 private:
  std::int64_t first_step_, total_steps_;
  double max_seconds_;
  bool enabled_;
  std::chrono::steady_clock::time_point start_, last_print_;
};

BAN_API std::string format_duration(double seconds);

// Installs SIGINT and SIGTERM handlers that set a flag (a second signal restores the default
// action, so a stuck run can still be killed). stop_requested() reads the flag.
BAN_API void install_stop_handlers();
BAN_API bool stop_requested() noexcept;
BAN_API int stop_signal() noexcept;
BAN_API void reset_stop_request() noexcept;

}  // namespace ban
