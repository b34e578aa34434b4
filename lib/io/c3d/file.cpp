#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <unordered_set>

#include "ban/error.hpp"
#include "ban/io/c3d.hpp"
#include "ban/util/atomic_file.hpp"
#include "../text.hpp"

namespace ban::io {

namespace c3d {

namespace {

[[noreturn]] void fail(std::size_t at, const std::string& what, const std::string& source) {
  throw ParseError("at byte " + std::to_string(at) + ": " + what, source);
}

// An unsigned count stored in an Int16 (or Byte/Float) parameter.
bool count_of(const Parameters& ps, const char* group, const char* name, std::size_t& value, std::size_t& at) {
  const Parameter* p = ps.find(group, name);
  if (!p || p->type == DataType::Char || p->count() == 0) return false;
  at = p->data_offset;
  if (p->type == DataType::Int16) {
    value = get_u16(ps.processor, p->data.data());
    return true;
  }
  const double v = p->number(ps.processor, 0);
  if (!(v >= 0.0) || v > 1e9) return false;
  value = static_cast<std::size_t>(v);
  return true;
}

// TRIAL:ACTUAL_START_FIELD / ACTUAL_END_FIELD: two 16-bit words, low word first.
bool long_field(const Parameters& ps, const char* name, long long& value) {
  const Parameter* p = ps.find("TRIAL", name);
  if (!p || p->type != DataType::Int16 || p->count() < 2) return false;
  value = static_cast<long long>(get_u16(ps.processor, p->data.data())) +
          (static_cast<long long>(get_u16(ps.processor, p->data.data() + 2)) << 16);
  return true;
}

std::string first_string(const Parameters& ps, const char* group, const char* name) {
  const Parameter* p = ps.find(group, name);
  if (!p || p->type != DataType::Char) return {};
  const std::vector<std::string> s = p->strings();
  return s.empty() ? std::string() : std::string(detail::trim(s[0]));
}

bool observed_in_file(const File& file, std::size_t f, std::size_t j) {
  if (!file.data.valid(f, j)) return false;
  const float* v = &file.data.xyz[(f * file.data.layout.points + j) * 3];
  if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) return false;
  if (file.zero_is_missing && v[0] == 0.0f && v[1] == 0.0f && v[2] == 0.0f) return false;
  return true;
}

float to_float(double v, const std::string& name, std::size_t frame, const std::string& source) {
  if (!std::isfinite(v) || std::fabs(v) > static_cast<double>(std::numeric_limits<float>::max())) {
    throw DataError("observed value of point " + detail::quote(name) + " in frame " + std::to_string(frame) +
                        " cannot be stored as a C3D float",
                    source);
  }
  return static_cast<float>(v);
}

// Where the parameter section starts, from header bytes 1 and 2 (key 0x50, block number).
std::size_t parameter_start(std::string_view bytes, const std::string& source) {
  if (bytes.size() < Header::kBytes) {
    fail(bytes.size(), "the file ends inside the 512-byte C3D header (" + std::to_string(bytes.size()) + " bytes)",
         source);
  }
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  if (b[1] != 0x50) {
    char buf[8];
    std::snprintf(buf, sizeof buf, "0x%02x", b[1]);
    fail(1, std::string("not a C3D file (header key ") + buf + ", expected 0x50)", source);
  }
  if (b[0] < 2)
    fail(0, "the parameter section is said to start in block " + std::to_string(b[0]) + " (the header is block 1)",
         source);
  return (static_cast<std::size_t>(b[0]) - 1) * 512;
}

// Points per frame: header word 2 and POINT:USED must agree.
std::size_t point_count(const Parameters& ps, const Header& h, const std::string& source) {
  std::size_t points = h.points, at = 0;
  std::size_t used = 0;
  if (count_of(ps, "POINT", "USED", used, at) && used != points) {
    fail(at,
         "POINT:USED says " + std::to_string(used) + " points per frame, the header (byte 2) says " +
             std::to_string(points),
         source);
  }
  return points;
}

// Storage: the sign of POINT:SCALE (the header's when absent).
float point_scale(const Parameters& ps, const Header& h, const std::string& source) {
  float scale = h.scale;
  if (const Parameter* p = ps.find("POINT", "SCALE"); p && p->type == DataType::Float && p->count() >= 1) {
    scale = static_cast<float>(p->number(ps.processor, 0));
  }
  if (!std::isfinite(scale)) fail(12, "the point scale is not a finite number", source);
  return scale;
}

// Where the data section starts: header word 9 and POINT:DATA_START must agree, past the
// parameter section (which starts in block parameter_block).
std::size_t data_start(const Parameters& ps, const Header& h, unsigned parameter_block, const std::string& source) {
  std::size_t data_block = h.data_start, at = 0;
  std::size_t ds = 0;
  if (count_of(ps, "POINT", "DATA_START", ds, at) && ds != data_block) {
    fail(at,
         "POINT:DATA_START says block " + std::to_string(ds) + ", the header (byte 16) says block " +
             std::to_string(data_block),
         source);
  }
  if (data_block < 2) fail(16, "the data section is said to start in block " + std::to_string(data_block), source);
  const std::size_t dstart = (data_block - 1) * 512;
  if (data_block <= parameter_block) {
    fail(16,
         "the data section (block " + std::to_string(data_block) +
             ") starts at or before the parameter section (block " + std::to_string(parameter_block) + ")",
         source);
  }
  return dstart;
}

// Frames: header words 4 and 5, or TRIAL:ACTUAL_START_FIELD/ACTUAL_END_FIELD past 65,535.
// Sets `first` (the first frame's number); returns the number of frames.
std::size_t frame_range(const Parameters& ps, const Header& h, std::size_t points, long long& first,
                        const std::string& source) {
  long long last = h.last_frame;
  first = h.first_frame;
  long long tf = 0, tl = 0;
  if (long_field(ps, "ACTUAL_START_FIELD", tf) && long_field(ps, "ACTUAL_END_FIELD", tl) && tl >= tf && tf >= 1) {
    first = tf;
    last = tl;
  }
  if (last + 1 < first) {
    fail(8, "the last frame (" + std::to_string(last) + ") comes before the first (" + std::to_string(first) + ")",
         source);
  }
  const std::size_t frames = static_cast<std::size_t>(last - first + 1);
  if (frames > detail::kMaxFrames) {
    throw LimitError("at byte 8: more than " + std::to_string(detail::kMaxFrames) + " frames", source);
  }
  if (points > 0 && frames > detail::kMaxFrameJointValues / points) {
    throw LimitError("at byte 2: frames x points exceeds " + std::to_string(detail::kMaxFrameJointValues), source);
  }
  return frames;
}

// Labels: POINT:LABELS, LABELS2, LABELS3, ... in order; made non-empty and unique.
std::vector<std::string> point_labels(const Parameters& ps, std::size_t points) {
  std::vector<std::string> labels;
  for (int k = 1; labels.size() < points; ++k) {
    const std::string name = k == 1 ? "LABELS" : "LABELS" + std::to_string(k);
    const Parameter* p = ps.find("POINT", name);
    if (!p) break;
    for (std::string& s : p->strings()) labels.push_back(detail::utf8_name(detail::trim(s)));
  }
  labels.resize(points);
  std::unordered_set<std::string> seen;
  for (std::size_t j = 0; j < points; ++j) {
    std::string base = labels[j].empty() ? "POINT" + std::to_string(j + 1) : labels[j];
    std::string name = base;
    for (int k = 2; !seen.insert(name).second; ++k) name = base + "_" + std::to_string(k);
    labels[j] = name;
  }
  return labels;
}

// The labels that POINT:ANGLES, FORCES, MOMENTS, POWERS, SCALARS and REACTIONS name (string
// parameters; any other type is ignored), in the order of `labels`.
std::vector<std::string> labels_of_quantities(const Parameters& ps, const std::vector<std::string>& labels) {
  std::unordered_set<std::string> named;
  for (const char* group : {"ANGLES", "FORCES", "MOMENTS", "POWERS", "SCALARS", "REACTIONS"}) {
    const Parameter* p = ps.find("POINT", group);
    if (!p || p->type != DataType::Char) continue;
    for (std::string& s : p->strings()) named.insert(detail::utf8_name(detail::trim(s)));
  }
  std::vector<std::string> out;
  for (const std::string& l : labels)
    if (named.count(l)) out.push_back(l);
  return out;
}

// Units, rate and manufacturer, from the POINT and MANUFACTURER groups (the header's rate as
// fallback).
void read_point_info(File& file) {
  const Parameters& ps = file.parameters;
  // POINT:UNITS absent: millimetres (the C3D default); present but blank: unknown (Unit::File).
  file.units = ps.find("POINT", "UNITS") ? first_string(ps, "POINT", "UNITS") : std::string("mm");
  file.rate = file.header.rate;
  if (const Parameter* p = ps.find("POINT", "RATE"); p && p->type == DataType::Float && p->count() >= 1) {
    const double r = p->number(ps.processor, 0);
    if (std::isfinite(r) && r > 0.0) file.rate = r;
  }
  if (!std::isfinite(file.rate) || file.rate < 0.0) file.rate = 0.0;
  file.manufacturer = first_string(ps, "MANUFACTURER", "COMPANY");
  // Motion Analysis (EVa, Cortex) write (0, 0, 0) with a valid residual for a marker that was
  // not seen; no other system does so on purpose (docs/formats.md).
  file.zero_is_missing = detail::lower(file.manufacturer).find("motion analysis") != std::string::npos;
}

}  // namespace

File File::read(const std::string& path) { return parse(detail::read_file_bytes(path), path); }

File File::parse(std::string_view bytes, const std::string& source) {
  File file;
  file.source = source;
  const std::size_t pstart = parameter_start(bytes, source);
  file.parameters = Parameters::parse(bytes, pstart, source);
  const Parameters& ps = file.parameters;
  file.header = Header::parse(bytes, ps.processor, source);
  const Header& h = file.header;
  const std::size_t points = point_count(ps, h, source);
  const float scale = point_scale(ps, h, source);
  const auto parameter_block = static_cast<unsigned char>(bytes[0]);
  const std::size_t dstart = data_start(ps, h, parameter_block, source);
  long long first = 0;
  const std::size_t frames = frame_range(ps, h, points, first, source);
  file.first_frame = first;

  DataLayout layout;
  layout.start = dstart;
  layout.frames = frames;
  layout.points = points;
  layout.analog = h.analog_per_frame;
  layout.is_float = scale < 0.0f;
  layout.scale = scale;
  layout.processor = ps.processor;
  layout.analog_unsigned = detail::iequals(first_string(ps, "ANALOG", "FORMAT"), "UNSIGNED");
  file.data = Data::parse(bytes, layout, source);
  file.labels = point_labels(ps, points);
  file.quantity_labels = labels_of_quantities(ps, file.labels);
  read_point_info(file);
  file.bytes.assign(bytes.data(), bytes.size());
  return file;
}

// POINT:Y_SCREEN, the axis drawn upwards on screen ("+Z" in most labs): the clip's up axis.
UpAxis stated_up(const Parameters& parameters) {
  const Parameter* p = parameters.find("POINT", "Y_SCREEN");
  if (!p) return UpAxis::Unknown;
  try {
    const std::vector<std::string> v = p->strings();
    return v.empty() ? UpAxis::Unknown : parse_up_axis(detail::trim(v.front()));
  } catch (const Error&) {  // not a string, or not an axis: not stated
    return UpAxis::Unknown;
  }
}

Motion to_motion(const File& file) {
  const std::size_t np = file.labels.size();
  const std::size_t nf = file.data.layout.frames;
  Motion m;
  m.skeleton = Skeleton(file.labels, std::vector<int>(np, -1));
  m.fps = file.rate;
  if (!detail::parse_unit_name(file.units, m.unit)) m.unit = Unit::File;
  m.source = file.source;
  m.first_frame = file.first_frame;
  m.up = stated_up(file.parameters);
  m.quantities = file.quantity_labels;
  m.positions.assign(nf * np * 3, std::numeric_limits<double>::quiet_NaN());
  m.observed.assign(nf * np, 0);
  for (std::size_t f = 0; f < nf; ++f) {
    for (std::size_t j = 0; j < np; ++j) {
      if (!observed_in_file(file, f, j)) continue;
      const float* v = &file.data.xyz[(f * np + j) * 3];
      for (int a = 0; a < 3; ++a) m.positions[(f * np + j) * 3 + static_cast<std::size_t>(a)] = v[a];
      m.observed[f * np + j] = 1;
    }
  }
  return m;
}

bool matches(const File& file, const Motion& motion) {
  // A Motion without joints has no frame count (an analog-only file): it matches on names alone.
  return motion.skeleton.names() == file.labels &&
         (file.labels.empty() || motion.frames() == file.data.layout.frames) &&
         motion.positions.size() == motion.observed.size() * 3;
}

std::string rewrite(const File& file, const Motion& input) {
  if (!matches(file, input)) {
    throw DataError("cannot rewrite " + file.source + ": the clip has " + std::to_string(input.joints()) +
                        " points and " + std::to_string(input.frames()) + " frames, the file " +
                        std::to_string(file.labels.size()) + " points and " + std::to_string(file.data.layout.frames) +
                        " frames (or other labels)",
                    input.source);
  }
  Unit unit = Unit::File;
  const Motion* motion = &input;
  Motion converted;
  if (detail::parse_unit_name(file.units, unit)) {
    if (input.unit != unit) {
      converted = convert_units(input, unit);
      motion = &converted;
    }
  } else if (input.unit != Unit::File) {
    throw DataError("cannot rewrite " + file.source + ": its POINT:UNITS " + detail::quote(file.units) +
                        " is not a known unit and the clip is in " + to_string(input.unit),
                    input.source);
  }
  std::string out = file.bytes;
  const DataLayout& layout = file.data.layout;
  const std::size_t np = layout.points;
  const std::size_t wb = layout.word_bytes();
  unsigned char buf[16];
  for (std::size_t f = 0; f < layout.frames; ++f) {
    for (std::size_t j = 0; j < np; ++j) {
      auto* dst = reinterpret_cast<unsigned char*>(&out[layout.point_offset(f, j)]);
      const bool was = observed_in_file(file, f, j);
      if (!motion->is_observed(f, j)) {
        if (was) {
          const float zero[3] = {0, 0, 0};
          Data::encode_point(layout, dst, zero, -1, input.source);
        }
        continue;
      }
      float xyz[3];
      for (int a = 0; a < 3; ++a) xyz[a] = to_float(motion->at(f, j, a), file.labels[j], f, input.source);
      // Unchanged (the same float as decoded from the file): keep every byte, residual and cameras.
      if (was && std::memcmp(xyz, &file.data.xyz[(f * np + j) * 3], sizeof xyz) == 0) continue;
      Data::encode_point(layout, buf, xyz, 0, input.source);  // filled or changed: residual 0, no cameras
      std::memcpy(dst, buf, 4 * wb);
    }
  }
  return out;
}

namespace {

// A clip in file units of known size (CMU ASF/AMC) as millimetres; any other clip as it is.
const Motion& in_millimetres(const Motion& input, Motion& converted) {
  if (input.unit != Unit::File || !(input.file_unit_metres > 0.0)) return input;
  converted = input;
  for (double& v : converted.positions) v *= input.file_unit_metres * 1000.0;
  converted.unit = Unit::Millimetre;
  converted.file_unit_metres = 0.0;
  return converted;
}

// DataError unless C3D can hold the clip; returns the first frame's number.
long long check_encodable(const Motion& motion, const std::string& src) {
  const std::size_t np = motion.joints();
  if (motion.positions.size() != motion.observed.size() * 3 || (np && motion.observed.size() % np != 0)) {
    throw DataError("motion arrays do not match " + std::to_string(np) + " joints", src);
  }
  if (np > 65535) throw DataError("a C3D file holds at most 65535 points", src);
  for (const std::string& name : motion.skeleton.names()) {
    if (name.size() > 120) throw DataError("point label " + detail::quote(name) + " is longer than 120 bytes", src);
  }
  if (!std::isfinite(motion.fps) || motion.fps < 0.0 || motion.fps > 1e9) {
    throw DataError("frame rate " + std::to_string(motion.fps) + " cannot be written to C3D", src);
  }
  const long long first = motion.first_frame >= 1 ? motion.first_frame : 1;
  const long long last = first + static_cast<long long>(motion.frames()) - 1;
  if (last > 0xffffffffLL) throw DataError("frame numbers past 2^32 cannot be written to C3D", src);
  return first;
}

// The observed coordinates as floats (0 where missing), frame-major; `maxabs` their largest size.
std::vector<float> point_floats(const Motion& motion, const std::string& src, float& maxabs) {
  const std::size_t np = motion.joints();
  const std::size_t nf = motion.frames();
  std::vector<float> xyz(nf * np * 3, 0.0f);
  maxabs = 0.0f;
  for (std::size_t f = 0; f < nf; ++f) {
    for (std::size_t j = 0; j < np; ++j) {
      if (!motion.is_observed(f, j)) continue;
      for (int a = 0; a < 3; ++a) {
        const float v = to_float(motion.at(f, j, a), motion.skeleton.name(j), f, src);
        xyz[(f * np + j) * 3 + static_cast<std::size_t>(a)] = v;
        maxabs = std::max(maxabs, std::fabs(v));
      }
    }
  }
  return xyz;
}

// Float storage: a negative scale whose size (largest coordinate / 32000, as the guide asks)
// only scales residuals; never so small that it rounds to -0 (which would mean integers).
float float_scale(float maxabs) {
  const float step = maxabs / 32000.0f;
  return -(step > 1e-10f ? step : 0.01f);
}

std::int16_t u16(long long v) { return static_cast<std::int16_t>(static_cast<std::uint16_t>(v & 0xffff)); }

// POINT:USED, SCALE, RATE, DATA_START (0 until known), FRAMES, UNITS and X_/Y_SCREEN.
void set_point_group(Parameters& ps, const Motion& motion, float scale) {
  const Processor pr = ps.processor;
  const std::size_t np = motion.joints();
  const std::size_t nf = motion.frames();
  const char* units = motion.unit == Unit::File ? "" : to_string(motion.unit);  // POINT:UNITS: mm, cm, m, in
  ps.set("POINT", Parameter::make_ints("USED", {u16(static_cast<long long>(np))}, pr, true, "Number of points"));
  ps.set("POINT", Parameter::make_floats("SCALE", {scale}, pr, true, "Negative: float storage"));
  ps.set("POINT", Parameter::make_floats("RATE", {static_cast<float>(motion.fps)}, pr, true, "Frame rate (Hz)"));
  ps.set("POINT", Parameter::make_ints("DATA_START", {0}, pr, true, "First block of the data section"));
  ps.set("POINT", Parameter::make_ints("FRAMES", {u16(std::min<long long>(static_cast<long long>(nf), 65535))}, pr,
                                       true, "Number of frames"));
  ps.set("POINT", Parameter::make_strings("UNITS", {units}, 2, "Units of the coordinates"));
  if (motion.up != UpAxis::Unknown) {  // the screen's y axis is the clip's up axis
    std::string up = to_string(motion.up);
    for (char& c : up) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    const bool x_up = motion.up == UpAxis::PosX || motion.up == UpAxis::NegX;
    ps.set("POINT", Parameter::make_strings("X_SCREEN", {x_up ? "+Y" : "+X"}, 2, "Axis drawn to the right"));
    ps.set("POINT", Parameter::make_strings("Y_SCREEN", {up}, 2, "Axis drawn upwards"));
  }
}

// POINT:LABELS, DESCRIPTIONS, then LABELS2, DESCRIPTIONS2, ... (255 points each).
void set_point_labels(Parameters& ps, const std::vector<std::string>& names) {
  const std::size_t np = names.size();
  for (std::size_t k = 0; k * 255 < std::max<std::size_t>(np, 1); ++k) {
    const std::size_t lo = k * 255, hi = std::min(np, lo + 255);
    std::vector<std::string> chunk(names.begin() + static_cast<std::ptrdiff_t>(lo),
                                   names.begin() + static_cast<std::ptrdiff_t>(hi));
    const std::string suffix = k == 0 ? "" : std::to_string(k + 1);
    ps.set("POINT", Parameter::make_strings("LABELS" + suffix, chunk, 4));
    ps.set("POINT", Parameter::make_strings("DESCRIPTIONS" + suffix, std::vector<std::string>(chunk.size()), 1));
  }
}

// ANALOG (no channels), TRIAL (the frame range in 32 bits) and MANUFACTURER.
void set_other_groups(Parameters& ps, const Motion& motion, long long first) {
  const Processor pr = ps.processor;
  const long long last = first + static_cast<long long>(motion.frames()) - 1;
  ps.set("ANALOG", Parameter::make_ints("USED", {0}, pr, true, "Number of analog channels"));
  ps.set("ANALOG", Parameter::make_floats("RATE", {static_cast<float>(motion.fps)}, pr, true, "Analog rate (Hz)"));
  ps.set("TRIAL", Parameter::make_ints("ACTUAL_START_FIELD", {u16(first), u16(first >> 16)}, pr, false,
                                       "First frame (low word, high word)"));
  ps.set("TRIAL", Parameter::make_ints("ACTUAL_END_FIELD", {u16(last), u16(last >> 16)}, pr, false,
                                       "Last frame (low word, high word)"));
  ps.set("MANUFACTURER", Parameter::make_strings("COMPANY", {"libban"}));
  ps.set("MANUFACTURER", Parameter::make_strings("SOFTWARE", {"ban"}));
}

// The encoded parameter section, POINT:DATA_START set to the block after it; `data_block` that block.
std::string encode_parameters(Parameters& ps, const std::string& src, std::size_t& data_block) {
  std::string params = ps.encode();
  data_block = 2 + params.size() / 512 + 0;  // header = block 1, parameters from block 2
  if (data_block > 65535) throw DataError("the parameter section is too large", src);
  ps.find("POINT", "DATA_START")->data =
      Parameter::make_ints("X", {u16(static_cast<long long>(data_block))}, ps.processor).data;
  return ps.encode();
}

Header make_header(const Motion& motion, float scale, long long first, std::size_t data_block) {
  const long long last = first + static_cast<long long>(motion.frames()) - 1;
  Header h;
  h.parameter_block = 2;
  h.points = static_cast<std::uint16_t>(motion.joints());
  h.analog_per_frame = 0;
  h.first_frame = static_cast<std::uint16_t>(std::min<long long>(first, 65535));
  h.last_frame = static_cast<std::uint16_t>(std::min<long long>(std::max<long long>(last, 0), 65535));
  h.scale = scale;
  h.data_start = static_cast<std::uint16_t>(data_block);
  h.rate = static_cast<float>(motion.fps);
  return h;
}

// The data section: float points, residual 0 when observed and -1 when missing.
std::string encode_points(const Motion& motion, const std::vector<float>& xyz, float scale, Processor pr,
                          const std::string& src) {
  const std::size_t np = motion.joints();
  const std::size_t nf = motion.frames();
  DataLayout layout;
  layout.start = 0;
  layout.frames = nf;
  layout.points = np;
  layout.is_float = true;
  layout.scale = scale;
  layout.processor = pr;
  std::string data(nf * layout.frame_bytes(), '\0');
  for (std::size_t f = 0; f < nf; ++f) {
    for (std::size_t j = 0; j < np; ++j) {
      auto* dst = reinterpret_cast<unsigned char*>(&data[layout.point_offset(f, j)]);
      Data::encode_point(layout, dst, &xyz[(f * np + j) * 3], motion.is_observed(f, j) ? 0 : -1, src);
    }
  }
  return data;
}

}  // namespace

std::string encode(const Motion& input) {
  Motion converted;
  const Motion& motion = in_millimetres(input, converted);
  const std::string& src = input.source;
  const long long first = check_encodable(motion, src);
  float maxabs = 0.0f;
  const std::vector<float> xyz = point_floats(motion, src, maxabs);
  const float scale = float_scale(maxabs);
  Parameters ps;
  ps.processor = Processor::Intel;
  ps.first_byte = 1;
  ps.key = 0x50;
  set_point_group(ps, motion, scale);
  set_point_labels(ps, motion.skeleton.names());
  set_other_groups(ps, motion, first);
  std::size_t data_block = 0;
  const std::string params = encode_parameters(ps, src, data_block);
  const auto header = make_header(motion, scale, first, data_block).encode(ps.processor);
  std::string out(reinterpret_cast<const char*>(header.data()), header.size());
  out += params;
  out += encode_points(motion, xyz, scale, ps.processor, src);
  // Whole blocks, as most readers expect.
  out.resize((out.size() + 511) / 512 * 512, '\0');
  return out;
}

}  // namespace c3d

Motion read_c3d(const std::string& path) { return c3d::to_motion(c3d::File::read(path)); }

Motion parse_c3d(std::string_view bytes, const std::string& source) {
  return c3d::to_motion(c3d::File::parse(bytes, source));
}

void write_c3d(const Motion& motion, const std::string& path, const C3dWriteOptions& options) {
  namespace fs = std::filesystem;
  std::string bytes;
  if (options.rewrite_source && detail::lower(fs::path(motion.source).extension().string()) == ".c3d") {
    std::error_code ec;
    if (fs::is_regular_file(motion.source, ec)) {
      const c3d::File source = c3d::File::read(motion.source);
      if (c3d::matches(source, motion)) bytes = c3d::rewrite(source, motion);
    }
  }
  if (bytes.empty()) bytes = c3d::encode(motion);
  write_file_atomic(path, bytes);
}

}  // namespace ban::io
