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

// The keys and values of header lines 2 and 3.
struct TrcHeader {
  std::unordered_map<std::string, std::string> values;  // lower-case key -> value text
  std::size_t keys_line = 0;
  std::size_t values_line = 0;

  // The value text of `key`, empty when absent.
  std::string value(const char* key) const {
    auto it = values.find(key);
    return it == values.end() ? std::string() : it->second;
  }
};

// NumFrames and NumMarkers as the header states them (whole numbers, checked).
struct TrcCounts {
  double frames = -1.0;
  double markers = -1.0;
};

// Reads a TRC buffer line by line; every error is a ParseError at the line it is about.
class TrcReader {
 public:
  TrcReader(std::string_view bytes, const std::string& source) : cur_(bytes, source), source_(source) {}
  Motion read();

 private:
  [[noreturn]] void fail(const std::string& m, std::size_t line) const { throw ParseError(m, source_, line); }
  void read_path_line();
  TrcHeader read_header_lines();
  bool header_number(const TrcHeader& header, const char* key, double& v) const;
  double read_rate(const TrcHeader& header) const;
  TrcCounts read_counts(const TrcHeader& header) const;
  Unit read_units(const TrcHeader& header) const;
  std::vector<std::string> read_marker_names(const TrcCounts& counts, std::size_t& names_line);
  void read_rows(const TrcCounts& counts, const std::vector<std::string>& names, std::size_t names_line,
                 Motion& motion);
  void check_row_cells(std::size_t expected, std::size_t ln) const;
  void read_row_values(const std::vector<std::string>& names, std::size_t ln, std::vector<double>& row,
                       Motion& motion) const;

  detail::LineCursor cur_;
  const std::string& source_;
  std::string_view line_;
  std::vector<std::string_view> cells_;
};

Motion TrcReader::read() {
  read_path_line();
  const TrcHeader header = read_header_lines();
  Motion motion;
  motion.source = source_;
  motion.fps = read_rate(header);
  const TrcCounts counts = read_counts(header);
  motion.unit = read_units(header);
  std::size_t names_line = 0;
  const std::vector<std::string> names = read_marker_names(counts, names_line);
  motion.skeleton = Skeleton(names, std::vector<int>(names.size(), -1));
  read_rows(counts, names, names_line, motion);
  return motion;
}

// Line 1: PathFileType 4 (X/Y/Z) <path> (the path may be a Windows path with blanks).
void TrcReader::read_path_line() {
  if (!cur_.next(line_) || detail::trim(line_).empty()) fail("empty TRC file", 1);
  const std::string_view t = detail::trim(line_);
  if (t.size() < 12 || !detail::iequals(t.substr(0, 12), "PathFileType")) {
    fail("not a TRC file: the first line must start with 'PathFileType', got " + quote(t.substr(0, 40)), 1);
  }
}

// Lines 2 and 3: keys and values.
TrcHeader TrcReader::read_header_lines() {
  TrcHeader header;
  if (!cur_.next(line_)) fail("truncated header: no line of keys (DataRate, NumFrames, ...)", cur_.line_number() + 1);
  header.keys_line = cur_.line_number();
  std::vector<std::string> keys;
  split_cells(line_, cells_);
  for (std::string_view c : cells_) keys.push_back(detail::lower(c));
  if (!cur_.next(line_)) fail("truncated header: no line of values under the keys", cur_.line_number() + 1);
  header.values_line = cur_.line_number();
  split_cells(line_, cells_);
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (keys[i].empty()) continue;
    if (header.values.count(keys[i]))
      fail("header key " + quote(std::string(keys[i])) + " appears twice", header.keys_line);
    header.values[keys[i]] = i < cells_.size() ? std::string(cells_[i]) : std::string();
  }
  return header;
}

// False when `key` is absent or empty; a ParseError when it is not a finite number.
bool TrcReader::header_number(const TrcHeader& header, const char* key, double& v) const {
  auto it = header.values.find(key);
  if (it == header.values.end() || it->second.empty()) return false;
  if (!detail::parse_double(it->second, v) || !std::isfinite(v)) {
    fail(std::string(key) + " must be a number, got " + quote(it->second), header.values_line);
  }
  return true;
}

