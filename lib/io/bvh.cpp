#include "ban/io/bvh.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <unordered_set>

#include "ban/error.hpp"
#include "rotation.hpp"
#include "text.hpp"

namespace ban::io {

namespace {

using detail::LineCursor;
using detail::Mat3;
using detail::quote;
using detail::Vec3;

constexpr double kPi = 3.14159265358979323846;

// Tokens of the HIERARCHY section with their line numbers (tokens may share a line, e.g. "{").
class TokenStream {
 public:
  explicit TokenStream(LineCursor& cur) : cur_(cur) {}

  // False at end of input. After MOTION has been read the caller switches to lines.
  bool next(std::string_view& tok) {
    while (true) {
      tok = detail::next_token(rest_);
      if (!tok.empty()) {
        line_ = cur_.line_number();
        return true;
      }
      std::string_view line;
      if (!cur_.next(line)) return false;
      rest_ = line;
    }
  }
  std::string_view expect(const char* what) {
    std::string_view tok;
    if (!next(tok))
      throw ParseError(std::string("unexpected end of file: expected ") + what, cur_.source(), cur_.line_number());
    return tok;
  }
  double number(const char* what) {
    std::string_view tok = expect(what);
    double v = 0.0;
    if (!detail::parse_double(tok, v) || !std::isfinite(v)) {
      fail(std::string("expected a finite number for ") + what + ", got " + quote(tok));
    }
    return v;
  }
  [[noreturn]] void fail(const std::string& message) const { throw ParseError(message, cur_.source(), line_); }
  std::size_t line() const { return line_; }
  // Anything left on the current line after the last token.
  std::string_view rest_of_line() const { return detail::trim(rest_); }
  void drop_rest_of_line() { rest_ = {}; }

