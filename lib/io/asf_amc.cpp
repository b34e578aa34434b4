#include "ban/io/asf_amc.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "ban/error.hpp"
#include "asf_kinematics.hpp"
#include "text.hpp"

namespace ban::io {

namespace {

using detail::LineCursor;
using detail::parse_axis_order;
using detail::quote;
using detail::Vec3;

[[noreturn]] void fail(const LineCursor& cur, const std::string& message) {
  throw ParseError(message, cur.source(), cur.line_number());
}

double number(const LineCursor& cur, std::string_view tok, const char* what) {
  double v = 0.0;
  if (!detail::parse_double(tok, v) || !std::isfinite(v)) {
    fail(cur, std::string("expected a finite number for ") + what + ", got " + quote(tok));
  }
  return v;
}

Vec3 three_numbers(const LineCursor& cur, const std::vector<std::string_view>& tok, std::size_t from,
                   const char* what) {
  if (tok.size() < from + 3) fail(cur, std::string(what) + " needs 3 numbers");
  return {number(cur, tok[from], what), number(cur, tok[from + 1], what), number(cur, tok[from + 2], what)};
}

bool is_section(std::string_view line) { return !line.empty() && line.front() == ':'; }

}  // namespace

// ---- ASF ---------------------------------------------------------------------------------------

namespace {

// Reads an ASF file section by section (:version, :name, :units, :documentation, :root,
// :bonedata, :hierarchy), then orders the bones depth-first from the root.
class AsfReader {
 public:
  AsfReader(std::string_view bytes, const std::string& source) : bytes_(bytes), source_(source), cur_(bytes, source) {
    asf_.source = source;
  }

  Asf read() {
    std::string_view line;
    while (cur_.next(line)) {
      const std::string_view body = detail::trim(line);
      if (body.empty() || body.front() == '#') continue;
      detail::split_blanks(body, tok_);
      if (is_section(body) && !start_section()) continue;
      section_line(body);
    }
    check_complete();
    order_bones(link_parents());
    return std::move(asf_);
  }

 private:
  enum class Section { None, Version, Name, Units, Documentation, Root, BoneData, Hierarchy };

  // A ":section" line, split into tok_: true when values follow on it (":units length 0.45"),
  // left in tok_ for section_line.
  bool start_section() {
    if (in_bone_) fail(cur_, "bone block started on line " + std::to_string(bone_line_) + " has no 'end'");
    if (in_hierarchy_) fail(cur_, ":hierarchy block has no 'end'");
    const std::string key = detail::lower(tok_[0]);
    if (key == ":version") {
      section_ = Section::Version;
    } else if (key == ":name") {
      section_ = Section::Name;
      if (tok_.size() > 1) asf_.name = detail::utf8_name(tok_[1]);
    } else if (key == ":units") {
      section_ = Section::Units;
      tok_.erase(tok_.begin());
      return !tok_.empty();
    } else if (key == ":documentation") {
      section_ = Section::Documentation;
    } else if (key == ":root") {
      section_ = Section::Root;
      seen_root_ = true;
    } else if (key == ":bonedata") {
      section_ = Section::BoneData;
      seen_bonedata_ = true;
    } else if (key == ":hierarchy") {
      section_ = Section::Hierarchy;
      seen_hierarchy_ = true;
    } else {
      fail(cur_, "unknown ASF section " + quote(tok_[0]));
    }
    return false;
  }

  // A line inside the current section, split into tok_.
  void section_line(std::string_view body) {
    switch (section_) {
      case Section::None:
        fail(cur_, "text before the first ASF section: " + quote(body));
      case Section::Version:
      case Section::Documentation:
        break;
      case Section::Name:
        if (asf_.name.empty()) asf_.name = detail::utf8_name(body);
        break;
      case Section::Units:
        units_line();
        break;
      case Section::Root:
        root_line();
        break;
      case Section::BoneData:
        bonedata_line();
        break;
      case Section::Hierarchy:
        hierarchy_line();
        break;
    }
  }

