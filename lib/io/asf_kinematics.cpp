#include "asf_kinematics.hpp"

#include <cctype>

#include "ban/error.hpp"
#include "text.hpp"

namespace ban::io::detail {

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

Mat3 euler(const Vec3& angles_rad, const std::array<int, 3>& axes) {
  Mat3 r;
  for (int i = 0; i < 3; ++i) {
    const int a = axes[static_cast<std::size_t>(i)];
    r = axis_rotation(a, angles_rad[static_cast<std::size_t>(a)]) * r;
  }
  return r;
}

AsfKinematics::AsfKinematics(const Asf& asf) : parents_(asf.skeleton.parents()), global_(asf.skeleton.size()) {
  const double asf_angle = asf.degrees ? kPi / 180.0 : 1.0;
  std::array<int, 3> root_axes{};
  if (!parse_axis_order(asf.root_axis_order, root_axes)) throw ArgumentError("bad ASF root axis order", asf.source);
  Vec3 root_orient{asf.root_orientation[0] * asf_angle, asf.root_orientation[1] * asf_angle,
                   asf.root_orientation[2] * asf_angle};
  root_c_ = euler(root_orient, root_axes);
  root_c_inv_ = transpose(root_c_);
  root_position_ = {asf.root_position[0], asf.root_position[1], asf.root_position[2]};
  root_channels_ = plan_root_channels(asf);
  bones_.reserve(asf.bones.size());
  for (const AsfBone& b : asf.bones) bones_.push_back(plan_bone(b, asf_angle, asf.source));
}

std::vector<int> AsfKinematics::plan_root_channels(const Asf& asf) {
  std::vector<int> channels;
  for (const std::string& ch : asf.root_order) {
    const std::string c = lower(ch);
    if (c.size() != 2 || (c[0] != 't' && c[0] != 'r') || c[1] < 'x' || c[1] > 'z' || channels.size() >= 6) {
      throw ArgumentError("bad ASF root channel " + quote(ch), asf.source);
    }
    channels.push_back((ch[0] == 't' || ch[0] == 'T' ? 0 : 3) +
                       (std::tolower(static_cast<unsigned char>(ch[1])) - 'x'));
  }
  return channels;
}

AsfKinematics::Bone AsfKinematics::plan_bone(const AsfBone& b, double asf_angle, const std::string& source) {
  Bone p;
  std::array<int, 3> axes{};
  if (!parse_axis_order(b.axis_order, axes)) throw ArgumentError("bad axis order of bone " + quote(b.name), source);
  p.c = euler({b.axis[0] * asf_angle, b.axis[1] * asf_angle, b.axis[2] * asf_angle}, axes);
  p.c_inv = transpose(p.c);
  p.offset = {b.direction[0] * b.length, b.direction[1] * b.length, b.direction[2] * b.length};
  if (b.dofs.size() > 3) throw ArgumentError("bone " + quote(b.name) + " has more than 3 dofs", source);
  p.dof_count = b.dofs.size();
  for (std::size_t d = 0; d < b.dofs.size(); ++d) {
    const std::string& dof = b.dofs[d];
    if (dof.size() != 2 || dof[0] != 'r' || dof[1] < 'x' || dof[1] > 'z') {
      throw ArgumentError("bone " + quote(b.name) + " has a bad dof " + quote(dof), source);
    }
    p.dof_axes[d] = dof[1] - 'x';
  }
  return p;
}

void AsfKinematics::pose(const double* values, double to_rad, double* out) {
  // Root: translation (plus the ASF position) and rotation C M C^-1, M from the channels in order.
  Mat3 m;
  for (std::size_t k = 0; k < root_channels_.size(); ++k) {
    if (root_channels_[k] >= 3) m = axis_rotation(root_channels_[k] - 3, values[k] * to_rad) * m;
  }
  Vec3 t = root_position_;
  for (std::size_t k = 0; k < root_channels_.size(); ++k) {
    if (root_channels_[k] < 3) t[static_cast<std::size_t>(root_channels_[k])] += values[k];
  }
  global_[0] = root_c_ * m * root_c_inv_;
  out[0] = t[0];
  out[1] = t[1];
  out[2] = t[2];
  for (std::size_t i = 0; i < bones_.size(); ++i) {
    const Bone& p = bones_[i];
    const std::size_t j = i + 1;
    const std::size_t parent = static_cast<std::size_t>(parents_[j]);
    Mat3 mb;
    const double* v = values + j * 6;
    for (std::size_t d = 0; d < p.dof_count; ++d) mb = axis_rotation(p.dof_axes[d], v[d] * to_rad) * mb;
    global_[j] = p.dof_count ? global_[parent] * p.c * mb * p.c_inv : global_[parent];
    const Vec3 e = global_[j] * p.offset;
    for (int a = 0; a < 3; ++a) out[j * 3 + a] = out[parent * 3 + a] + e[static_cast<std::size_t>(a)];
  }
}

}  // namespace ban::io::detail