 private:
  LineCursor& cur_;
  std::string_view rest_;
  std::size_t line_ = 0;
};

struct Node {
  std::string name;
  int parent = -1;  // node index
  bool end_site = false;
  Vec3 offset{0, 0, 0};
  // Channels: 0..2 = X/Y/Z position, 3..5 = X/Y/Z rotation.
  std::vector<int> channels;
  std::size_t first_channel = 0;  // column of its first channel in a frame line
  std::size_t line = 0;
};

int channel_code(std::string_view name) {
  static const char* const kNames[6] = {"xposition", "yposition", "zposition", "xrotation", "yrotation", "zrotation"};
  for (int i = 0; i < 6; ++i) {
    if (detail::iequals(name, kNames[i])) return i;
  }
  return -1;
}

// Frame lines go on past the declared count, from `line` on: a warning, or an error when strict.
void extra_frame_lines(const BvhOptions& options, long frames, const std::string& source, std::size_t line) {
  const std::string declared = "'Frames: " + std::to_string(frames) + "'";
  if (options.strict_frame_count) {
    throw ParseError("more frame lines than " + declared + " (strict frame count)", source, line);
  }
  const ParseError warning("more frame lines than " + declared + ": read " + std::to_string(frames) +
                               " frames, ignored the lines from here on",
                           source, line);
  if (options.warning)
    options.warning(warning);
  else
    std::fprintf(stderr, "warning: %s\n", warning.what());
}

Motion parse_bvh_buffer(std::string_view bytes, const std::string& source, const BvhOptions& options) {
  LineCursor cur(bytes, source);
  TokenStream ts(cur);
  std::string_view tok;
  if (!ts.next(tok)) throw ParseError("empty BVH file", source, std::max<std::size_t>(cur.line_number(), 1));
  if (!detail::iequals(tok, "HIERARCHY")) ts.fail("expected HIERARCHY, got " + quote(tok));

  std::vector<Node> nodes;
  std::size_t total_channels = 0, joint_count = 0;
  std::unordered_set<std::string> names;
  // Open braces: node index per level.
  std::vector<int> open;
  bool saw_motion = false;
  while (ts.next(tok)) {
    if (detail::iequals(tok, "MOTION")) {
      if (!open.empty())
        ts.fail("MOTION inside an unclosed joint " + quote(nodes[static_cast<std::size_t>(open.back())].name) +
                " (unbalanced braces)");
      if (!ts.rest_of_line().empty()) ts.fail("unexpected text after MOTION");
      saw_motion = true;
      break;
    }
    const bool is_root = detail::iequals(tok, "ROOT");
    const bool is_joint = detail::iequals(tok, "JOINT");
    const bool is_end = detail::iequals(tok, "End");
    if (tok == "}") {
      if (open.empty()) ts.fail("'}' without a matching '{' (unbalanced braces)");
      open.pop_back();
      continue;
    }
    if (!is_root && !is_joint && !is_end) ts.fail("expected ROOT, JOINT, End Site, '}' or MOTION, got " + quote(tok));
    if (is_root && !open.empty()) ts.fail("ROOT inside another joint");
    if ((is_joint || is_end) && open.empty())
      ts.fail(std::string(is_joint ? "JOINT" : "End Site") + " outside any ROOT");
    if (!open.empty() && nodes[static_cast<std::size_t>(open.back())].end_site)
      ts.fail("an End Site cannot have children");
    Node node;
    node.line = ts.line();
    node.parent = open.empty() ? -1 : open.back();
    if (is_end) {
      std::string_view site = ts.expect("Site");
      if (!detail::iequals(site, "Site")) ts.fail("expected 'End Site', got 'End " + std::string(site) + "'");
      node.end_site = true;
      node.name = nodes[static_cast<std::size_t>(node.parent)].name + "_end";
    } else {
      const std::string_view name = ts.expect("a joint name");
      if (name == "{") ts.fail("joint has no name");
      node.name = detail::utf8_name(name);
    }
    if (open.size() + 1 > detail::kMaxDepth) {
      throw LimitError("hierarchy deeper than " + std::to_string(detail::kMaxDepth) + " levels", source, ts.line());
    }
    if (!node.end_site || options.include_end_sites) {
      if (!names.insert(node.name).second) ts.fail("duplicate joint name " + quote(node.name));
    }
    if (!node.end_site && ++joint_count > detail::kMaxJoints) {
      throw LimitError("more than " + std::to_string(detail::kMaxJoints) + " joints", source, ts.line());
    }
    if (nodes.size() >= 4 * detail::kMaxJoints) {
      throw LimitError("more than " + std::to_string(4 * detail::kMaxJoints) + " hierarchy nodes", source, ts.line());
    }
    if (ts.expect("'{'") != "{") ts.fail("expected '{' after " + quote(node.name));
    std::string_view key = ts.expect("OFFSET");
    if (!detail::iequals(key, "OFFSET")) ts.fail("expected OFFSET in " + quote(node.name) + ", got " + quote(key));
    for (int a = 0; a < 3; ++a) node.offset[static_cast<std::size_t>(a)] = ts.number("OFFSET");
    if (!node.end_site) {
      key = ts.expect("CHANNELS");
      if (!detail::iequals(key, "CHANNELS"))
        ts.fail("expected CHANNELS in " + quote(node.name) + ", got " + quote(key));
      long count = 0;
      std::string_view count_tok = ts.expect("a channel count");
      if (!detail::parse_long(count_tok, count) || count < 0 || count > 6) {
        ts.fail("channel count must be 0..6, got " + quote(count_tok));
      }
      bool seen[6] = {false, false, false, false, false, false};
      for (long c = 0; c < count; ++c) {
        std::string_view ch = ts.expect("a channel name");
        const int code = channel_code(ch);
        if (code < 0) ts.fail("unknown channel " + quote(ch) + " (use Xposition..Zrotation)");
        if (seen[code]) ts.fail("channel " + quote(ch) + " listed twice");
        seen[code] = true;
        node.channels.push_back(code);
      }
      node.first_channel = total_channels;
      total_channels += node.channels.size();
    }
    open.push_back(static_cast<int>(nodes.size()));
    nodes.push_back(std::move(node));
  }
  if (!saw_motion) {
    if (!open.empty()) {
      throw ParseError("end of file inside joint " + quote(nodes[static_cast<std::size_t>(open.back())].name) +
                           " (unbalanced braces)",
                       source, cur.line_number());
    }
    throw ParseError("missing MOTION section", source, cur.line_number());
  }
  if (joint_count == 0) throw ParseError("BVH hierarchy has no joints", source, cur.line_number());

  // MOTION header: "Frames: N" and "Frame Time: t", each on its own line.
  std::string_view line;
  auto next_content_line = [&](const char* what) {
    while (cur.next(line)) {
      line = detail::trim(line);
      if (!line.empty()) return;
    }
    throw ParseError(std::string("unexpected end of file: expected ") + what, source, cur.line_number());
  };
  next_content_line("'Frames:'");
  long frames = 0;
  {
    std::string_view rest = line;
    std::string_view key = detail::next_token(rest);
    std::string_view value = detail::trim(rest);
    if (detail::iequals(key, "Frames") && !value.empty() && value.front() == ':')
      value = detail::trim(value.substr(1));
    else if (!detail::iequals(key, "Frames:"))
      throw ParseError("expected 'Frames: N', got " + quote(line), source, cur.line_number());
    if (!detail::parse_long(value, frames) || frames < 0) {
      throw ParseError("frame count must be a non-negative integer, got " + quote(value), source, cur.line_number());
    }
    if (frames == 0) throw ParseError("BVH file has no frames (Frames: 0)", source, cur.line_number());
    if (static_cast<std::size_t>(frames) > detail::kMaxFrames ||
        static_cast<std::size_t>(frames) * nodes.size() > detail::kMaxFrameJointValues) {
      throw LimitError("more than " + std::to_string(detail::kMaxFrames) + " frames (or frames x joints too large)",
                       source, cur.line_number());
    }
  }
  next_content_line("'Frame Time:'");
  double frame_time = 0.0;
  {
    std::string_view rest = line;
    std::string_view k1 = detail::next_token(rest);
    std::string_view k2 = detail::next_token(rest);
    if (!detail::iequals(k1, "Frame") || !detail::iequals(k2, "Time:")) {
      throw ParseError("expected 'Frame Time: t', got " + quote(line), source, cur.line_number());
    }
    std::string_view value = detail::trim(rest);
    if (!detail::parse_double(value, frame_time) || !(frame_time > 0.0) || !std::isfinite(frame_time)) {
      throw ParseError("frame time must be a positive number, got " + quote(value), source, cur.line_number());
    }
  }
  // Frame times are written with few digits (.0083333 for 120 Hz): a rate within 0.1 % of a
  // whole number is taken to be that number.
  double fps = 1.0 / frame_time;
  if (!std::isfinite(fps)) {  // a denormal frame time such as 5e-324
    throw ParseError("frame time is too small, got " + quote(line), source, cur.line_number());
  }
  if (std::fabs(fps - std::round(fps)) <= 1e-3 * fps) fps = std::round(fps);

  // Output joints: nodes in file order (parents first), End Sites only when asked.
  std::vector<int> joint_of(nodes.size(), -1);
  std::vector<std::string> jnames;
  std::vector<int> jparents;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (nodes[i].end_site && !options.include_end_sites) continue;
    joint_of[i] = static_cast<int>(jnames.size());
    jnames.push_back(nodes[i].name);
    int p = nodes[i].parent;
    jparents.push_back(p < 0 ? -1 : joint_of[static_cast<std::size_t>(p)]);
  }
  const std::size_t nj = jnames.size();
  Motion motion;
  motion.skeleton = Skeleton(std::move(jnames), std::move(jparents));
  motion.fps = fps;
  motion.up = UpAxis::PosY;  // BVH's convention
  motion.unit = options.unit;
  motion.file_unit_metres = 0.0;
  motion.source = source;
  // Memory grows with the frame lines actually present, not with the declared count: a short
  // file claiming "Frames: 10000000" must not allocate gigabytes before it is found truncated.
  // A frame line holds at least 2 bytes per channel ("0 0 ... 0\n").
  const std::size_t possible_frames = total_channels == 0 ? 0 : (bytes.size() + 1) / (2 * total_channels);
  const std::size_t reserve_frames = std::min(static_cast<std::size_t>(frames), possible_frames);
  motion.positions.reserve(reserve_frames * nj * 3);
  motion.observed.reserve(reserve_frames * nj);

