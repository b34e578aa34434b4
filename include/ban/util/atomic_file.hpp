// Writing files so that no reader and no crash ever sees a partial one.
#pragma once

#include "ban/export.hpp"

#include <string>
#include <string_view>

namespace ban {

// Writes `bytes` to a temp file beside `path`, fsyncs it and renames it over `path`. On any
// failure the temp file is removed, `path` is untouched, and IoError is thrown. After a
// successful write, temp files of `path` left by writers that no longer run (killed mid-write)
// are removed.
BAN_API void write_file_atomic(const std::string& path, std::string_view bytes);

// Reads a whole file; IoError naming the path when it cannot be read. Refuses files larger
// than `max_bytes` with LimitError.
BAN_API std::string read_file(const std::string& path, std::size_t max_bytes = std::size_t{1} << 31);

}  // namespace ban
