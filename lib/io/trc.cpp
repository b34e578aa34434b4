#include "ban/io/trc.hpp"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <limits>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include "ban/error.hpp"
#include "ban/util/atomic_file.hpp"
#include "text.hpp"

namespace ban::io {

namespace {

using detail::quote;

// Tabs when the line has any, else commas when it has any, else runs of blanks. Cells trimmed.
void split_cells(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  char sep = 0;
  if (line.find('\t') != std::string_view::npos)
    sep = '\t';
  else if (line.find(',') != std::string_view::npos)
    sep = ',';
  if (sep == 0) {
    detail::split_blanks(line, out);
    return;
  }
  detail::split_at(line, sep, out);
}

bool is_nan_text(std::string_view cell) {
  if (!cell.empty() && (cell.front() == '-' || cell.front() == '+')) cell.remove_prefix(1);
  return detail::iequals(cell, "nan") || detail::iequals(cell, "-nan(ind)") || detail::iequals(cell, "nan(ind)") ||
         detail::iequals(cell, "1.#qnan") || detail::iequals(cell, "1.#ind");
}

}  // namespace

Motion read_trc(const std::string& path) { return parse_trc(detail::read_file_bytes(path), path); }

Motion parse_trc(std::string_view bytes, const std::string& source) {
  detail::LineCursor cur(bytes, source);
  auto fail = [&](const std::string& m, std::size_t line) -> void { throw ParseError(m, source, line); };
  std::string_view line;
  std::vector<std::string_view> cells;

  // Line 1: PathFileType 4 (X/Y/Z) <path> (the path may be a Windows path with blanks).
  if (!cur.next(line) || detail::trim(line).empty()) fail("empty TRC file", 1);
  {
    const std::string_view t = detail::trim(line);
    if (t.size() < 12 || !detail::iequals(t.substr(0, 12), "PathFileType")) {
      fail("not a TRC file: the first line must start with 'PathFileType', got " + quote(t.substr(0, 40)), 1);
    }
  }
  // Lines 2 and 3: keys and values.
  if (!cur.next(line)) fail("truncated header: no line of keys (DataRate, NumFrames, ...)", cur.line_number() + 1);
  const std::size_t keys_line = cur.line_number();
  std::vector<std::string> keys;
  split_cells(line, cells);
  for (std::string_view c : cells) keys.push_back(detail::lower(c));
  if (!cur.next(line)) fail("truncated header: no line of values under the keys", cur.line_number() + 1);
  const std::size_t values_line = cur.line_number();
  split_cells(line, cells);
  std::unordered_map<std::string, std::string> header;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (keys[i].empty()) continue;
    header[keys[i]] = i < cells.size() ? std::string(cells[i]) : std::string();
  }
  auto number = [&](const char* key, double& v) {
    auto it = header.find(key);
    if (it == header.end() || it->second.empty()) return false;
    if (!detail::parse_double(it->second, v) || !std::isfinite(v)) {
      fail(std::string(key) + " must be a number, got " + quote(it->second), values_line);
    }
    return true;
  };
  Motion motion;
  motion.source = source;
  double rate = 0.0, camera_rate = 0.0;
  const bool have_rate = number("datarate", rate);
  const bool have_camera = number("camerarate", camera_rate);
  if (!have_rate && !have_camera) fail("the header has no DataRate or CameraRate", keys_line);
  if (!have_rate) rate = camera_rate;
  if (!(rate > 0.0) || rate > 1e9)
    fail("DataRate must be a positive number, got " + quote(header["datarate"]), values_line);
  motion.fps = rate;
  double num_frames = -1.0, num_markers = -1.0;
  if (!number("numframes", num_frames)) fail("the header has no NumFrames", keys_line);
  if (!number("nummarkers", num_markers)) fail("the header has no NumMarkers", keys_line);
  if (num_frames < 0 || num_frames != std::floor(num_frames) || num_frames > static_cast<double>(detail::kMaxFrames)) {
    fail("NumFrames must be a whole number up to " + std::to_string(detail::kMaxFrames) + ", got " +
             quote(header["numframes"]),
         values_line);
  }
  if (num_markers < 0 || num_markers != std::floor(num_markers) ||
      num_markers > static_cast<double>(detail::kMaxJoints)) {
    fail("NumMarkers must be a whole number up to " + std::to_string(detail::kMaxJoints) + ", got " +
             quote(header["nummarkers"]),
         values_line);
  }
  {
    auto it = header.find("units");
    if (it == header.end() || it->second.empty()) fail("the header has no Units", keys_line);
    if (!detail::parse_unit_name(it->second, motion.unit))
      fail("unknown Units " + quote(it->second) + " (mm, cm, m or in)", values_line);
  }
  // Line 4: Frame# Time name - - name - - ...
  if (!cur.next(line)) fail("truncated header: no line of marker names", cur.line_number() + 1);
  const std::size_t names_line = cur.line_number();
  split_cells(line, cells);
  if (cells.size() < 2 || !detail::iequals(cells[0], "Frame#") || !detail::iequals(cells[1], "Time")) {
    fail("the marker-name line must start with 'Frame#' and 'Time', got " + quote(cells.empty() ? "" : cells[0]),
         names_line);
  }
  std::vector<std::string> names;
  std::unordered_set<std::string> seen;
  for (std::size_t c = 2; c < cells.size(); ++c) {
    if (cells[c].empty()) continue;
    if ((c - 2) % 3 != 0) {
      fail("marker name " + quote(cells[c]) + " in column " + std::to_string(c + 1) +
               " is not followed by two empty cells (one name per X, Y, Z triple)",
           names_line);
    }
    std::string name = detail::utf8_name(cells[c]);
    if (!seen.insert(name).second) fail("marker " + quote(name) + " is named twice", names_line);
    names.push_back(std::move(name));
  }
  const std::size_t nm = names.size();
  if (static_cast<double>(nm) != num_markers) {
    fail("NumMarkers says " + std::to_string(static_cast<long>(num_markers)) + ", the name line has " +
             std::to_string(nm) + " markers",
         names_line);
  }
  motion.skeleton = Skeleton(names, std::vector<int>(nm, -1));
  // Line 5: X1 Y1 Z1 ... (optional in some writers: a data row may come straight away).
  std::size_t expected = 2 + 3 * nm;
  std::vector<double> row(3 * nm);
  std::size_t frames = 0;
  bool first_row = true;
  std::size_t last_line = names_line;
  motion.positions.reserve(static_cast<std::size_t>(num_frames) * nm * 3);
  motion.observed.reserve(static_cast<std::size_t>(num_frames) * nm);
  bool axes_seen = false;
  while (cur.next(line)) {
    const std::string_view body = detail::trim(line);
    if (body.empty()) continue;
    const std::size_t ln = cur.line_number();
    split_cells(line, cells);
    if (!axes_seen && frames == 0 &&
        (cells.empty() || cells[0].empty() || std::isalpha(static_cast<unsigned char>(cells[0][0])))) {
      // The X1 Y1 Z1 line (its first two cells are empty).
      axes_seen = true;
      continue;
    }
    // Trailing empty cells (a separator at the end of the row) are not cells.
    std::size_t n = cells.size();
    while (n > expected && cells[n - 1].empty()) --n;
    if (n != expected) {
      fail("row has " + std::to_string(n) + " cells, expected " + std::to_string(expected) +
               " (Frame#, Time and 3 per marker)",
           ln);
    }
    long frame_no = 0;
    if (!detail::parse_long(cells[0], frame_no)) fail("Frame# must be an integer, got " + quote(cells[0]), ln);
    if (first_row) {
      motion.first_frame = frame_no;
      first_row = false;
    }
    if (frames + 1 > static_cast<std::size_t>(num_frames)) {
      fail("NumFrames says " + std::to_string(static_cast<long>(num_frames)) + " but the file has more rows", ln);
    }
    for (std::size_t j = 0; j < nm; ++j) {
      int present = 0;
      for (int a = 0; a < 3; ++a) {
        const std::string_view cell = cells[2 + 3 * j + static_cast<std::size_t>(a)];
        double v = std::numeric_limits<double>::quiet_NaN();
        if (!cell.empty() && !is_nan_text(cell)) {
          if (!detail::parse_double(cell, v)) {
            fail("marker " + quote(names[j]) + ": " + quote(cell) + " is not a number", ln);
          }
          if (!std::isfinite(v)) fail("marker " + quote(names[j]) + ": value " + quote(cell) + " is infinite", ln);
          ++present;
        }
        row[3 * j + static_cast<std::size_t>(a)] = v;
      }
      if (present != 0 && present != 3) {
        fail("marker " + quote(names[j]) + " has only " + std::to_string(present) + " of its 3 values", ln);
      }
      motion.observed.push_back(present == 3 ? 1 : 0);
    }
    motion.positions.insert(motion.positions.end(), row.begin(), row.end());
    ++frames;
    last_line = ln;
  }
  if (frames == 0) fail("no data rows", cur.line_number() == 0 ? 1 : cur.line_number());
  if (frames != static_cast<std::size_t>(num_frames)) {
    fail("NumFrames says " + std::to_string(static_cast<long>(num_frames)) + " but the file has " +
             std::to_string(frames) + " rows",
         last_line);
  }
  return motion;
}