  // :units: "key value" pairs.
  void units_line() {
    for (std::size_t i = 0; i < tok_.size(); i += 2) {
      if (i + 1 >= tok_.size()) fail(cur_, "unit " + quote(tok_[i]) + " has no value");
      const std::string key = detail::lower(tok_[i]);
      if (key == "length") {
        asf_.length_unit = number(cur_, tok_[i + 1], "units length");
        if (!(asf_.length_unit > 0.0)) fail(cur_, "units length must be positive");
        have_units_length_ = true;
      } else if (key == "angle") {
        asf_.degrees = angle_in_degrees(tok_[i + 1]);
      } else if (key == "mass") {
        number(cur_, tok_[i + 1], "units mass");
      } else {
        fail(cur_, "unknown unit " + quote(tok_[i]));
      }
    }
  }

  bool angle_in_degrees(std::string_view value) const {
    const std::string a = detail::lower(value);
    if (a == "deg" || a == "degree" || a == "degrees") return true;
    if (a == "rad" || a == "radian" || a == "radians") return false;
    fail(cur_, "units angle must be deg or rad, got " + quote(value));
  }

  void root_line() {
    const std::string key = detail::lower(tok_[0]);
    if (key == "order") {
      root_order();
    } else if (key == "axis") {
      std::array<int, 3> axes{};
      if (tok_.size() != 2 || !parse_axis_order(tok_[1], axes)) fail(cur_, "root axis must be an order like XYZ");
      asf_.root_axis_order = detail::lower(tok_[1]);
      for (char& c : asf_.root_axis_order) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    } else if (key == "position") {
      asf_.root_position = three_numbers(cur_, tok_, 1, "root position");
    } else if (key == "orientation") {
      asf_.root_orientation = three_numbers(cur_, tok_, 1, "root orientation");
    } else {
      fail(cur_, "unknown :root entry " + quote(tok_[0]));
    }
  }

  // "order TX TY TZ RX RY RZ": the root's channels in the order AMC lines give them.
  void root_order() {
    asf_.root_order.clear();
    for (std::size_t i = 1; i < tok_.size(); ++i) {
      std::string ch = detail::lower(tok_[i]);
      if (ch != "tx" && ch != "ty" && ch != "tz" && ch != "rx" && ch != "ry" && ch != "rz") {
        fail(cur_, "unknown root channel " + quote(tok_[i]) + " (use TX TY TZ RX RY RZ)");
      }
      if (std::find(asf_.root_order.begin(), asf_.root_order.end(), ch) != asf_.root_order.end()) {
        fail(cur_, "root channel " + quote(tok_[i]) + " listed twice");
      }
      asf_.root_order.push_back(ch);
    }
  }

  // :bonedata: "begin", a bone's entries, "end"; repeated.
  void bonedata_line() {
    const std::string key = detail::lower(tok_[0]);
    if (!in_bone_) {
      if (key != "begin") fail(cur_, "expected 'begin' of a bone, got " + quote(tok_[0]));
      in_bone_ = true;
      bone_ = AsfBone{};
      bone_line_ = cur_.line_number();
      bone_has_name_ = bone_has_direction_ = bone_has_length_ = false;
    } else if (key == "end") {
      finish_bone();
      in_bone_ = false;
    } else {
      bone_entry(key);
    }
  }

  void bone_entry(const std::string& key) {
    if (key == "id") {
      // Informational only.
    } else if (key == "name") {
      if (tok_.size() != 2) fail(cur_, "bone name must be one word");
      bone_.name = detail::utf8_name(tok_[1]);
      if (bone_.name == "root") fail(cur_, "a bone cannot be called 'root'");
      bone_has_name_ = true;
    } else if (key == "direction") {
      bone_.direction = three_numbers(cur_, tok_, 1, "direction");
      bone_has_direction_ = true;
    } else if (key == "length") {
      if (tok_.size() != 2) fail(cur_, "length needs one number");
      bone_.length = number(cur_, tok_[1], "length");
      if (bone_.length < 0.0) fail(cur_, "bone length is negative");
      bone_has_length_ = true;
    } else if (key == "axis") {
      bone_.axis = three_numbers(cur_, tok_, 1, "axis");
      std::array<int, 3> axes{};
      if (tok_.size() != 5 || !parse_axis_order(tok_[4], axes)) fail(cur_, "axis needs 3 angles and an order like XYZ");
      bone_.axis_order.assign(tok_[4].begin(), tok_[4].end());
      for (char& c : bone_.axis_order) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    } else if (key == "dof") {
      bone_dofs();
    } else if (key == "limits" || key.front() == '(') {
      // Joint limits (one "(min max)" per dof, possibly over several lines): not used by FK.
    } else if (key == "bodymass" || key == "cofmass") {
      // Informational only.
    } else {
      fail(cur_, "unknown bone entry " + quote(tok_[0]));
    }
  }

