// Forward kinematics of an ASF skeleton, for the AMC reader (lib/io/asf_amc.cpp): planned once
// per skeleton (each bone's axis frame C and C^-1, its offset direction x length and its
// rotation dofs; the root's frame and channel order), then one frame's joint positions from its
// channel values. Column vectors; a joint's global rotation is parent * C * M * C^-1, M the
// product of its dof rotations in the order the ASF lists them (the first applied first); a
// bone without dofs keeps its parent's rotation. Internal to libban_core (not installed);
// BAN_API only so that tests/test_io_asf_kinematics.cpp can call it.
#pragma once

#include "ban/export.hpp"

#include <array>
#include <cstddef>
#include <string_view>
#include <vector>

#include "ban/io/asf_amc.hpp"
#include "rotation.hpp"

namespace ban::io::detail {

constexpr double kPi = 3.14159265358979323846;

// "XYZ" (any case, any permutation) -> axis indices in application order; false otherwise.
bool parse_axis_order(std::string_view text, std::array<int, 3>& axes);

// Euler angles applied about `axes` in order (first rotation first): R = R3 * R2 * R1.
Mat3 euler(const Vec3& angles_rad, const std::array<int, 3>& axes);

class BAN_API AsfKinematics {
 public:
  // ArgumentError naming asf.source for a bad root axis order or root channel, or a bone with a
  // bad axis order, more than 3 dofs or a dof other than rx/ry/rz. `asf.skeleton` must have
  // asf.bones.size() + 1 joints (the root first).
  explicit AsfKinematics(const Asf& asf);

  // Values an AMC frame gives the root (asf.root_order's channels) and bone i (its dofs).
  std::size_t root_values() const noexcept { return root_channels_.size(); }
  std::size_t dofs(std::size_t bone) const { return bones_[bone].dof_count; }

  // One frame. `values` has 6 slots per joint, the root's first and bone i's at (i + 1) * 6,
  // each filled with the joint's channel values in ASF order (translations in the file's
  // length unit, angles times `to_rad` in radians); `out` gets x, y, z per skeleton joint.
  void pose(const double* values, double to_rad, double* out);

 private:
  struct Bone {
    Mat3 c, c_inv;
    Vec3 offset{0, 0, 0};  // direction * length
    std::array<int, 3> dof_axes{};
    std::size_t dof_count = 0;
  };
  static Bone plan_bone(const AsfBone& b, double asf_angle, const std::string& source);
  static std::vector<int> plan_root_channels(const Asf& asf);

  Mat3 root_c_, root_c_inv_;
  Vec3 root_position_;
  std::vector<int> root_channels_;  // per root value: 0..2 translation along x/y/z, 3..5 rotation about x/y/z
  std::vector<Bone> bones_;         // asf.bones order (joint i + 1)
  std::vector<int> parents_;        // the skeleton's
  std::vector<Mat3> global_;        // per joint, reused frame to frame
};

}  // namespace ban::io::detail
