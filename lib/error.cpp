#include "ban/error.hpp"

#include <utility>

namespace ban {

const char* to_string(ErrorKind kind) noexcept {
  switch (kind) {
    case ErrorKind::Parse:
      return "parse error";
    case ErrorKind::Skeleton:
      return "skeleton error";
    case ErrorKind::Argument:
      return "invalid argument";
    case ErrorKind::Io:
      return "i/o error";
    case ErrorKind::Checkpoint:
      return "checkpoint error";
    case ErrorKind::Limit:
      return "limit exceeded";
    case ErrorKind::Data:
      return "data error";
    case ErrorKind::Internal:
      return "internal error";
  }
  return "error";
}

namespace {
std::string located(const std::string& message, const std::string& file, std::size_t line) {
  if (file.empty()) return message;
  if (line == 0) return file + ": " + message;
  return file + ":" + std::to_string(line) + ": " + message;
}
}  // namespace

Error::Error(ErrorKind kind, const std::string& message, std::string file, std::size_t line)
    : std::runtime_error(located(message, file, line)),
      kind_(kind),
      message_(message),
      file_(std::move(file)),
      line_(line) {}

}  // namespace ban
