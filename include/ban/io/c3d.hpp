// C3D files (C3D.ORG "C3D File Format User Guide"), hand-written: no C3D library is packaged
// for Debian. One struct per section (ban/io/c3d/header.hpp, parameters.hpp, data.hpp) and
// c3d::File holding all three plus the bytes as read, so that a rewrite keeps everything it does
// not change. Points become the joints of a Motion whose skeleton has no bones. See
// docs/formats.md ("C3D"). Torch-free.
#pragma once

#include "ban/export.hpp"

#include <string>
#include <string_view>
#include <vector>

#include "ban/io/c3d/data.hpp"
#include "ban/io/c3d/header.hpp"
#include "ban/io/c3d/parameters.hpp"
#include "ban/motion.hpp"

namespace ban::io {

namespace c3d {

struct BAN_API File {
  Header header;
  Parameters parameters;
  Data data;
  std::string bytes;   // the file as read
  std::string source;  // its path (for messages)

  // Derived from the sections (POINT group first, header as fallback).
  std::vector<std::string> labels;  // one per point, made unique and non-empty (see docs/formats.md)
  std::string units;                // POINT:UNITS as written ("mm" when absent)
  double rate = 0.0;                // POINT:RATE, else the header's rate
  long long first_frame = 1;        // header word 4, or TRIAL:ACTUAL_START_FIELD
  std::string manufacturer;         // MANUFACTURER:COMPANY ("" when absent)
  // Points at exactly (0, 0, 0) with a valid residual are missing (the manufacturer's
  // convention: see docs/formats.md).
  bool zero_is_missing = false;
  // The labels POINT:ANGLES, FORCES, MOMENTS, POWERS, SCALARS and REACTIONS list (a biomechanical
  // model's outputs that Vicon Nexus and others store as points): not positions, so they are
  // neither filled nor used to fill (Motion::quantities). In the order of `labels`.
  std::vector<std::string> quantity_labels;

  // ParseError / LimitError naming `source` and the byte offset on malformed input.
  static File parse(std::string_view bytes, const std::string& source);
  static File read(const std::string& path);
};

// The points as a Motion: one joint per point (no bones), positions in the file's units
// (Unit::File with file_unit_metres when POINT:UNITS is not mm/cm/m), fps = rate,
// first_frame kept. A sample is observed when its residual word is not negative, its
// coordinates are finite, and (zero_is_missing) not all zero. Motion::quantities =
// quantity_labels.
BAN_API Motion to_motion(const File& file);

// A new C3D file (Intel, float storage, no analog data) holding `motion`'s joints as points:
// POINT:USED/SCALE/RATE/DATA_START/FRAMES/UNITS/LABELS(2..)/DESCRIPTIONS, TRIAL:ACTUAL_START_FIELD/
// ACTUAL_END_FIELD (frame numbers past 65,535), ANALOG:USED/RATE, MANUFACTURER. Missing samples
// have residual -1 and zero coordinates; observed ones residual 0 (computed, not measured).
BAN_API std::string encode(const Motion& motion);

// `file` with its point samples replaced by `motion`'s (same points in the same order, same
// frame count; converted to the file's units): a sample whose encoded coordinates equal the
// file's keeps its bytes (residual and camera mask too); a changed or newly observed (filled)
// sample gets residual 0 and an empty camera mask; a sample now missing gets the missing
// pattern. Header, parameters, analog data and everything else are kept byte for byte.
// DataError when the points or frames do not match.
BAN_API std::string rewrite(const File& file, const Motion& motion);

// True when `motion` has the points (names, order) and frame count of `file`.
BAN_API bool matches(const File& file, const Motion& motion);

}  // namespace c3d

BAN_API Motion read_c3d(const std::string& path);
BAN_API Motion parse_c3d(std::string_view bytes, const std::string& source);

struct BAN_API C3dWriteOptions {
  // When motion.source is a readable .c3d file with the same points and frames, write a rewrite
  // of it (c3d::rewrite) instead of a new file.
  bool rewrite_source = true;
};
// Writes atomically (temp file + rename). Nothing is written on error.
BAN_API void write_c3d(const Motion& motion, const std::string& path, const C3dWriteOptions& options = {});

}  // namespace ban::io