  // "dof rx ry rz": rotations only.
  void bone_dofs() {
    bone_.dofs.clear();
    for (std::size_t i = 1; i < tok_.size(); ++i) {
      std::string d = detail::lower(tok_[i]);
      if (d == "tx" || d == "ty" || d == "tz" || d == "l") {
        fail(cur_, "dof " + quote(tok_[i]) + " (bone translation/stretch) is not supported; see docs/formats.md");
      }
      if (d != "rx" && d != "ry" && d != "rz") fail(cur_, "unknown dof " + quote(tok_[i]));
      if (std::find(bone_.dofs.begin(), bone_.dofs.end(), d) != bone_.dofs.end()) {
        fail(cur_, "dof " + quote(tok_[i]) + " listed twice");
      }
      bone_.dofs.push_back(d);
    }
  }

  void finish_bone() {
    if (!bone_has_name_) throw ParseError("bone has no name", source_, bone_line_);
    if (!bone_has_direction_) throw ParseError("bone " + quote(bone_.name) + " has no direction", source_, bone_line_);
    if (!bone_has_length_) throw ParseError("bone " + quote(bone_.name) + " has no length", source_, bone_line_);
    for (const AsfBone& b : asf_.bones) {
      if (b.name == bone_.name)
        throw ParseError("bone " + quote(bone_.name) + " is defined twice", source_, bone_line_);
    }
    if (asf_.bones.size() + 1 >= detail::kMaxJoints) {
      throw LimitError("more than " + std::to_string(detail::kMaxJoints) + " joints", source_, bone_line_);
    }
    asf_.bones.push_back(bone_);
  }

  // :hierarchy: "begin", "parent child...", "end".
  void hierarchy_line() {
    if (hierarchy_done_) fail(cur_, "text after the end of :hierarchy");
    if (!in_hierarchy_) {
      if (!detail::iequals(tok_[0], "begin")) fail(cur_, "expected 'begin' in :hierarchy");
      in_hierarchy_ = true;
      return;
    }
    if (tok_.size() == 1 && detail::iequals(tok_[0], "end")) {
      in_hierarchy_ = false;
      hierarchy_done_ = true;
      return;
    }
    if (tok_.size() < 2) fail(cur_, "hierarchy line needs a parent and at least one child");
    std::vector<std::string> children;
    for (std::size_t i = 1; i < tok_.size(); ++i) {
      children.push_back(detail::utf8_name(tok_[i]));
      if (link_line_.count(children.back())) fail(cur_, "bone " + quote(tok_[i]) + " has two parents in :hierarchy");
      link_line_[children.back()] = cur_.line_number();
    }
    links_.emplace_back(detail::utf8_name(tok_[0]), std::move(children));
  }

  // At the end of the file: every block closed, the sections a skeleton needs, the defaults.
  void check_complete() {
    last_ = std::max<std::size_t>(cur_.line_number(), 1);
    if (bytes_.empty() || (!seen_root_ && !seen_bonedata_ && !seen_hierarchy_)) {
      throw ParseError("empty or not an ASF file (no :root, :bonedata or :hierarchy)", source_, last_);
    }
    if (in_bone_)
      throw ParseError("bone block started on line " + std::to_string(bone_line_) + " has no 'end'", source_, last_);
    if (in_hierarchy_) throw ParseError(":hierarchy block has no 'end'", source_, last_);
    if (!seen_root_) throw ParseError("ASF has no :root section", source_, last_);
    if (!seen_hierarchy_) throw ParseError("ASF has no :hierarchy section", source_, last_);
    if (!have_units_length_) {
      // Acclaim's default is 1 (inches); CMU files always say 0.45.
      asf_.length_unit = 1.0;
    }
    if (asf_.root_order.empty()) asf_.root_order = {"tx", "ty", "tz", "rx", "ry", "rz"};
  }

  using Children = std::unordered_map<std::string, std::vector<std::string>>;

