// TRC marker trajectories (OpenSim and Motion Analysis conventions): a "PathFileType" line, a
// line of keys (DataRate, CameraRate, NumFrames, NumMarkers, Units, OrigDataRate,
// OrigDataStartFrame, OrigNumFrames) and one of their values, the marker-name line
// ("Frame#", "Time", then each name followed by two empty cells), the X1 Y1 Z1 ... line, and
// one row per frame. Cells are separated by tabs (or commas); a missing sample is three empty
// or NaN cells. Markers become the joints of a Motion whose skeleton has no bones. See
// docs/formats.md ("TRC"). Torch-free.
#pragma once

#include "ban/export.hpp"

#include <ostream>
#include <string>
#include <string_view>

#include "ban/motion.hpp"

namespace ban::io {

// ParseError naming the file and the 1-based line: a missing or malformed header, NumMarkers
// disagreeing with the names, NumFrames disagreeing with the rows, ragged rows, a marker with
// only some of its three values, a value that is not a number or infinite.
BAN_API Motion read_trc(const std::string& path);
BAN_API Motion parse_trc(std::string_view bytes, const std::string& source);

enum class TrcMissing {
  Blank,   // three empty cells (OpenSim 4 reads them as NaN; the default)
  NaN,     // "NaN" (what OpenSim writes)
  Refuse,  // NaN-free output for tools that fail on NaN (older OpenSim): DataError naming the first
           // missing sample; fill the gaps first
};

struct BAN_API TrcWriteOptions {
  TrcMissing missing = TrcMissing::Blank;
  char separator = '\t';
};

// Values with enough digits to read back bit for bit; Time = frame index / fps; Frame# numbers
// from motion.first_frame (1 when it is below 1). Writes atomically.
BAN_API void write_trc(const Motion& motion, const std::string& path, const TrcWriteOptions& options = {});
BAN_API void write_trc(const Motion& motion, std::ostream& out, const TrcWriteOptions& options = {},
                       const std::string& name = "");

}  // namespace ban::io
