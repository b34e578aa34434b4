// Argument and data checks in one line, with the message formatted by fmt:
//   BAN_CHECK(options.k >= 1, ArgumentError, "k must be at least 1, got {}", options.k);
//   BAN_CHECK_AT(ok, ParseError, path, line, "bad value {}", text);   // names the file and line
// ErrorType is one of ban/error.hpp's kinds (ArgumentError, DataError, ParseError, ...), so the
// error kind and file:line reach the caller as with a hand-written throw. Internal (lib/ only).
#pragma once

#include <fmt/core.h>

#include "ban/error.hpp"

#define BAN_CHECK(condition, ErrorType, ...)                              \
  do {                                                                    \
    if (!(condition)) throw ::ban::ErrorType(::fmt::format(__VA_ARGS__)); \
  } while (false)

#define BAN_CHECK_AT(condition, ErrorType, file, line, ...)                           \
  do {                                                                                \
    if (!(condition)) throw ::ban::ErrorType(::fmt::format(__VA_ARGS__), file, line); \
  } while (false)
