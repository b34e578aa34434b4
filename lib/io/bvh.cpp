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

// Reads a BVH file: the HIERARCHY (ROOT, JOINT and End Site nodes with their OFFSET and
// CHANNELS), the MOTION header (frame count and frame time), then one line of channel values
// per frame, turned into joint positions by forward kinematics.
class BvhReader {
 public:
  BvhReader(std::string_view bytes, const std::string& source, const BvhOptions& options)
      : bytes_(bytes), source_(source), options_(options), cur_(bytes, source), ts_(cur_) {}

  Motion read() {
    std::string_view tok;
    if (!ts_.next(tok)) throw ParseError("empty BVH file", source_, std::max<std::size_t>(cur_.line_number(), 1));
    if (!detail::iequals(tok, "HIERARCHY")) ts_.fail("expected HIERARCHY, got " + quote(tok));
    read_hierarchy();
    const long frames = read_frame_count();
    const double fps = read_frame_rate();
    Motion motion = empty_motion(fps, frames);
    read_frames(frames, motion);
    return motion;
  }

 private:
  // Nodes up to MOTION, checked to be a balanced tree with at least one joint.
  void read_hierarchy() {
    std::string_view tok;
    bool saw_motion = false;
    while (ts_.next(tok)) {
      if (detail::iequals(tok, "MOTION")) {
        if (!open_.empty())
          ts_.fail("MOTION inside an unclosed joint " + quote(nodes_[static_cast<std::size_t>(open_.back())].name) +
                   " (unbalanced braces)");
        if (!ts_.rest_of_line().empty()) ts_.fail("unexpected text after MOTION");
        saw_motion = true;
        break;
      }
      if (tok == "}") {
        if (open_.empty()) ts_.fail("'}' without a matching '{' (unbalanced braces)");
        open_.pop_back();
        continue;
      }
      read_node(tok);
    }
    if (!saw_motion) {
      if (!open_.empty()) {
        throw ParseError("end of file inside joint " + quote(nodes_[static_cast<std::size_t>(open_.back())].name) +
                             " (unbalanced braces)",
                         source_, cur_.line_number());
      }
      throw ParseError("missing MOTION section", source_, cur_.line_number());
    }
    if (joint_count_ == 0) throw ParseError("BVH hierarchy has no joints", source_, cur_.line_number());
  }

  // "ROOT name", "JOINT name" or "End Site", then '{', OFFSET and (not for an End Site) CHANNELS.
  void read_node(std::string_view tok) {
    const bool is_root = detail::iequals(tok, "ROOT");
    const bool is_joint = detail::iequals(tok, "JOINT");
    const bool is_end = detail::iequals(tok, "End");
    if (!is_root && !is_joint && !is_end) ts_.fail("expected ROOT, JOINT, End Site, '}' or MOTION, got " + quote(tok));
    if (is_root && !open_.empty()) ts_.fail("ROOT inside another joint");
    if ((is_joint || is_end) && open_.empty())
      ts_.fail(std::string(is_joint ? "JOINT" : "End Site") + " outside any ROOT");
    if (!open_.empty() && nodes_[static_cast<std::size_t>(open_.back())].end_site)
      ts_.fail("an End Site cannot have children");
    Node node;
    node.line = ts_.line();
    node.parent = open_.empty() ? -1 : open_.back();
    read_node_name(is_end, node);
    check_limits(node);
    if (ts_.expect("'{'") != "{") ts_.fail("expected '{' after " + quote(node.name));
    std::string_view key = ts_.expect("OFFSET");
    if (!detail::iequals(key, "OFFSET")) ts_.fail("expected OFFSET in " + quote(node.name) + ", got " + quote(key));
    for (int a = 0; a < 3; ++a) node.offset[static_cast<std::size_t>(a)] = ts_.number("OFFSET");
    if (node.end_site && kept(node) && !names_.insert(node.name).second)
      throw ParseError("duplicate joint name " + quote(node.name), source_, node.line);
    if (!node.end_site) read_channels(node);
    open_.push_back(static_cast<int>(nodes_.size()));
    nodes_.push_back(std::move(node));
  }

