#include "ban/io/csv.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <unordered_map>

#include "ban/error.hpp"
#include "text.hpp"

namespace ban::io {

namespace {

using detail::quote;
using detail::StreamLines;

// Splits a line at commas (no quoting: see docs/formats.md); cells are trimmed.
void split_commas(std::string_view line, std::vector<std::string_view>& out) { detail::split_at(line, ',', out); }

bool is_nan_text(std::string_view cell) {
  if (!cell.empty() && (cell.front() == '-' || cell.front() == '+')) cell.remove_prefix(1);
  return detail::iequals(cell, "nan");
}

// "# key=value" comments that the reader understands.
void read_comment(std::string_view body, const StreamLines& cur, Motion& motion, bool& have_fps, bool& have_units,
                  bool& have_scale) {
  body.remove_prefix(1);  // '#'
  body = detail::trim(body);
  const std::size_t eq = body.find('=');
  if (eq == std::string_view::npos) return;
  const std::string key = detail::lower(detail::trim(body.substr(0, eq)));
  const std::string_view value = detail::trim(body.substr(eq + 1));
  auto fail = [&](const std::string& m) { throw ParseError(m, cur.source(), cur.line_number()); };
  if (key == "fps") {
    double fps = 0.0;
    if (!detail::parse_double(value, fps) || !(fps > 0.0) || !std::isfinite(fps)) {
      fail("fps must be a positive number, got " + quote(value));
    }
    if (have_fps && fps != motion.fps) fail("fps given twice with different values");
    motion.fps = fps;
    have_fps = true;
  } else if (key == "units") {
    Unit u = Unit::File;
    try {
      u = parse_unit(value);
    } catch (const ArgumentError&) {
      fail("unknown units " + quote(value) + " (use mm, cm, m, in or file)");
    }
    if (have_units && u != motion.unit) fail("units given twice with different values");
    motion.unit = u;
    have_units = true;
  } else if (key == "up") {
    try {
      motion.up = parse_up_axis(value);
    } catch (const ArgumentError&) {
      fail("unknown up axis " + quote(value) + " (use +x, -x, +y, -y, +z or -z)");
    }
  } else if (key == "file_unit_metres") {
    double s = 0.0;
    if (!detail::parse_double(value, s) || !(s > 0.0) || !std::isfinite(s)) {
      fail("file_unit_metres must be a positive number, got " + quote(value));
    }
    if (have_scale && s != motion.file_unit_metres) fail("file_unit_metres given twice with different values");
    motion.file_unit_metres = s;
    have_scale = true;
  }
}

// Reads a CSV stream line by line: '#' comments, one header line of <joint>_x/_y/_z columns, then
// data rows. `size_hint`: the stream's size in bytes if known (0 if not), for reserving memory.
class CsvReader {
 public:
  CsvReader(std::istream& in, std::size_t size_hint, const std::string& source, const Skeleton* skeleton)
      : size_hint_(size_hint), cur_(in, source), source_(source), skeleton_(skeleton) {
    motion_.source = source;
  }
  Motion read();

 private:
  void read_header();
  std::vector<std::string> header_joints(std::unordered_map<std::string, std::size_t>& joint_index);
  void map_columns(const std::unordered_map<std::string, std::size_t>& joint_index);
  void reserve_rows(std::size_t row_bytes);
  void read_row();
  void check_consecutive(long frame) const;
  void read_cells();
  void store_row();
  void finish() const;

  std::size_t size_hint_;
  StreamLines cur_;
  const std::string& source_;
  const Skeleton* skeleton_;
  Motion motion_;
  bool have_fps_ = false, have_units_ = false, have_scale_ = false;

  // Column layout, from the header.
  std::size_t columns_ = 0;
  std::vector<int> column_joint_;  // output joint per column (-1 for the frame column)
  std::vector<int> column_axis_;
  std::size_t header_line_ = 0;
  std::size_t nj_ = 0;
  std::vector<std::string_view> cells_;