void write_trc(const Motion& input, std::ostream& out, const TrcWriteOptions& options, const std::string& name) {
  // File units of known size (CMU ASF/AMC) are written in millimetres.
  Motion converted;
  if (input.unit == Unit::File && input.file_unit_metres > 0.0) converted = convert_units(input, Unit::Millimetre);
  const Motion& motion = converted.joints() ? converted : input;
  const std::size_t nm = motion.joints();
  const std::size_t nf = motion.frames();
  const char sep = options.separator;
  if (sep != '\t' && sep != ',') throw ArgumentError("TRC separator must be a tab or a comma");
  if (nm == 0) throw DataError("cannot write a TRC file with no markers", motion.source);
  if (motion.positions.size() != motion.observed.size() * 3 || motion.observed.size() % nm != 0) {
    throw DataError("motion arrays do not match " + std::to_string(nm) + " markers", motion.source);
  }
  if (!(motion.fps > 0.0) || !std::isfinite(motion.fps)) {
    throw DataError("a TRC file needs a frame rate (DataRate); the clip has none", motion.source);
  }
  if (motion.unit == Unit::File) {
    throw DataError("a TRC file needs a length unit (mm, cm, m or in); convert the clip first", motion.source);
  }
  const char* units = to_string(motion.unit);  // mm, cm, m or in
  for (const std::string& n : motion.skeleton.names()) {
    if (n.find_first_of("\t,\r\n") != std::string::npos || n != detail::trim(n) || n.empty()) {
      throw DataError("marker name " + quote(n) + " cannot be written to TRC (tab, comma, newline or edge blanks)",
                      motion.source);
    }
  }
  if (options.missing == TrcMissing::Refuse) {
    for (std::size_t f = 0; f < nf; ++f) {
      for (std::size_t j = 0; j < nm; ++j) {
        if (!motion.is_observed(f, j)) {
          throw DataError("NaN-free TRC requested but marker " + quote(motion.skeleton.name(j)) +
                              " is missing in frame " + std::to_string(f) + " (fill the gaps first)",
                          motion.source);
        }
      }
    }
  }
  const int64_t first = motion.first_frame >= 1 ? motion.first_frame : 1;
  if (first > std::numeric_limits<int64_t>::max() - static_cast<int64_t>(nf)) {
    throw DataError("frame numbers from first_frame " + std::to_string(first) + " overflow", motion.source);
  }
  std::string text;
  auto put = [&](std::string_view s) { text += s; };
  auto num = [&](double v) { detail::append_double(text, v); };
  put("PathFileType");
  text += sep;
  put("4");
  text += sep;
  put("(X/Y/Z)");
  text += sep;
  put(name);
  put("\n");
  const char* keys[] = {"DataRate", "CameraRate",   "NumFrames",          "NumMarkers",
                        "Units",    "OrigDataRate", "OrigDataStartFrame", "OrigNumFrames"};
  for (std::size_t i = 0; i < 8; ++i) {
    if (i) text += sep;
    put(keys[i]);
  }
  put("\n");
  num(motion.fps);
  text += sep;
  num(motion.fps);
  text += sep;
  put(std::to_string(nf));
  text += sep;
  put(std::to_string(nm));
  text += sep;
  put(units);
  text += sep;
  num(motion.fps);
  text += sep;
  put(std::to_string(first));
  text += sep;
  put(std::to_string(nf));
  put("\n");
  put("Frame#");
  text += sep;
  put("Time");
  for (const std::string& n : motion.skeleton.names()) {
    text += sep;
    put(n);
    text += sep;
    text += sep;
  }
  put("\n");
  text += sep;
  for (std::size_t j = 0; j < nm; ++j) {
    for (const char* axis : {"X", "Y", "Z"}) {
      text += sep;
      put(axis);
      put(std::to_string(j + 1));
    }
  }
  put("\n\n");
  out << text;
  for (std::size_t f = 0; f < nf; ++f) {
    text.clear();
    put(std::to_string(first + static_cast<int64_t>(f)));
    text += sep;
    num(static_cast<double>(f) / motion.fps);
    for (std::size_t j = 0; j < nm; ++j) {
      const bool seen = motion.is_observed(f, j);
      for (int a = 0; a < 3; ++a) {
        text += sep;
        if (!seen) {
          if (options.missing == TrcMissing::NaN) put("NaN");
          continue;
        }
        const double v = motion.at(f, j, a);
        if (!std::isfinite(v)) {
          throw DataError("observed value of marker " + quote(motion.skeleton.name(j)) + " in frame " +
                              std::to_string(f) + " is not finite",
                          motion.source);
        }
        num(v);
      }
    }
    put("\n");
    out << text;
  }
}

void write_trc(const Motion& motion, const std::string& path, const TrcWriteOptions& options) {
  std::ostringstream out;
  write_trc(motion, out, options, std::filesystem::path(path).filename().string());
  write_file_atomic(path, out.str());
}

}  // namespace ban::io