  // Every bone gets its one parent from :hierarchy; returns the children of each name in the
  // order :hierarchy lists them.
  Children link_parents() {
    for (std::size_t i = 0; i < asf_.bones.size(); ++i) index_[asf_.bones[i].name] = i;
    Children children;
    for (const auto& [parent, kids] : links_) {
      if (parent != "root" && !index_.count(parent)) {
        throw ParseError("unknown bone " + quote(parent) + " in :hierarchy", source_, link_line_[kids.front()]);
      }
      for (const std::string& k : kids) {
        if (k == "root") throw ParseError("'root' cannot be a child in :hierarchy", source_, link_line_[k]);
        if (!index_.count(k)) throw ParseError("unknown bone " + quote(k) + " in :hierarchy", source_, link_line_[k]);
        asf_.bones[index_[k]].parent = parent;
      }
      auto& list = children[parent];
      list.insert(list.end(), kids.begin(), kids.end());
    }
    for (const AsfBone& b : asf_.bones) {
      if (b.parent.empty()) throw ParseError("bone " + quote(b.name) + " is not in :hierarchy", source_, last_);
    }
    return children;
  }

  // The bones and the skeleton in depth-first order from the root.
  void order_bones(const Children& children) {
    std::vector<AsfBone> ordered;
    std::vector<std::string> names{"root"};
    std::vector<int> parents{-1};
    std::unordered_map<std::string, int> joint_of{{"root", 0}};
    // Explicit stack (name, depth): no recursion, so a deep file cannot overflow the C++ stack.
    std::vector<std::pair<std::string, std::size_t>> stack{{"root", 0}};
    while (!stack.empty()) {
      auto [name, depth] = stack.back();
      stack.pop_back();
      if (name != "root") {
        if (depth > detail::kMaxDepth) {
          throw LimitError("hierarchy deeper than " + std::to_string(detail::kMaxDepth), source_, link_line_[name]);
        }
        const AsfBone& b = asf_.bones[index_[name]];
        joint_of[name] = static_cast<int>(names.size());
        names.push_back(name);
        parents.push_back(joint_of.at(b.parent));
        ordered.push_back(b);
      }
      auto it = children.find(name);
      if (it == children.end()) continue;
      for (auto k = it->second.rbegin(); k != it->second.rend(); ++k) stack.emplace_back(*k, depth + 1);
    }
    if (ordered.size() != asf_.bones.size()) check_connected(joint_of);
    asf_.bones = std::move(ordered);
    asf_.skeleton = Skeleton(std::move(names), std::move(parents));
  }

  // Some bones are not reachable from the root: a cycle among them.
  void check_connected(const std::unordered_map<std::string, int>& joint_of) {
    for (const AsfBone& b : asf_.bones) {
      if (!joint_of.count(b.name)) {
        throw ParseError("bone " + quote(b.name) + " is not connected to the root (cycle in :hierarchy)", source_,
                         link_line_[b.name]);
      }
    }
  }

  std::string_view bytes_;
  const std::string& source_;
  LineCursor cur_;
  Asf asf_;
  std::vector<std::string_view> tok_;
  Section section_ = Section::None;
  bool in_bone_ = false, in_hierarchy_ = false, hierarchy_done_ = false, have_units_length_ = false;
  bool seen_root_ = false, seen_bonedata_ = false, seen_hierarchy_ = false;
  AsfBone bone_;
  std::size_t bone_line_ = 0, last_ = 1;
  bool bone_has_name_ = false, bone_has_direction_ = false, bone_has_length_ = false;
  // Parent links from :hierarchy, in file order, and the line naming each child.
  std::vector<std::pair<std::string, std::vector<std::string>>> links_;
  std::unordered_map<std::string, std::size_t> link_line_;
  std::unordered_map<std::string, std::size_t> index_;  // bone name -> asf_.bones index
};

Asf parse_asf_buffer(std::string_view bytes, const std::string& source_name) {
  return AsfReader(bytes, source_name).read();
}

}  // namespace

Asf read_asf(const std::string& path) { return parse_asf_buffer(detail::read_file_bytes(path), path); }

Asf parse_asf(std::istream& in, const std::string& source_name) {
  return parse_asf_buffer(detail::read_stream_bytes(in, source_name), source_name);
}

// ---- AMC ---------------------------------------------------------------------------------------

namespace {

// Reads AMC frames (a frame number, then one line per bone with its channel values) and turns
// each into joint positions with the ASF's forward kinematics.
class AmcReader {
 public:
  AmcReader(std::string_view bytes, const std::string& source, const Asf& asf)
      : bytes_(bytes),
        source_(source),
        asf_(asf),
        cur_(bytes, source),
        fk_(asf),
        nj_(asf.skeleton.size()),
        degrees_(asf.degrees),
        seen_(asf.bones.size() + 1, 0),
        values_((asf.bones.size() + 1) * 6, 0.0) {
    slot_.emplace("root", 0);
    for (std::size_t i = 0; i < asf.bones.size(); ++i) {
      slot_.emplace(asf.bones[i].name, i + 1);
      if (!asf.bones[i].dofs.empty()) ++required_;
    }
  }

