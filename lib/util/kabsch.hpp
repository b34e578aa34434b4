// The least-squares rigid motion between two point sets (Kabsch 1976), for the rigid-body fill
// (lib/fill/rigid_body.cpp) and the local frame's carried joints (lib/preprocess.cpp). Internal
// (lib/ only), header-only over Eigen.
#pragma once

#include <Eigen/Dense>
#include <optional>
#include <vector>

namespace ban::detail {

struct Rigid {
  Eigen::Matrix3d R;
  Eigen::Vector3d t;  // p' = R p + t
};

// The rotation and translation taking `from` onto `to` (same size, at least one point) in the
// least-squares sense; none when the points are (nearly) collinear, so the rotation about their
// line is not determined.
inline std::optional<Rigid> kabsch(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to) {
  using Eigen::Matrix3d;
  using Eigen::Vector3d;
  Vector3d cf = Vector3d::Zero(), ct = Vector3d::Zero();
  for (std::size_t i = 0; i < from.size(); ++i) cf += from[i], ct += to[i];
  cf /= static_cast<double>(from.size());
  ct /= static_cast<double>(to.size());
  Matrix3d H = Matrix3d::Zero();
  for (std::size_t i = 0; i < from.size(); ++i) H += (from[i] - cf) * (to[i] - ct).transpose();
  const Eigen::JacobiSVD<Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Vector3d s = svd.singularValues();
  if (!(s(1) > 1e-9 * s(0))) return std::nullopt;
  Matrix3d d = Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  Rigid r;
  r.R = svd.matrixV() * d * svd.matrixU().transpose();
  r.t = ct - r.R * cf;
  return r;
}

}  // namespace ban::detail