// DataRate, else CameraRate.
double TrcReader::read_rate(const TrcHeader& header) const {
  double rate = 0.0, camera_rate = 0.0;
  const bool have_rate = header_number(header, "datarate", rate);
  const bool have_camera = header_number(header, "camerarate", camera_rate);
  if (!have_rate && !have_camera) fail("the header has no DataRate or CameraRate", header.keys_line);
  if (!have_rate) rate = camera_rate;
  if (!(rate > 0.0) || rate > 1e9)
    fail("DataRate must be a positive number, got " + quote(header.value("datarate")), header.values_line);
  return rate;
}

TrcCounts TrcReader::read_counts(const TrcHeader& header) const {
  TrcCounts n;
  if (!header_number(header, "numframes", n.frames)) fail("the header has no NumFrames", header.keys_line);
  if (!header_number(header, "nummarkers", n.markers)) fail("the header has no NumMarkers", header.keys_line);
  if (n.frames < 0 || n.frames != std::floor(n.frames) || n.frames > static_cast<double>(detail::kMaxFrames)) {
    fail("NumFrames must be a whole number up to " + std::to_string(detail::kMaxFrames) + ", got " +
             quote(header.value("numframes")),
         header.values_line);
  }
  if (n.markers < 1 || n.markers != std::floor(n.markers) || n.markers > static_cast<double>(detail::kMaxJoints)) {
    fail("NumMarkers must be a whole number from 1 to " + std::to_string(detail::kMaxJoints) + ", got " +
             quote(header.value("nummarkers")),
         header.values_line);
  }
  return n;
}

Unit TrcReader::read_units(const TrcHeader& header) const {
  auto it = header.values.find("units");
  if (it == header.values.end() || it->second.empty()) fail("the header has no Units", header.keys_line);
  Unit unit = Unit::File;
  if (!detail::parse_unit_name(it->second, unit))
    fail("unknown Units " + quote(it->second) + " (mm, cm, m or in)", header.values_line);
  return unit;
}

// Line 4: Frame# Time name - - name - - ...
std::vector<std::string> TrcReader::read_marker_names(const TrcCounts& counts, std::size_t& names_line) {
  if (!cur_.next(line_)) fail("truncated header: no line of marker names", cur_.line_number() + 1);
  names_line = cur_.line_number();
  split_cells(line_, cells_);
  if (cells_.size() < 2 || !detail::iequals(cells_[0], "Frame#") || !detail::iequals(cells_[1], "Time")) {
    fail("the marker-name line must start with 'Frame#' and 'Time', got " + quote(cells_.empty() ? "" : cells_[0]),
         names_line);
  }
  std::vector<std::string> names;
  std::unordered_set<std::string> seen;
  for (std::size_t c = 2; c < cells_.size(); ++c) {
    if (cells_[c].empty()) continue;
    if ((c - 2) % 3 != 0) {
      fail("marker name " + quote(cells_[c]) + " in column " + std::to_string(c + 1) +
               " is not followed by two empty cells (one name per X, Y, Z triple)",
           names_line);
    }
    std::string name = detail::utf8_name(cells_[c]);
    if (!seen.insert(name).second) fail("marker " + quote(name) + " is named twice", names_line);
    names.push_back(std::move(name));
  }
  if (static_cast<double>(names.size()) != counts.markers) {
    fail("NumMarkers says " + std::to_string(static_cast<long>(counts.markers)) + ", the name line has " +
             std::to_string(names.size()) + " markers",
         names_line);
  }
  return names;
}

