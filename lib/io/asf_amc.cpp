#include "ban/io/asf_amc.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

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

// "XYZ" (any case, any permutation) -> axis indices in application order.
bool parse_axis_order(std::string_view text, std::array<int, 3>& axes) {
  if (text.size() != 3) return false;
  bool seen[3] = {false, false, false};
  for (int i = 0; i < 3; ++i) {
    const char c = static_cast<char>(std::toupper(static_cast<unsigned char>(text[static_cast<std::size_t>(i)])));
    if (c < 'X' || c > 'Z' || seen[c - 'X']) return false;
    seen[c - 'X'] = true;
    axes[static_cast<std::size_t>(i)] = c - 'X';
  }
  return true;
}

// Euler angles applied about `axes` in order (first rotation first): R = R3 * R2 * R1.
Mat3 euler(const Vec3& angles_rad, const std::array<int, 3>& axes) {
  Mat3 r;
  for (int i = 0; i < 3; ++i) {
    const int a = axes[static_cast<std::size_t>(i)];
    r = detail::axis_rotation(a, angles_rad[static_cast<std::size_t>(a)]) * r;
  }
  return r;
}

bool is_section(std::string_view line) { return !line.empty() && line.front() == ':'; }

}  // namespace

// ---- ASF ---------------------------------------------------------------------------------------