  void read_node_name(bool is_end, Node& node) {
    if (is_end) {
      std::string_view site = ts_.expect("Site");
      if (!detail::iequals(site, "Site")) ts_.fail("expected 'End Site', got 'End " + std::string(site) + "'");
      node.end_site = true;
      node.name = nodes_[static_cast<std::size_t>(node.parent)].name + "_end";
    } else {
      const std::string_view name = ts_.expect("a joint name");
      if (name == "{") ts_.fail("joint has no name");
      node.name = detail::utf8_name(name);
    }
  }

  // Whether a node becomes a joint: every JOINT and ROOT; an End Site when asked for all of them,
  // or when options_.end_sites names it and its OFFSET is not zero (a zero offset is its parent's point).
  bool kept(const Node& node) const {
    if (!node.end_site || options_.include_end_sites) return true;
    const auto& named = options_.end_sites;
    if (std::find(named.begin(), named.end(), node.name) == named.end()) return false;
    return node.offset[0] != 0.0 || node.offset[1] != 0.0 || node.offset[2] != 0.0;
  }

  // Depth, unique names (End Sites: read_node, once the offset is read), joint and node counts.
  void check_limits(const Node& node) {
    if (open_.size() + 1 > detail::kMaxDepth) {
      throw LimitError("hierarchy deeper than " + std::to_string(detail::kMaxDepth) + " levels", source_, ts_.line());
    }
    if (!node.end_site && !names_.insert(node.name).second) ts_.fail("duplicate joint name " + quote(node.name));
    if (!node.end_site && ++joint_count_ > detail::kMaxJoints) {
      throw LimitError("more than " + std::to_string(detail::kMaxJoints) + " joints", source_, ts_.line());
    }
    if (nodes_.size() >= 4 * detail::kMaxJoints) {
      throw LimitError("more than " + std::to_string(4 * detail::kMaxJoints) + " hierarchy nodes", source_, ts_.line());
    }
  }

  // "CHANNELS n name...": each of Xposition..Zrotation at most once.
  void read_channels(Node& node) {
    const std::string_view key = ts_.expect("CHANNELS");
    if (!detail::iequals(key, "CHANNELS")) ts_.fail("expected CHANNELS in " + quote(node.name) + ", got " + quote(key));
    long count = 0;
    std::string_view count_tok = ts_.expect("a channel count");
    if (!detail::parse_long(count_tok, count) || count < 0 || count > 6) {
      ts_.fail("channel count must be 0..6, got " + quote(count_tok));
    }
    bool seen[6] = {false, false, false, false, false, false};
    for (long c = 0; c < count; ++c) {
      std::string_view ch = ts_.expect("a channel name");
      const int code = channel_code(ch);
      if (code < 0) ts_.fail("unknown channel " + quote(ch) + " (use Xposition..Zrotation)");
      if (seen[code]) ts_.fail("channel " + quote(ch) + " listed twice");
      seen[code] = true;
      node.channels.push_back(code);
    }
    node.first_channel = total_channels_;
    total_channels_ += node.channels.size();
  }

  // The next line that is not blank, trimmed, into line_.
  void next_content_line(const char* what) {
    while (cur_.next(line_)) {
      line_ = detail::trim(line_);
      if (!line_.empty()) return;
    }
    throw ParseError(std::string("unexpected end of file: expected ") + what, source_, cur_.line_number());
  }

