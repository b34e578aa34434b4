// CSV of joint positions: header `frame,<joint>_x,<joint>_y,<joint>_z,...` (joints in any
// order), an empty cell or `nan` is missing, lines starting with '#' are comments; `# fps=120`
// and `# units=cm` are read when present. See docs/formats.md.
#pragma once

#include "ban/export.hpp"

#include <istream>
#include <ostream>
#include <string>

#include "ban/motion.hpp"

namespace ban::io {

// The CSV has no hierarchy: the skeleton's joints have no parents unless `skeleton` is given,
// in which case every CSV joint must exist in it (SkeletonError otherwise) and the result uses
// its joint order; joints of `skeleton` absent from the CSV are all-missing.
BAN_API Motion read_csv(const std::string& path, const Skeleton* skeleton = nullptr);
BAN_API Motion parse_csv(std::istream& in, const std::string& source_name, const Skeleton* skeleton = nullptr);

// Missing entries are written as empty cells, never as 0. Values are written with enough
// digits to read back bit for bit. write_csv writes a temp file and renames it into place.
BAN_API void write_csv(const Motion& motion, const std::string& path);
BAN_API void write_csv(const Motion& motion, std::ostream& out);

}  // namespace ban::io
