// BAN_API marks what libban_core and libban_torch export: both build with hidden visibility,
// so a class or function without it is internal to its library.
#pragma once

#if defined(__GNUC__) || defined(__clang__)
#define BAN_API __attribute__((visibility("default")))
#else
#define BAN_API
#endif