  // "Frames: N" on its own line.
  long read_frame_count() {
    next_content_line("'Frames:'");
    long frames = 0;
    std::string_view rest = line_;
    std::string_view key = detail::next_token(rest);
    std::string_view value = detail::trim(rest);
    if (detail::iequals(key, "Frames") && !value.empty() && value.front() == ':')
      value = detail::trim(value.substr(1));
    else if (!detail::iequals(key, "Frames:"))
      throw ParseError("expected 'Frames: N', got " + quote(line_), source_, cur_.line_number());
    if (!detail::parse_long(value, frames) || frames < 0) {
      throw ParseError("frame count must be a non-negative integer, got " + quote(value), source_, cur_.line_number());
    }
    if (frames == 0) throw ParseError("BVH file has no frames (Frames: 0)", source_, cur_.line_number());
    if (static_cast<std::size_t>(frames) > detail::kMaxFrames ||
        static_cast<std::size_t>(frames) * nodes_.size() > detail::kMaxFrameJointValues) {
      throw LimitError("more than " + std::to_string(detail::kMaxFrames) + " frames (or frames x joints too large)",
                       source_, cur_.line_number());
    }
    return frames;
  }

  // "Frame Time: t" on its own line, as frames per second.
  double read_frame_rate() {
    next_content_line("'Frame Time:'");
    double frame_time = 0.0;
    std::string_view rest = line_;
    std::string_view k1 = detail::next_token(rest);
    std::string_view k2 = detail::next_token(rest);
    if (!detail::iequals(k1, "Frame") || !detail::iequals(k2, "Time:")) {
      throw ParseError("expected 'Frame Time: t', got " + quote(line_), source_, cur_.line_number());
    }
    std::string_view value = detail::trim(rest);
    if (!detail::parse_double(value, frame_time) || !(frame_time > 0.0) || !std::isfinite(frame_time)) {
      throw ParseError("frame time must be a positive number, got " + quote(value), source_, cur_.line_number());
    }
    // Frame times are written with few digits (.0083333 for 120 Hz): a rate within 0.1 % of a
    // whole number is taken to be that number.
    double fps = 1.0 / frame_time;
    if (!std::isfinite(fps)) {  // a denormal frame time such as 5e-324
      throw ParseError("frame time is too small, got " + quote(line_), source_, cur_.line_number());
    }
    if (std::fabs(fps - std::round(fps)) <= 1e-3 * fps) fps = std::round(fps);
    return fps;
  }

