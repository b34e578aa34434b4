// A skeleton: named joints in topological order (every parent comes before its children) and
// the bones between them. Torch-free: readers, the recovery facade and the C API use it.
#pragma once

#include "ban/export.hpp"

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ban {

class BAN_API Skeleton {
 public:
  Skeleton() = default;
  // parents[i] is the index of joint i's parent, or -1 for a root. Throws ArgumentError when
  // names repeat or are empty, sizes differ, or a parent does not come before its child.
  Skeleton(std::vector<std::string> names, std::vector<int> parents);

  std::size_t size() const noexcept { return names_.size(); }
  bool empty() const noexcept { return names_.empty(); }
  const std::vector<std::string>& names() const noexcept { return names_; }
  const std::string& name(std::size_t joint) const { return names_.at(joint); }
  const std::vector<int>& parents() const noexcept { return parents_; }
  int parent(std::size_t joint) const { return parents_.at(joint); }

  // (parent, child) index pairs, one per non-root joint, in joint order.
  const std::vector<std::pair<int, int>>& bones() const noexcept { return bones_; }

  std::optional<std::size_t> find(std::string_view name) const;
  // Like find(), but throws SkeletonError naming the joint when it is absent.
  std::size_t index(std::string_view name) const;

  bool operator==(const Skeleton& other) const { return names_ == other.names_ && parents_ == other.parents_; }
  bool operator!=(const Skeleton& other) const { return !(*this == other); }

 private:
  std::vector<std::string> names_;
  std::vector<int> parents_;
  std::vector<std::pair<int, int>> bones_;
};

// The left/right mirror of every joint: out[j] is j's partner (j itself for a centre joint). A
// partner has the same name (after any "prefix:") with one side marker swapped: a leading
// l/r or L/R (CMU ASF "lfemur", marker names "LSHO"), Left/Right (BVH, LaFAN1, Mixamo),
// left_/right_ (SMPL), or a trailing _L/_R or _l/_r (Bandai Namco "Hand_L"); a name equal but for
// letter case counts when no exact one exists (OpenCap "r_knee" and "L_knee"). A joint whose
// swapped name is absent is its own mirror.
BAN_API std::vector<std::size_t> mirror_joints(const Skeleton& skeleton);

}  // namespace ban
