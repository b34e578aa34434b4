#include "ban/recover/boundary_blend.hpp"

#include <algorithm>
#include <cmath>

namespace ban {

std::vector<std::size_t> distance_to_observed(const Motion& clip) {
  const std::size_t F = clip.frames(), J = clip.joints();
  std::vector<std::size_t> distance(F * J, F + 1);
  for (std::size_t j = 0; j < J; ++j) {
    std::size_t d = F + 1;
    for (std::size_t f = 0; f < F; ++f) {
      d = clip.is_observed(f, j) ? 0 : std::min(d + 1, F + 1);
      distance[f * J + j] = d;
    }
    d = F + 1;
    for (std::size_t f = F; f-- > 0;) {
      d = clip.is_observed(f, j) ? 0 : std::min(d + 1, F + 1);
      distance[f * J + j] = std::min(distance[f * J + j], d);
    }
  }
  return distance;
}

double boundary_weight(std::size_t distance, std::size_t frames, double fps, double blend_seconds) {
  if (!(blend_seconds > 0.0) || distance > frames) return 0.0;
  return std::exp(-static_cast<double>(distance) / (fps * blend_seconds));
}

}  // namespace ban