  Motion read(Unit unit, double fps) {
    std::string_view line;
    while (cur_.next(line)) {
      const std::string_view body = detail::trim(line);
      if (body.empty() || body.front() == '#') continue;
      if (body.front() == ':') {
        header_line(body);
        continue;
      }
      std::string_view rest = body;
      const std::string_view first = detail::next_token(rest);
      const char c0 = first.front();
      if (c0 >= '0' && c0 <= '9')
        frame_line(first, rest, body);
      else
        bone_line(first, rest);
    }
    if (in_frame_) finish_frame();
    if (frames_ == 0) {
      throw ParseError(bytes_.empty() ? "empty AMC file" : "AMC file has no frames", source_,
                       std::max<std::size_t>(cur_.line_number(), 1));
    }
    return motion(unit, fps);
  }

 private:
  void header_line(std::string_view body) {
    if (frames_ > 0 || in_frame_) fail(cur_, "AMC header " + quote(body) + " after the first frame");
    detail::split_blanks(body, tok_);
    const std::string key = detail::lower(tok_[0]);
    if (key == ":fully-specified") {
    } else if (key == ":degrees") {
      degrees_ = true;
    } else if (key == ":radians") {
      degrees_ = false;
    } else {
      fail(cur_, "unknown AMC header " + quote(tok_[0]));
    }
  }

  // A frame number: ends the frame before; numbers count up by one from the first.
  void frame_line(std::string_view first, std::string_view rest, std::string_view body) {
    long number = 0;
    if (!detail::parse_long(first, number) || !detail::trim(rest).empty()) {
      fail(cur_, "expected a frame number or a bone line, got " + quote(body));
    }
    if (in_frame_) finish_frame();
    if (first_number_ < 0) first_number_ = number;
    // Frame numbers are >= 0 here (a token starting with a digit), so the difference cannot overflow.
    if (number < first_number_ || static_cast<unsigned long>(number - first_number_) != frames_) {
      const unsigned long long expected = static_cast<unsigned long long>(first_number_) + frames_;
      fail(cur_, "frame number " + std::to_string(number) + " where " + std::to_string(expected) +
                     " was expected (frame numbers count up by one from the first, " + std::to_string(first_number_) +
                     ")");
    }
    if (frames_ >= detail::kMaxFrames || (frames_ + 1) * nj_ > detail::kMaxFrameJointValues) {
      throw LimitError("more than " + std::to_string(detail::kMaxFrames) + " frames", source_, cur_.line_number());
    }
    frame_number_ = number;
    in_frame_ = true;
    frame_line_ = cur_.line_number();
  }

  // "bone v1 v2 ...": as many finite values as the bone has channels, once per frame.
  void bone_line(std::string_view first, std::string_view rest) {
    if (!in_frame_) fail(cur_, "bone line before the first frame number: " + quote(first));
    auto it = slot_.find(first);
    if (it == slot_.end() && !detail::is_utf8(first)) it = slot_.find(detail::utf8_name(first));  // Latin-1 name
    if (it == slot_.end()) fail(cur_, "unknown bone " + quote(first) + " (not in " + asf_.source + ")");
    const std::size_t s = it->second;
    if (seen_[s]) fail(cur_, "bone " + quote(first) + " appears twice in frame " + std::to_string(frame_number_));
    const std::size_t want = s == 0 ? fk_.root_values() : fk_.dofs(s - 1);
    double* v = values_.data() + s * 6;
    std::size_t n = 0;
    for (std::string_view t = detail::next_token(rest); !t.empty(); t = detail::next_token(rest)) {
      if (n < want) {
        if (!detail::parse_double(t, v[n]) || !std::isfinite(v[n])) {
          fail(cur_,
               "value " + std::to_string(n + 1) + " of bone " + quote(first) + " is not a finite number: " + quote(t));
        }
      }
      ++n;
    }
    if (n != want) {
      fail(cur_,
           "bone " + quote(first) + " has " + std::to_string(n) + " values, its dofs need " + std::to_string(want));
    }
    seen_[s] = 1;
    if (s == 0 || want > 0) ++seen_count_;
  }