  // The motion's skeleton (nodes in file order, parents first, End Sites only when asked) and
  // room for the frames the file can hold.
  Motion empty_motion(double fps, long frames) {
    joint_of_.assign(nodes_.size(), -1);
    std::vector<std::string> jnames;
    std::vector<int> jparents;
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
      if (!kept(nodes_[i])) continue;
      joint_of_[i] = static_cast<int>(jnames.size());
      jnames.push_back(nodes_[i].name);
      int p = nodes_[i].parent;
      jparents.push_back(p < 0 ? -1 : joint_of_[static_cast<std::size_t>(p)]);
    }
    nj_ = jnames.size();
    Motion motion;
    motion.skeleton = Skeleton(std::move(jnames), std::move(jparents));
    motion.fps = fps;
    motion.up = UpAxis::PosY;  // BVH's convention
    motion.unit = options_.unit;
    motion.file_unit_metres = 0.0;
    motion.source = source_;
    // Memory grows with the frame lines actually present, not with the declared count: a short
    // file claiming "Frames: 10000000" must not allocate gigabytes before it is found truncated.
    // A frame line holds at least 2 bytes per channel ("0 0 ... 0\n").
    const std::size_t possible_frames = total_channels_ == 0 ? 0 : (bytes_.size() + 1) / (2 * total_channels_);
    const std::size_t reserve_frames = std::min(static_cast<std::size_t>(frames), possible_frames);
    motion.positions.reserve(reserve_frames * nj_ * 3);
    motion.observed.reserve(reserve_frames * nj_);
    return motion;
  }

  // The frame lines: exactly `frames` (more: extra_frame_lines).
  void read_frames(long frames, Motion& motion) {
    values_.assign(total_channels_, 0.0);
    global_.assign(nodes_.size(), Mat3{});
    pos_.assign(nodes_.size(), Vec3{});
    long frame = 0;
    while (cur_.next(line_)) {
      std::string_view rest = detail::trim(line_);
      if (rest.empty()) continue;
      if (frame >= frames) {
        extra_frame_lines(options_, frames, source_, cur_.line_number());
        break;
      }
      read_values(rest);
      motion.positions.resize(motion.positions.size() + nj_ * 3);
      motion.observed.resize(motion.observed.size() + nj_, 1);
      double* out = motion.positions.data() + static_cast<std::size_t>(frame) * nj_ * 3;
      pose(out);
      for (std::size_t k = 0; k < nj_ * 3; ++k) {
        if (!std::isfinite(out[k])) {
          throw ParseError("joint positions overflow (offsets or position values too large)", source_,
                           cur_.line_number());
        }
      }
      ++frame;
    }
    if (frame != frames) {
      throw ParseError("file has " + std::to_string(frame) +
                           " frame lines but says 'Frames: " + std::to_string(frames) + "' (truncated?)",
                       source_, std::max<std::size_t>(cur_.line_number(), 1));
    }
  }

  // One frame line's values into values_: one finite number per channel.
  void read_values(std::string_view rest) {
    std::size_t n = 0;
    for (std::string_view t = detail::next_token(rest); !t.empty(); t = detail::next_token(rest)) {
      if (n < total_channels_) {
        if (!detail::parse_double(t, values_[n]) || !std::isfinite(values_[n])) {
          throw ParseError("value " + std::to_string(n + 1) + " is not a finite number: " + quote(t), source_,
                           cur_.line_number());
        }
      }
      ++n;
    }
    if (n != total_channels_) {
      throw ParseError("frame has " + std::to_string(n) + " values, the hierarchy has " +
                           std::to_string(total_channels_) + " channels",
                       source_, cur_.line_number());
    }
  }

  // Forward kinematics of values_ into `out` (3 per output joint): local translation = OFFSET
  // with any position channels replacing their component; local rotation = R_first * R_second
  // * ... in channel order.
  void pose(double* out) {
    for (std::size_t i = 0; i < nodes_.size(); ++i) {
      const Node& nd = nodes_[i];
      Vec3 t = nd.offset;
      Mat3 r;
      for (std::size_t c = 0; c < nd.channels.size(); ++c) {
        const int code = nd.channels[c];
        const double v = values_[nd.first_channel + c];
        if (code < 3)
          t[static_cast<std::size_t>(code)] = v;
        else
          r = r * detail::axis_rotation(code - 3, v * (kPi / 180.0));
      }
      if (nd.parent < 0) {
        pos_[i] = t;
        global_[i] = r;
      } else {
        const std::size_t p = static_cast<std::size_t>(nd.parent);
        const Vec3 d = global_[p] * t;
        pos_[i] = {pos_[p][0] + d[0], pos_[p][1] + d[1], pos_[p][2] + d[2]};
        global_[i] = global_[p] * r;
      }
      if (joint_of_[i] >= 0) {
        double* o = out + static_cast<std::size_t>(joint_of_[i]) * 3;
        o[0] = pos_[i][0];
        o[1] = pos_[i][1];
        o[2] = pos_[i][2];
      }
    }
  }

  std::string_view bytes_;
  const std::string& source_;
  const BvhOptions& options_;
  LineCursor cur_;
  TokenStream ts_;
  std::string_view line_;  // the current MOTION line
  std::vector<Node> nodes_;
  std::size_t total_channels_ = 0, joint_count_ = 0, nj_ = 0;
  std::unordered_set<std::string> names_;
  std::vector<int> open_;      // open braces: node index per level
  std::vector<int> joint_of_;  // node -> output joint, -1 for an End Site left out
  std::vector<double> values_;
  std::vector<Mat3> global_;
  std::vector<Vec3> pos_;
};

Motion parse_bvh_buffer(std::string_view bytes, const std::string& source, const BvhOptions& options) {
  return BvhReader(bytes, source, options).read();
}

}  // namespace

Motion read_bvh(const std::string& path, const BvhOptions& options) {
  return parse_bvh_buffer(detail::read_file_bytes(path), path, options);
}

Motion parse_bvh(std::istream& in, const std::string& source_name, const BvhOptions& options) {
  return parse_bvh_buffer(detail::read_stream_bytes(in, source_name), source_name, options);
}

}  // namespace ban::io