  std::vector<double> row_values_;
  std::vector<std::uint8_t> row_present_;
  long last_frame_ = 0;  // the previous row's frame number
  std::size_t frames_ = 0;
};

Motion CsvReader::read() {
  std::string_view line;
  while (cur_.next(line)) {
    const std::string_view body = detail::trim(line);
    if (body.empty()) continue;
    if (body.front() == '#') {
      read_comment(body, cur_, motion_, have_fps_, have_units_, have_scale_);
      continue;
    }
    split_commas(body, cells_);
    if (header_line_ == 0) {
      read_header();
    } else {
      if (frames_ == 0) reserve_rows(line.size() + 1);
      read_row();
    }
  }
  finish();
  return std::move(motion_);
}

void CsvReader::read_header() {
  header_line_ = cur_.line_number();
  if (cells_[0] != "frame") {
    throw ParseError("the first column must be 'frame', got " + quote(cells_[0]), source_, header_line_);
  }
  columns_ = cells_.size();
  if (columns_ == 1) throw ParseError("header has no joint columns", source_, header_line_);
  if ((columns_ - 1) / 3 > detail::kMaxJoints) {
    throw LimitError("more than " + std::to_string(detail::kMaxJoints) + " joints", source_, header_line_);
  }
  column_joint_.assign(columns_, -1);
  column_axis_.assign(columns_, -1);
  std::unordered_map<std::string, std::size_t> joint_index;
  const std::vector<std::string> csv_joints = header_joints(joint_index);
  if (skeleton_) {
    motion_.skeleton = *skeleton_;
  } else {
    motion_.skeleton = Skeleton(csv_joints, std::vector<int>(csv_joints.size(), -1));
  }
  nj_ = motion_.skeleton.size();
  map_columns(joint_index);
  row_values_.resize(nj_ * 3);
  row_present_.resize(nj_ * 3);
}

// Room for the rows the stream holds if they are as long as the first (`row_bytes`, its ending
// included), with a margin, so that appending them seldom copies; never more than a stream of
// rows of the least possible length (a comma per value, a digit and the line end) could hold.
// Only memory is reserved; the limits stay in read_row.
void CsvReader::reserve_rows(std::size_t row_bytes) {
  if (size_hint_ == 0) return;
  const std::size_t like_first = size_hint_ / row_bytes;
  const std::size_t rows = std::min({like_first + like_first / 8 + 16, size_hint_ / (3 * nj_ + 2) + 1,
                                     detail::kMaxFrames, detail::kMaxFrameJointValues / nj_});
  motion_.positions.reserve(rows * nj_ * 3);
  motion_.observed.reserve(rows * nj_);
}

// The joints the header names, in order of first column (`joint_index`: name -> position), each
// with exactly one _x, _y and _z column; sets column_axis_.
std::vector<std::string> CsvReader::header_joints(std::unordered_map<std::string, std::size_t>& joint_index) {
  std::vector<std::string> csv_joints;
  std::vector<std::array<int, 3>> have;
  for (std::size_t c = 1; c < columns_; ++c) {
    const std::string_view name = cells_[c];
    const std::size_t us = name.rfind('_');
    if (us == std::string_view::npos || us == 0 || us + 2 != name.size() || name[us + 1] < 'x' || name[us + 1] > 'z') {
      throw ParseError("column " + std::to_string(c + 1) + " " + quote(name) + " is not <joint>_x, _y or _z", source_,
                       header_line_);
    }
    const std::string joint = detail::utf8_name(name.substr(0, us));
    auto [it, added] = joint_index.emplace(joint, csv_joints.size());
    if (added) {
      csv_joints.push_back(joint);
      have.push_back({-1, -1, -1});
    }
    const int axis = name[us + 1] - 'x';
    int& slot = have[it->second][static_cast<std::size_t>(axis)];
    if (slot >= 0) throw ParseError("duplicate column " + quote(name), source_, header_line_);
    slot = static_cast<int>(c);
    column_axis_[c] = axis;
  }
  for (std::size_t j = 0; j < csv_joints.size(); ++j) {
    for (int a = 0; a < 3; ++a) {
      if (have[j][static_cast<std::size_t>(a)] < 0) {
        throw ParseError(
            "joint " + quote(csv_joints[j]) + " has no _" + std::string(1, static_cast<char>('x' + a)) + " column",
            source_, header_line_);
      }
    }
  }
  return csv_joints;
}

// column_joint_: each column's joint in the output skeleton (the given one, or the header's).
void CsvReader::map_columns(const std::unordered_map<std::string, std::size_t>& joint_index) {
  for (std::size_t c = 1; c < columns_; ++c) {
    const std::string_view name = cells_[c];
    const std::string joint = detail::utf8_name(name.substr(0, name.rfind('_')));
    if (skeleton_) {
      auto found = skeleton_->find(joint);
      if (!found) {
        throw SkeletonError("joint " + quote(joint) + " is not in the skeleton", source_, header_line_);
      }
      column_joint_[c] = static_cast<int>(*found);
    } else {
      column_joint_[c] = static_cast<int>(joint_index.at(joint));
    }
  }
}

// A data row.
void CsvReader::read_row() {
  if (cells_.size() != columns_) {
    throw ParseError("row has " + std::to_string(cells_.size()) + " cells, the header has " + std::to_string(columns_),
                     source_, cur_.line_number());
  }
  long frame = 0;
  if (!detail::parse_long(cells_[0], frame)) {
    throw ParseError("frame must be an integer, got " + quote(cells_[0]), source_, cur_.line_number());
  }
  if (frames_ == 0) {
    motion_.first_frame = frame;
  } else {
    check_consecutive(frame);
  }
  last_frame_ = frame;
  if (frames_ >= detail::kMaxFrames || (frames_ + 1) * nj_ > detail::kMaxFrameJointValues) {
    throw LimitError("more than " + std::to_string(detail::kMaxFrames) + " frames", source_, cur_.line_number());
  }
  read_cells();
  store_row();
  ++frames_;
}

// Every row after the first must follow the previous one.
void CsvReader::check_consecutive(long frame) const {
  if (last_frame_ == std::numeric_limits<long>::max() || frame != last_frame_ + 1) {
    const std::string expected =
        last_frame_ == std::numeric_limits<long>::max() ? "none" : std::to_string(last_frame_ + 1);
    throw ParseError(
        "frame " + std::to_string(frame) + " where " + expected + " was expected (frames must be consecutive)", source_,
        cur_.line_number());
  }
}

// The row's numbers into row_values_ / row_present_ (empty and nan cells are absent).
void CsvReader::read_cells() {
  std::fill(row_present_.begin(), row_present_.end(), 0);
  for (std::size_t c = 1; c < columns_; ++c) {
    const std::string_view cell = cells_[c];
    const std::size_t k = static_cast<std::size_t>(column_joint_[c]) * 3 + static_cast<std::size_t>(column_axis_[c]);
    if (cell.empty() || is_nan_text(cell)) continue;
    double v = 0.0;
    if (!detail::parse_double(cell, v)) {
      throw ParseError("column " + std::to_string(c + 1) + " is not a number: " + quote(cell), source_,
                       cur_.line_number());
    }
    if (!std::isfinite(v)) {
      throw ParseError("column " + std::to_string(c + 1) + " is infinite: " + quote(cell), source_, cur_.line_number());
    }
    row_values_[k] = v;
    row_present_[k] = 1;
  }
}

// Appends the row as a frame: a joint with all 3 values is observed, one with none is missing.
void CsvReader::store_row() {
  const std::size_t base = motion_.positions.size();
  motion_.positions.resize(base + nj_ * 3, std::numeric_limits<double>::quiet_NaN());
  motion_.observed.resize(frames_ * nj_ + nj_, 0);
  for (std::size_t j = 0; j < nj_; ++j) {
    const int count = row_present_[j * 3] + row_present_[j * 3 + 1] + row_present_[j * 3 + 2];
    if (count == 0) continue;
    if (count != 3) {
      throw ParseError("joint " + quote(motion_.skeleton.name(j)) + " has only " + std::to_string(count) +
                           " of its 3 values (a joint is missing only when all 3 cells are empty or nan)",
                       source_, cur_.line_number());
    }
    for (int a = 0; a < 3; ++a)
      motion_.positions[base + j * 3 + static_cast<std::size_t>(a)] = row_values_[j * 3 + static_cast<std::size_t>(a)];
    motion_.observed[frames_ * nj_ + j] = 1;
  }
}

void CsvReader::finish() const {
  const std::size_t last = std::max<std::size_t>(cur_.line_number(), 1);
  if (header_line_ == 0) {
    throw ParseError(cur_.bytes_read() == 0 ? "empty CSV file" : "CSV file has no header line", source_, last);
  }
  if (frames_ == 0) throw ParseError("CSV file has no data rows", source_, last);
  if (have_scale_ && motion_.unit != Unit::File) {
    throw ParseError("file_unit_metres is only meaningful with units=file", source_, last);
  }
}

}  // namespace

Motion read_csv(const std::string& path, const Skeleton* skeleton) {
  std::size_t size = 0;
  std::ifstream in = detail::open_for_reading(path, size);
  return CsvReader(in, size, path, skeleton).read();
}

Motion parse_csv(std::istream& in, const std::string& source_name, const Skeleton* skeleton) {
  return CsvReader(in, 0, source_name, skeleton).read();
}

void write_csv(const Motion& motion, std::ostream& out) {
  const std::size_t nj = motion.joints();
  if (nj == 0) throw DataError("cannot write a motion with no joints", motion.source);
  if (motion.observed.size() % nj != 0 || motion.positions.size() != motion.observed.size() * 3) {
    throw DataError("motion arrays do not match " + std::to_string(nj) + " joints", motion.source);
  }
  for (const std::string& name : motion.skeleton.names()) {
    if (name.find_first_of(",\r\n#") != std::string::npos || name != detail::trim(name)) {
      throw DataError("joint name " + quote(name) + " cannot be written to CSV (comma, newline, '#' or edge blanks)",
                      motion.source);
    }
  }
  std::string text;
  if (motion.fps > 0.0) {  // no frame rate known: leave it out (a reader then keeps fps = 0)
    text += "# fps=";
    detail::append_double(text, motion.fps);
    text += '\n';
  }
  text += "# units=";
  text += to_string(motion.unit);
  text += '\n';
  if (motion.unit == Unit::File && motion.file_unit_metres > 0.0) {
    text += "# file_unit_metres=";
    detail::append_double(text, motion.file_unit_metres);
    text += '\n';
  }
  if (motion.up != UpAxis::Unknown) {
    text += "# up=";
    text += to_string(motion.up);
    text += '\n';
  }
  text += "frame";
  for (const std::string& name : motion.skeleton.names()) {
    for (const char* axis : {"_x", "_y", "_z"}) {
      text += ',';
      text += name;
      text += axis;
    }
  }
  text += '\n';
  const std::size_t frames = motion.frames();
  if (motion.first_frame > std::numeric_limits<int64_t>::max() - static_cast<int64_t>(frames)) {
    throw DataError("frame numbers from first_frame " + std::to_string(motion.first_frame) + " overflow",
                    motion.source);
  }
  out << text;
  for (std::size_t f = 0; f < frames; ++f) {
    text.clear();
    text += std::to_string(motion.first_frame + static_cast<int64_t>(f));
    for (std::size_t j = 0; j < nj; ++j) {
      const bool seen = motion.is_observed(f, j);
      for (int a = 0; a < 3; ++a) {
        text += ',';
        if (!seen) continue;  // missing: empty cell, never 0
        const double v = motion.at(f, j, a);
        if (!std::isfinite(v)) {
          throw DataError("observed value of joint " + quote(motion.skeleton.name(j)) + " in frame " +
                              std::to_string(f) + " is not finite",
                          motion.source);
        }
        detail::append_double(text, v);
      }
    }
    text += '\n';
    out << text;
  }
  if (!out) throw IoError("write failed", motion.source);
}

void write_csv(const Motion& motion, const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::random_device rd;
  const fs::path tmp = dir / ("." + target.filename().string() + ".tmp" + std::to_string(rd()));
  try {
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      if (!out) throw IoError("cannot create temporary file " + tmp.string(), path);
      write_csv(motion, out);
      out.flush();
      if (!out) throw IoError("write failed", path);
    }
    std::error_code ec;
    fs::rename(tmp, target, ec);
    if (ec) throw IoError("cannot rename temporary file into place: " + ec.message(), path);
  } catch (...) {
    std::error_code ignore;
    fs::remove(tmp, ignore);
    throw;
  }
}

}  // namespace ban::io