// Line 5 (X1 Y1 Z1 ..., optional in some writers: a data row may come straight away), then the
// data rows up to the end of the file.
void TrcReader::read_rows(const TrcCounts& counts, const std::vector<std::string>& names, std::size_t names_line,
                          Motion& motion) {
  const std::size_t nm = names.size();
  const std::size_t expected = 2 + 3 * nm;
  const auto num_frames = static_cast<std::size_t>(counts.frames);
  std::vector<double> row(3 * nm);
  std::size_t frames = 0;
  std::size_t last_line = names_line;
  motion.positions.reserve(num_frames * nm * 3);
  motion.observed.reserve(num_frames * nm);
  bool axes_seen = false;
  while (cur_.next(line_)) {
    if (detail::trim(line_).empty()) continue;
    const std::size_t ln = cur_.line_number();
    split_cells(line_, cells_);
    if (!axes_seen && frames == 0 &&
        (cells_.empty() || cells_[0].empty() || std::isalpha(static_cast<unsigned char>(cells_[0][0])))) {
      // The X1 Y1 Z1 line (its first two cells are empty).
      axes_seen = true;
      continue;
    }
    check_row_cells(expected, ln);
    long frame_no = 0;
    if (!detail::parse_long(cells_[0], frame_no)) fail("Frame# must be an integer, got " + quote(cells_[0]), ln);
    if (frames == 0) motion.first_frame = frame_no;
    if (frames + 1 > num_frames) {
      fail("NumFrames says " + std::to_string(static_cast<long>(counts.frames)) + " but the file has more rows", ln);
    }
    read_row_values(names, ln, row, motion);
    ++frames;
    last_line = ln;
  }
  if (frames == 0) fail("no data rows", cur_.line_number() == 0 ? 1 : cur_.line_number());
  if (frames != num_frames) {
    fail("NumFrames says " + std::to_string(static_cast<long>(counts.frames)) + " but the file has " +
             std::to_string(frames) + " rows",
         last_line);
  }
}

void TrcReader::check_row_cells(std::size_t expected, std::size_t ln) const {
  // Trailing empty cells (a separator at the end of the row) are not cells.
  std::size_t n = cells_.size();
  while (n > expected && cells_[n - 1].empty()) --n;
  if (n != expected) {
    fail("row has " + std::to_string(n) + " cells, expected " + std::to_string(expected) +
             " (Frame#, Time and 3 per marker)",
         ln);
  }
}