namespace {

Asf parse_asf_buffer(std::string_view bytes, const std::string& source_name) {
  LineCursor cur(bytes, source_name);
  Asf asf;
  asf.source = source_name;

  enum class Section { None, Version, Name, Units, Documentation, Root, BoneData, Hierarchy };
  Section section = Section::None;
  bool in_bone = false, in_hierarchy = false, hierarchy_done = false, have_units_length = false;
  bool seen_root = false, seen_bonedata = false, seen_hierarchy = false;
  AsfBone bone;
  std::size_t bone_line = 0;
  bool bone_has_name = false, bone_has_direction = false, bone_has_length = false;
  std::vector<std::string_view> tok;
  // Parent links from :hierarchy, in file order.
  std::vector<std::pair<std::string, std::vector<std::string>>> links;
  std::unordered_map<std::string, std::size_t> link_line;

  auto finish_bone = [&]() {
    if (!bone_has_name) throw ParseError("bone has no name", source_name, bone_line);
    if (!bone_has_direction) throw ParseError("bone " + quote(bone.name) + " has no direction", source_name, bone_line);
    if (!bone_has_length) throw ParseError("bone " + quote(bone.name) + " has no length", source_name, bone_line);
    for (const AsfBone& b : asf.bones) {
      if (b.name == bone.name)
        throw ParseError("bone " + quote(bone.name) + " is defined twice", source_name, bone_line);
    }
    if (asf.bones.size() + 1 >= detail::kMaxJoints) {
      throw LimitError("more than " + std::to_string(detail::kMaxJoints) + " joints", source_name, bone_line);
    }
    asf.bones.push_back(bone);
  };

  std::string_view line;
  while (cur.next(line)) {
    std::string_view body = detail::trim(line);
    if (body.empty() || body.front() == '#') continue;
    if (is_section(body)) {
      if (in_bone) fail(cur, "bone block started on line " + std::to_string(bone_line) + " has no 'end'");
      if (in_hierarchy) fail(cur, ":hierarchy block has no 'end'");
      detail::split_blanks(body, tok);
      const std::string key = detail::lower(tok[0]);
      if (key == ":version") {
        section = Section::Version;
        continue;
      }
      if (key == ":name") {
        section = Section::Name;
        if (tok.size() > 1) asf.name = detail::utf8_name(tok[1]);
        continue;
      }
      if (key == ":units") {
        section = Section::Units;
        // Values may follow on the same line (":units length 0.45").
        tok.erase(tok.begin());
        if (tok.empty()) continue;
      } else if (key == ":documentation") {
        section = Section::Documentation;
        continue;
      } else if (key == ":root") {
        section = Section::Root;
        seen_root = true;
        continue;
      } else if (key == ":bonedata") {
        section = Section::BoneData;
        seen_bonedata = true;
        continue;
      } else if (key == ":hierarchy") {
        section = Section::Hierarchy;
        seen_hierarchy = true;
        continue;
      } else
        fail(cur, "unknown ASF section " + quote(tok[0]));
    } else {
      detail::split_blanks(body, tok);
    }

    switch (section) {
      case Section::None:
        fail(cur, "text before the first ASF section: " + quote(body));
      case Section::Version:
      case Section::Documentation:
        break;
      case Section::Name:
        if (asf.name.empty()) asf.name = detail::utf8_name(body);
        break;
      case Section::Units: {
        for (std::size_t i = 0; i < tok.size(); i += 2) {
          if (i + 1 >= tok.size()) fail(cur, "unit " + quote(tok[i]) + " has no value");
          const std::string key = detail::lower(tok[i]);
          if (key == "length") {
            asf.length_unit = number(cur, tok[i + 1], "units length");
            if (!(asf.length_unit > 0.0)) fail(cur, "units length must be positive");
            have_units_length = true;
          } else if (key == "angle") {
            const std::string a = detail::lower(tok[i + 1]);
            if (a == "deg" || a == "degree" || a == "degrees")
              asf.degrees = true;
            else if (a == "rad" || a == "radian" || a == "radians")
              asf.degrees = false;
            else
              fail(cur, "units angle must be deg or rad, got " + quote(tok[i + 1]));
          } else if (key == "mass") {
            number(cur, tok[i + 1], "units mass");
          } else {
            fail(cur, "unknown unit " + quote(tok[i]));
          }
        }
        break;
      }
      case Section::Root: {
        const std::string key = detail::lower(tok[0]);
        if (key == "order") {
          asf.root_order.clear();
          for (std::size_t i = 1; i < tok.size(); ++i) {
            std::string ch = detail::lower(tok[i]);
            if (ch != "tx" && ch != "ty" && ch != "tz" && ch != "rx" && ch != "ry" && ch != "rz") {
              fail(cur, "unknown root channel " + quote(tok[i]) + " (use TX TY TZ RX RY RZ)");
            }
            if (std::find(asf.root_order.begin(), asf.root_order.end(), ch) != asf.root_order.end()) {
              fail(cur, "root channel " + quote(tok[i]) + " listed twice");
            }
            asf.root_order.push_back(ch);
          }
        } else if (key == "axis") {
          std::array<int, 3> axes{};
          if (tok.size() != 2 || !parse_axis_order(tok[1], axes)) fail(cur, "root axis must be an order like XYZ");
          asf.root_axis_order = detail::lower(tok[1]);
          for (char& c : asf.root_axis_order) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
        } else if (key == "position") {
          asf.root_position = three_numbers(cur, tok, 1, "root position");
        } else if (key == "orientation") {
          asf.root_orientation = three_numbers(cur, tok, 1, "root orientation");
        } else {
          fail(cur, "unknown :root entry " + quote(tok[0]));
        }
        break;
      }
      case Section::BoneData: {
        const std::string key = detail::lower(tok[0]);
        if (!in_bone) {
          if (key != "begin") fail(cur, "expected 'begin' of a bone, got " + quote(tok[0]));
          in_bone = true;
          bone = AsfBone{};
          bone_line = cur.line_number();
          bone_has_name = bone_has_direction = bone_has_length = false;
          break;
        }
        if (key == "end") {
          finish_bone();
          in_bone = false;
        } else if (key == "id") {
          // Informational only.
        } else if (key == "name") {
          if (tok.size() != 2) fail(cur, "bone name must be one word");
          bone.name = detail::utf8_name(tok[1]);
          if (bone.name == "root") fail(cur, "a bone cannot be called 'root'");
          bone_has_name = true;
        } else if (key == "direction") {
          bone.direction = three_numbers(cur, tok, 1, "direction");
          bone_has_direction = true;
        } else if (key == "length") {
          if (tok.size() != 2) fail(cur, "length needs one number");
          bone.length = number(cur, tok[1], "length");
          if (bone.length < 0.0) fail(cur, "bone length is negative");
          bone_has_length = true;
        } else if (key == "axis") {
          bone.axis = three_numbers(cur, tok, 1, "axis");
          std::array<int, 3> axes{};
          if (tok.size() != 5 || !parse_axis_order(tok[4], axes))
            fail(cur, "axis needs 3 angles and an order like XYZ");
          bone.axis_order.assign(tok[4].begin(), tok[4].end());
          for (char& c : bone.axis_order) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
        } else if (key == "dof") {
          bone.dofs.clear();
          for (std::size_t i = 1; i < tok.size(); ++i) {
            std::string d = detail::lower(tok[i]);
            if (d == "tx" || d == "ty" || d == "tz" || d == "l") {
              fail(cur, "dof " + quote(tok[i]) + " (bone translation/stretch) is not supported; see docs/formats.md");
            }
            if (d != "rx" && d != "ry" && d != "rz") fail(cur, "unknown dof " + quote(tok[i]));
            if (std::find(bone.dofs.begin(), bone.dofs.end(), d) != bone.dofs.end()) {
              fail(cur, "dof " + quote(tok[i]) + " listed twice");
            }
            bone.dofs.push_back(d);
          }
        } else if (key == "limits" || key.front() == '(') {
          // Joint limits (one "(min max)" per dof, possibly over several lines): not used by FK.
        } else if (key == "bodymass" || key == "cofmass") {
          // Informational only.
        } else {
          fail(cur, "unknown bone entry " + quote(tok[0]));
        }
        break;
      }
      case Section::Hierarchy: {
        if (hierarchy_done) fail(cur, "text after the end of :hierarchy");
        if (!in_hierarchy) {
          if (!detail::iequals(tok[0], "begin")) fail(cur, "expected 'begin' in :hierarchy");
          in_hierarchy = true;
          break;
        }
        if (tok.size() == 1 && detail::iequals(tok[0], "end")) {
          in_hierarchy = false;
          hierarchy_done = true;
          break;
        }
        if (tok.size() < 2) fail(cur, "hierarchy line needs a parent and at least one child");
        std::vector<std::string> children;
        for (std::size_t i = 1; i < tok.size(); ++i) {
          children.push_back(detail::utf8_name(tok[i]));
          if (link_line.count(children.back())) {
            fail(cur, "bone " + quote(tok[i]) + " has two parents in :hierarchy");
          }
          link_line[children.back()] = cur.line_number();
        }
        links.emplace_back(detail::utf8_name(tok[0]), std::move(children));
        break;
      }
    }
  }
  const std::size_t last = std::max<std::size_t>(cur.line_number(), 1);
  if (bytes.empty() || (!seen_root && !seen_bonedata && !seen_hierarchy)) {
    throw ParseError("empty or not an ASF file (no :root, :bonedata or :hierarchy)", source_name, last);
  }
  if (in_bone)
    throw ParseError("bone block started on line " + std::to_string(bone_line) + " has no 'end'", source_name, last);
  if (in_hierarchy) throw ParseError(":hierarchy block has no 'end'", source_name, last);
  if (!seen_root) throw ParseError("ASF has no :root section", source_name, last);
  if (!seen_hierarchy) throw ParseError("ASF has no :hierarchy section", source_name, last);
  if (!have_units_length) {
    // Acclaim's default is 1 (inches); CMU files always say 0.45.
    asf.length_unit = 1.0;
  }
  if (asf.root_order.empty()) asf.root_order = {"tx", "ty", "tz", "rx", "ry", "rz"};

  // Resolve the hierarchy: every bone has one parent; depth-first order from the root,
  // children in the order :hierarchy lists them.
  std::unordered_map<std::string, std::size_t> index;  // bone name -> asf.bones index
  for (std::size_t i = 0; i < asf.bones.size(); ++i) index[asf.bones[i].name] = i;
  std::unordered_map<std::string, std::vector<std::string>> children;
  for (const auto& [parent, kids] : links) {
    if (parent != "root" && !index.count(parent)) {
      throw ParseError("unknown bone " + quote(parent) + " in :hierarchy", source_name, link_line[kids.front()]);
    }
    for (const std::string& k : kids) {
      if (k == "root") throw ParseError("'root' cannot be a child in :hierarchy", source_name, link_line[k]);
      if (!index.count(k)) throw ParseError("unknown bone " + quote(k) + " in :hierarchy", source_name, link_line[k]);
      asf.bones[index[k]].parent = parent;
    }
    auto& list = children[parent];
    list.insert(list.end(), kids.begin(), kids.end());
  }
  for (const AsfBone& b : asf.bones) {
    if (b.parent.empty()) throw ParseError("bone " + quote(b.name) + " is not in :hierarchy", source_name, last);
  }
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
        throw LimitError("hierarchy deeper than " + std::to_string(detail::kMaxDepth), source_name, link_line[name]);
      }
      const AsfBone& b = asf.bones[index[name]];
      joint_of[name] = static_cast<int>(names.size());
      names.push_back(name);
      parents.push_back(joint_of.at(b.parent));
      ordered.push_back(b);
    }
    auto it = children.find(name);
    if (it == children.end()) continue;
    for (auto k = it->second.rbegin(); k != it->second.rend(); ++k) stack.emplace_back(*k, depth + 1);
  }
  if (ordered.size() != asf.bones.size()) {
    // Some bones are not reachable from the root: a cycle among them.
    for (const AsfBone& b : asf.bones) {
      if (!joint_of.count(b.name)) {
        throw ParseError("bone " + quote(b.name) + " is not connected to the root (cycle in :hierarchy)", source_name,
                         link_line[b.name]);
      }
    }
  }
  asf.bones = std::move(ordered);
  asf.skeleton = Skeleton(std::move(names), std::move(parents));
  return asf;
}

}  // namespace

