// ban::Error and its kinds. Every error libban raises is one of these, carrying the file and
// line it concerns (when there is one), so a user can find the bad spot in a broken file.
#pragma once

#include "ban/export.hpp"

#include <cstddef>
#include <stdexcept>
#include <string>

namespace ban {

enum class ErrorKind {
  Parse,       // malformed text in an input file (syntax, bad number, truncated section)
  Skeleton,    // unknown / missing / duplicate joint, or a skeleton that does not match
  Argument,    // an invalid argument to an API call or CLI option
  Io,          // a file that cannot be opened, read or written
  Checkpoint,  // a model file that is truncated, corrupt, foreign or mismatched
  Limit,       // an input beyond the documented size limits
  Data,        // data that is well formed but unusable (empty clip, all values missing, NaN)
  Internal,    // a broken invariant inside libban (a bug: please report it)
};

BAN_API const char* to_string(ErrorKind kind) noexcept;

class BAN_API Error : public std::runtime_error {
 public:
  Error(ErrorKind kind, const std::string& message, std::string file = {}, std::size_t line = 0);

  ErrorKind kind() const noexcept { return kind_; }
  // The message without the "file:line: " prefix that what() carries.
  const std::string& message() const noexcept { return message_; }
  const std::string& file() const noexcept { return file_; }
  // 1-based line number, 0 when the error is not about a line.
  std::size_t line() const noexcept { return line_; }

 private:
  ErrorKind kind_;
  std::string message_;
  std::string file_;
  std::size_t line_;
};

#define BAN_DEFINE_ERROR(Name, Kind)                                                       \
  class Name : public Error {                                                              \
   public:                                                                                 \
    explicit Name(const std::string& message, std::string file = {}, std::size_t line = 0) \
        : Error(ErrorKind::Kind, message, std::move(file), line) {}                        \
  };

BAN_DEFINE_ERROR(ParseError, Parse)
BAN_DEFINE_ERROR(SkeletonError, Skeleton)
BAN_DEFINE_ERROR(ArgumentError, Argument)
BAN_DEFINE_ERROR(IoError, Io)
BAN_DEFINE_ERROR(CheckpointError, Checkpoint)
BAN_DEFINE_ERROR(LimitError, Limit)
BAN_DEFINE_ERROR(DataError, Data)
BAN_DEFINE_ERROR(InternalError, Internal)

#undef BAN_DEFINE_ERROR

}  // namespace ban
