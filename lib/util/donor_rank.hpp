// Joints ranked by how little their distance to one joint varies over a clip, for the rigid-body
// and pattern fills' donors (ban::rank_donors, over a Motion) and the local frame's carried joints
// (lib/preprocess.cpp, over tensors). Internal (lib/ only), header-only.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

namespace ban::detail {

// Every joint k != `joint` observed together with it in at least max(min_common_frames, 2) frames
// whose distance to it has a standard deviation (over those frames) of at most
// max_relative_spread times its mean distance, smallest deviation first (ties in joint order).
// point(f, j) gives a position (Eigen::Vector3d), seen(f, j) whether it is observed.
template <class Point, class Seen>
std::vector<std::size_t> rank_by_distance_spread(std::size_t frames, std::size_t joints, std::size_t joint, Point point,
                                                 Seen seen, std::size_t min_common_frames, double max_relative_spread) {
  std::vector<std::pair<double, std::size_t>> scored;
  for (std::size_t k = 0; k < joints; ++k) {
    if (k == joint) continue;
    std::size_t n = 0;
    double mean = 0.0, m2 = 0.0;  // Welford over the frames where both are observed
    for (std::size_t f = 0; f < frames; ++f) {
      if (!seen(f, joint) || !seen(f, k)) continue;
      const double d = (point(f, joint) - point(f, k)).norm(), delta = d - mean;
      mean += delta / static_cast<double>(++n);
      m2 += delta * (d - mean);
    }
    if (n < std::max<std::size_t>(min_common_frames, 2) || !(mean > 0.0)) continue;
    const double spread = std::sqrt(m2 / static_cast<double>(n - 1));
    if (spread <= max_relative_spread * mean) scored.emplace_back(spread, k);
  }
  std::stable_sort(scored.begin(), scored.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::size_t> out;
  for (const auto& s : scored) out.push_back(s.second);
  return out;
}

}  // namespace ban::detail