  std::vector<double> values(total_channels);
  std::vector<Mat3> global(nodes.size());
  std::vector<Vec3> pos(nodes.size());
  long frame = 0;
  while (cur.next(line)) {
    std::string_view rest = detail::trim(line);
    if (rest.empty()) continue;
    if (frame >= frames) {
      extra_frame_lines(options, frames, source, cur.line_number());
      break;
    }
    std::size_t n = 0;
    for (std::string_view t = detail::next_token(rest); !t.empty(); t = detail::next_token(rest)) {
      if (n < total_channels) {
        if (!detail::parse_double(t, values[n]) || !std::isfinite(values[n])) {
          throw ParseError("value " + std::to_string(n + 1) + " is not a finite number: " + quote(t), source,
                           cur.line_number());
        }
      }
      ++n;
    }
    if (n != total_channels) {
      throw ParseError("frame has " + std::to_string(n) + " values, the hierarchy has " +
                           std::to_string(total_channels) + " channels",
                       source, cur.line_number());
    }
    // Forward kinematics: local translation = OFFSET with any position channels replacing
    // their component; local rotation = R_first * R_second * ... in channel order.
    motion.positions.resize(motion.positions.size() + nj * 3);
    motion.observed.resize(motion.observed.size() + nj, 1);
    double* out = motion.positions.data() + static_cast<std::size_t>(frame) * nj * 3;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const Node& nd = nodes[i];
      Vec3 t = nd.offset;
      Mat3 r;
      for (std::size_t c = 0; c < nd.channels.size(); ++c) {
        const int code = nd.channels[c];
        const double v = values[nd.first_channel + c];
        if (code < 3)
          t[static_cast<std::size_t>(code)] = v;
        else
          r = r * detail::axis_rotation(code - 3, v * (kPi / 180.0));
      }
      if (nd.parent < 0) {
        pos[i] = t;
        global[i] = r;
      } else {
        const std::size_t p = static_cast<std::size_t>(nd.parent);
        const Vec3 d = global[p] * t;
        pos[i] = {pos[p][0] + d[0], pos[p][1] + d[1], pos[p][2] + d[2]};
        global[i] = global[p] * r;
      }
      if (joint_of[i] >= 0) {
        double* o = out + static_cast<std::size_t>(joint_of[i]) * 3;
        o[0] = pos[i][0];
        o[1] = pos[i][1];
        o[2] = pos[i][2];
      }
    }
    for (std::size_t k = 0; k < nj * 3; ++k) {
      if (!std::isfinite(out[k])) {
        throw ParseError("joint positions overflow (offsets or position values too large)", source, cur.line_number());
      }
    }
    ++frame;
  }
  if (frame != frames) {
    throw ParseError("file has " + std::to_string(frame) + " frame lines but says 'Frames: " + std::to_string(frames) +
                         "' (truncated?)",
                     source, std::max<std::size_t>(cur.line_number(), 1));
  }
  return motion;
}

}  // namespace

Motion read_bvh(const std::string& path, const BvhOptions& options) {
  return parse_bvh_buffer(detail::read_file_bytes(path), path, options);
}

Motion parse_bvh(std::istream& in, const std::string& source_name, const BvhOptions& options) {
  return parse_bvh_buffer(detail::read_stream_bytes(in, source_name), source_name, options);
}

}  // namespace ban::io