  // The frame's joint positions, once every bone with channels had its line.
  void finish_frame() {
    if (seen_count_ != required_) missing_bone();
    const std::size_t base = positions_.size();
    positions_.resize(base + nj_ * 3);
    double* out = positions_.data() + base;
    fk_.pose(values_.data(), degrees_ ? detail::kPi / 180.0 : 1.0, out);
    for (std::size_t k = 0; k < nj_ * 3; ++k) {
      if (!std::isfinite(out[k])) {
        throw ParseError("frame " + std::to_string(frame_number_) +
                             ": joint positions overflow (bone lengths, directions or root values too large)",
                         source_, frame_line_);
      }
    }
    ++frames_;
    std::fill(seen_.begin(), seen_.end(), 0);
    seen_count_ = 0;
  }

  [[noreturn]] void missing_bone() const {
    std::string missing;
    if (!seen_[0]) missing = "root";
    for (std::size_t i = 0; i < asf_.bones.size() && missing.empty(); ++i) {
      if (!seen_[i + 1] && fk_.dofs(i) > 0) missing = asf_.bones[i].name;
    }
    throw ParseError("frame " + std::to_string(frame_number_) + " (line " + std::to_string(frame_line_) +
                         ") has no line for bone " + quote(missing) + (cur_.at_end() ? " (truncated file?)" : ""),
                     source_, cur_.at_end() ? cur_.line_number() : frame_line_);
  }

  Motion motion(Unit unit, double fps) {
    Motion motion;
    motion.skeleton = asf_.skeleton;
    motion.fps = fps;
    motion.up = UpAxis::PosY;  // the ASF/AMC convention (CMU's data is Y-up)
    motion.unit = Unit::File;
    motion.file_unit_metres = asf_.file_unit_metres();
    motion.positions = std::move(positions_);
    motion.observed.assign(frames_ * nj_, 1);
    motion.first_frame = first_number_;
    motion.source = source_;
    if (unit != Unit::File) motion = convert_units(motion, unit);
    return motion;
  }

  std::string_view bytes_;
  const std::string& source_;
  const Asf& asf_;
  LineCursor cur_;
  detail::AsfKinematics fk_;
  std::size_t nj_;
  std::unordered_map<std::string_view, std::size_t> slot_;  // name -> 0 root, i+1 bone i
  std::size_t required_ = 1;                                // root + bones with dofs
  bool degrees_;
  std::vector<double> positions_;
  std::size_t frames_ = 0;
  long first_number_ = -1;  // the first frame's number; the others count up by one from it
  long frame_number_ = 0;   // the current frame's number, for messages
  bool in_frame_ = false;
  std::size_t frame_line_ = 0;
  std::size_t seen_count_ = 0;
  std::vector<std::uint8_t> seen_;
  std::vector<double> values_;
  std::vector<std::string_view> tok_;
};

Motion parse_amc_buffer(std::string_view bytes, const std::string& source, const Asf& asf, Unit unit, double fps) {
  if (!(fps > 0.0) || !std::isfinite(fps)) throw ArgumentError("AMC fps must be positive", source);
  if (asf.skeleton.size() != asf.bones.size() + 1) throw ArgumentError("ASF skeleton does not match its bones", source);
  return AmcReader(bytes, source, asf).read(unit, fps);
}

}  // namespace

Motion read_amc(const std::string& path, const Asf& asf, Unit unit, double fps) {
  const std::string bytes = detail::read_file_bytes(path);
  return parse_amc_buffer(bytes, path, asf, unit, fps);
}

Motion parse_amc(std::istream& in, const std::string& source_name, const Asf& asf, Unit unit, double fps) {
  const std::string bytes = detail::read_stream_bytes(in, source_name);
  return parse_amc_buffer(bytes, source_name, asf, unit, fps);
}

}  // namespace ban::io