// The X, Y, Z cells of one data row (line ln): a marker has all 3 or none (blank or NaN).
void TrcReader::read_row_values(const std::vector<std::string>& names, std::size_t ln, std::vector<double>& row,
                                Motion& motion) const {
  for (std::size_t j = 0; j < names.size(); ++j) {
    int present = 0;
    for (int a = 0; a < 3; ++a) {
      const std::string_view cell = cells_[2 + 3 * j + static_cast<std::size_t>(a)];
      double v = std::numeric_limits<double>::quiet_NaN();
      if (!cell.empty() && !is_nan_text(cell)) {
        if (!detail::parse_double(cell, v))
          fail("marker " + quote(names[j]) + ": " + quote(cell) + " is not a number", ln);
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
}

}  // namespace

Motion read_trc(const std::string& path) { return parse_trc(detail::read_file_bytes(path), path); }

Motion parse_trc(std::string_view bytes, const std::string& source) { return TrcReader(bytes, source).read(); }

namespace {

// The arrays, frame rate and unit a TRC file needs (ArgumentError / DataError otherwise).
void check_trc_writable(const Motion& motion, char sep) {
  const std::size_t nm = motion.joints();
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
}

void check_trc_names(const Motion& motion) {
  for (const std::string& n : motion.skeleton.names()) {
    if (n.find_first_of("\t,\r\n") != std::string::npos || n != detail::trim(n) || n.empty()) {
      throw DataError("marker name " + quote(n) + " cannot be written to TRC (tab, comma, newline or edge blanks)",
                      motion.source);
    }
  }
}

// For TrcMissing::Refuse: a DataError at the first missing marker.
void check_no_gaps(const Motion& motion) {
  for (std::size_t f = 0; f < motion.frames(); ++f) {
    for (std::size_t j = 0; j < motion.joints(); ++j) {
      if (!motion.is_observed(f, j)) {
        throw DataError("NaN-free TRC requested but marker " + quote(motion.skeleton.name(j)) +
                            " is missing in frame " + std::to_string(f) + " (fill the gaps first)",
                        motion.source);
      }
    }
  }
}

// The Frame# of the first row (1 unless the clip starts later).
int64_t first_trc_frame(const Motion& motion) {
  const int64_t first = motion.first_frame >= 1 ? motion.first_frame : 1;
  if (first > std::numeric_limits<int64_t>::max() - static_cast<int64_t>(motion.frames())) {
    throw DataError("frame numbers from first_frame " + std::to_string(first) + " overflow", motion.source);
  }
  return first;
}

// Appends `cells` to `text`, `sep` between them.
void append_cells(std::string& text, char sep, std::initializer_list<std::string_view> cells) {
  bool first = true;
  for (std::string_view c : cells) {
    if (!first) text += sep;
    text += c;
    first = false;
  }
}

// Lines 1 to 3: the file type and name, the keys and their values.
void append_trc_keys(std::string& text, const Motion& motion, char sep, const std::string& name, int64_t first) {
  const std::string nf = std::to_string(motion.frames());
  std::string rate;
  detail::append_double(rate, motion.fps);
  append_cells(text, sep, {"PathFileType", "4", "(X/Y/Z)", name});
  text += "\n";
  append_cells(text, sep,
               {"DataRate", "CameraRate", "NumFrames", "NumMarkers", "Units", "OrigDataRate", "OrigDataStartFrame",
                "OrigNumFrames"});
  text += "\n";
  append_cells(
      text, sep,
      {rate, rate, nf, std::to_string(motion.joints()), to_string(motion.unit), rate, std::to_string(first), nf});
  text += "\n";
}

// Lines 4 and 5: the marker names (each over its X, Y, Z triple), the axis labels, a blank line.
void append_trc_names(std::string& text, const Motion& motion, char sep) {
  text += "Frame#";
  text += sep;
  text += "Time";
  for (const std::string& n : motion.skeleton.names()) {
    text += sep;
    text += n;
    text += sep;
    text += sep;
  }
  text += "\n";
  text += sep;
  for (std::size_t j = 0; j < motion.joints(); ++j) {
    for (const char* axis : {"X", "Y", "Z"}) {
      text += sep;
      text += axis;
      text += std::to_string(j + 1);
    }
  }
  text += "\n\n";
}

// One data row: Frame#, Time, then X, Y, Z per marker (blank or NaN when missing).
void append_trc_row(std::string& text, const Motion& motion, std::size_t f, int64_t first, char sep,
                    TrcMissing missing) {
  text += std::to_string(first + static_cast<int64_t>(f));
  text += sep;
  detail::append_double(text, static_cast<double>(f) / motion.fps);
  for (std::size_t j = 0; j < motion.joints(); ++j) {
    const bool seen = motion.is_observed(f, j);
    for (int a = 0; a < 3; ++a) {
      text += sep;
      if (!seen) {
        if (missing == TrcMissing::NaN) text += "NaN";
        continue;
      }
      const double v = motion.at(f, j, a);
      if (!std::isfinite(v)) {
        throw DataError("observed value of marker " + quote(motion.skeleton.name(j)) + " in frame " +
                            std::to_string(f) + " is not finite",
                        motion.source);
      }
      detail::append_double(text, v);
    }
  }
  text += "\n";
}

}  // namespace

void write_trc(const Motion& input, std::ostream& out, const TrcWriteOptions& options, const std::string& name) {
  // File units of known size (CMU ASF/AMC) are written in millimetres.
  Motion converted;
  if (input.unit == Unit::File && input.file_unit_metres > 0.0) converted = convert_units(input, Unit::Millimetre);
  const Motion& motion = converted.joints() ? converted : input;
  const char sep = options.separator;
  check_trc_writable(motion, sep);
  check_trc_names(motion);
  if (options.missing == TrcMissing::Refuse) check_no_gaps(motion);
  const int64_t first = first_trc_frame(motion);
  std::string text;
  append_trc_keys(text, motion, sep, name, first);
  append_trc_names(text, motion, sep);
  out << text;
  for (std::size_t f = 0; f < motion.frames(); ++f) {
    text.clear();
    append_trc_row(text, motion, f, first, sep, options.missing);
    out << text;
  }
}

void write_trc(const Motion& motion, const std::string& path, const TrcWriteOptions& options) {
  std::ostringstream out;
  write_trc(motion, out, options, std::filesystem::path(path).filename().string());
  write_file_atomic(path, out.str());
}

}  // namespace ban::io