Asf read_asf(const std::string& path) { return parse_asf_buffer(detail::read_file_bytes(path), path); }

Asf parse_asf(std::istream& in, const std::string& source_name) {
  return parse_asf_buffer(detail::read_stream_bytes(in, source_name), source_name);
}

// ---- AMC ---------------------------------------------------------------------------------------

namespace {

struct BonePlan {
  Mat3 c, c_inv;
  Vec3 offset{0, 0, 0};  // direction * length
  std::array<int, 3> dof_axes{};
  std::size_t dof_count = 0;
};

Motion parse_amc_buffer(std::string_view bytes, const std::string& source, const Asf& asf, Unit unit, double fps) {
  if (!(fps > 0.0) || !std::isfinite(fps)) throw ArgumentError("AMC fps must be positive", source);
  if (asf.skeleton.size() != asf.bones.size() + 1) throw ArgumentError("ASF skeleton does not match its bones", source);
  LineCursor cur(bytes, source);

  const double asf_angle = asf.degrees ? kPi / 180.0 : 1.0;
  std::array<int, 3> root_axes{};
  if (!parse_axis_order(asf.root_axis_order, root_axes)) throw ArgumentError("bad ASF root axis order", asf.source);
  Vec3 root_orient{asf.root_orientation[0] * asf_angle, asf.root_orientation[1] * asf_angle,
                   asf.root_orientation[2] * asf_angle};
  const Mat3 root_c = euler(root_orient, root_axes);
  const Mat3 root_c_inv = detail::transpose(root_c);
  // Root channels: index 0..2 translation axis, 3..5 rotation axis.
  std::vector<int> root_channels;
  for (const std::string& ch : asf.root_order) {
    const std::string c = detail::lower(ch);
    if (c.size() != 2 || (c[0] != 't' && c[0] != 'r') || c[1] < 'x' || c[1] > 'z' || root_channels.size() >= 6) {
      throw ArgumentError("bad ASF root channel " + quote(ch), asf.source);
    }
    root_channels.push_back((ch[0] == 't' || ch[0] == 'T' ? 0 : 3) +
                            (std::tolower(static_cast<unsigned char>(ch[1])) - 'x'));
  }

  const std::size_t nb = asf.bones.size();
  std::vector<BonePlan> plan(nb);
  std::unordered_map<std::string_view, std::size_t> slot;  // name -> 0 root, i+1 bone i
  slot.emplace("root", 0);
  std::size_t required = 1;  // root + bones with dofs
  for (std::size_t i = 0; i < nb; ++i) {
    const AsfBone& b = asf.bones[i];
    std::array<int, 3> axes{};
    if (!parse_axis_order(b.axis_order, axes))
      throw ArgumentError("bad axis order of bone " + quote(b.name), asf.source);
    plan[i].c = euler({b.axis[0] * asf_angle, b.axis[1] * asf_angle, b.axis[2] * asf_angle}, axes);
    plan[i].c_inv = detail::transpose(plan[i].c);
    plan[i].offset = {b.direction[0] * b.length, b.direction[1] * b.length, b.direction[2] * b.length};
    if (b.dofs.size() > 3) throw ArgumentError("bone " + quote(b.name) + " has more than 3 dofs", asf.source);
    plan[i].dof_count = b.dofs.size();
    for (std::size_t d = 0; d < b.dofs.size(); ++d) {
      const std::string& dof = b.dofs[d];
      if (dof.size() != 2 || dof[0] != 'r' || dof[1] < 'x' || dof[1] > 'z') {
        throw ArgumentError("bone " + quote(b.name) + " has a bad dof " + quote(dof), asf.source);
      }
      plan[i].dof_axes[d] = dof[1] - 'x';
    }
    slot.emplace(b.name, i + 1);
    if (!b.dofs.empty()) ++required;
  }
  const std::vector<int>& parents = asf.skeleton.parents();
  const std::size_t nj = asf.skeleton.size();

  bool degrees = asf.degrees;
  std::vector<double> positions;
  std::size_t frames = 0;
  long first_number = -1;  // the first frame's number; the others count up by one from it
  long frame_number = 0;   // the current frame's number, for messages
  bool in_frame = false;
  std::size_t frame_line = 0;
  std::size_t seen_count = 0;
  std::vector<std::uint8_t> seen(nb + 1, 0);
  std::vector<double> values((nb + 1) * 6, 0.0);
  std::vector<Mat3> global(nj);

  auto finish_frame = [&]() {
    if (seen_count != required) {
      std::string missing;
      if (!seen[0]) missing = "root";
      for (std::size_t i = 0; i < nb && missing.empty(); ++i) {
        if (!seen[i + 1] && plan[i].dof_count > 0) missing = asf.bones[i].name;
      }
      throw ParseError("frame " + std::to_string(frame_number) + " (line " + std::to_string(frame_line) +
                           ") has no line for bone " + quote(missing) + (cur.at_end() ? " (truncated file?)" : ""),
                       source, cur.at_end() ? cur.line_number() : frame_line);
    }
    const double to_rad = degrees ? kPi / 180.0 : 1.0;
    const std::size_t base = positions.size();
    positions.resize(base + nj * 3);
    double* out = positions.data() + base;
    // Root: translation (plus the ASF position) and rotation C M C^-1, M from the channels in order.
    Mat3 m;
    for (std::size_t k = 0; k < root_channels.size(); ++k) {
      if (root_channels[k] >= 3) m = detail::axis_rotation(root_channels[k] - 3, values[k] * to_rad) * m;
    }
    Vec3 t{asf.root_position[0], asf.root_position[1], asf.root_position[2]};
    for (std::size_t k = 0; k < root_channels.size(); ++k) {
      if (root_channels[k] < 3) t[static_cast<std::size_t>(root_channels[k])] += values[k];
    }
    global[0] = root_c * m * root_c_inv;
    out[0] = t[0];
    out[1] = t[1];
    out[2] = t[2];
    for (std::size_t i = 0; i < nb; ++i) {
      const BonePlan& p = plan[i];
      const std::size_t j = i + 1;
      const std::size_t parent = static_cast<std::size_t>(parents[j]);
      Mat3 mb;
      const double* v = values.data() + j * 6;
      for (std::size_t d = 0; d < p.dof_count; ++d) mb = detail::axis_rotation(p.dof_axes[d], v[d] * to_rad) * mb;
      global[j] = p.dof_count ? global[parent] * p.c * mb * p.c_inv : global[parent];
      const Vec3 e = global[j] * p.offset;
      for (int a = 0; a < 3; ++a) out[j * 3 + a] = out[parent * 3 + a] + e[static_cast<std::size_t>(a)];
    }
    for (std::size_t k = 0; k < nj * 3; ++k) {
      if (!std::isfinite(out[k])) {
        throw ParseError("frame " + std::to_string(frame_number) +
                             ": joint positions overflow (bone lengths, directions or root values too large)",
                         source, frame_line);
      }
    }
    ++frames;
    std::fill(seen.begin(), seen.end(), 0);
    seen_count = 0;
  };

  std::vector<std::string_view> tok;
  std::string_view line;
  while (cur.next(line)) {
    std::string_view body = detail::trim(line);
    if (body.empty() || body.front() == '#') continue;
    if (body.front() == ':') {
      if (frames > 0 || in_frame) fail(cur, "AMC header " + quote(body) + " after the first frame");
      detail::split_blanks(body, tok);
      const std::string key = detail::lower(tok[0]);
      if (key == ":fully-specified") {
      } else if (key == ":degrees") {
        degrees = true;
      } else if (key == ":radians") {
        degrees = false;
      } else {
        fail(cur, "unknown AMC header " + quote(tok[0]));
      }
      continue;
    }
    std::string_view rest = body;
    const std::string_view first = detail::next_token(rest);
    const char c0 = first.front();
    if (c0 >= '0' && c0 <= '9') {
      long number = 0;
      if (!detail::parse_long(first, number) || !detail::trim(rest).empty()) {
        fail(cur, "expected a frame number or a bone line, got " + quote(body));
      }
      if (in_frame) finish_frame();
      if (first_number < 0) first_number = number;
      // Frame numbers are >= 0 here (a token starting with a digit), so the difference cannot overflow.
      if (number < first_number || static_cast<unsigned long>(number - first_number) != frames) {
        const unsigned long long expected = static_cast<unsigned long long>(first_number) + frames;
        fail(cur, "frame number " + std::to_string(number) + " where " + std::to_string(expected) +
                      " was expected (frame numbers count up by one from the first, " + std::to_string(first_number) +
                      ")");
      }
      if (frames >= detail::kMaxFrames || (frames + 1) * nj > detail::kMaxFrameJointValues) {
        throw LimitError("more than " + std::to_string(detail::kMaxFrames) + " frames", source, cur.line_number());
      }
      frame_number = number;
      in_frame = true;
      frame_line = cur.line_number();
      continue;
    }
    if (!in_frame) fail(cur, "bone line before the first frame number: " + quote(first));
    auto it = slot.find(first);
    if (it == slot.end() && !detail::is_utf8(first)) it = slot.find(detail::utf8_name(first));  // Latin-1 name
    if (it == slot.end()) fail(cur, "unknown bone " + quote(first) + " (not in " + asf.source + ")");
    const std::size_t s = it->second;
    if (seen[s]) fail(cur, "bone " + quote(first) + " appears twice in frame " + std::to_string(frame_number));
    const std::size_t want = s == 0 ? root_channels.size() : plan[s - 1].dof_count;
    double* v = values.data() + s * 6;
    std::size_t n = 0;
    for (std::string_view t = detail::next_token(rest); !t.empty(); t = detail::next_token(rest)) {
      if (n < want) {
        if (!detail::parse_double(t, v[n]) || !std::isfinite(v[n])) {
          fail(cur,
               "value " + std::to_string(n + 1) + " of bone " + quote(first) + " is not a finite number: " + quote(t));
        }
      }
      ++n;
    }
    if (n != want) {
      fail(cur,
           "bone " + quote(first) + " has " + std::to_string(n) + " values, its dofs need " + std::to_string(want));
    }
    seen[s] = 1;
    if (s == 0 || want > 0) ++seen_count;
  }
  if (in_frame) finish_frame();
  if (frames == 0) {
    throw ParseError(bytes.empty() ? "empty AMC file" : "AMC file has no frames", source,
                     std::max<std::size_t>(cur.line_number(), 1));
  }

  Motion motion;
  motion.skeleton = asf.skeleton;
  motion.fps = fps;
  motion.up = UpAxis::PosY;  // the ASF/AMC convention (CMU's data is Y-up)
  motion.unit = Unit::File;
  motion.file_unit_metres = asf.file_unit_metres();
  motion.positions = std::move(positions);
  motion.observed.assign(frames * nj, 1);
  motion.first_frame = first_number;
  motion.source = source;
  if (unit != Unit::File) motion = convert_units(motion, unit);
  return motion;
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
