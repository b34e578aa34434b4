#include "ban/recover/window_schedule.hpp"

#include <algorithm>
#include <cmath>

#include "ban/error.hpp"

namespace ban {

std::vector<std::size_t> window_starts(std::size_t frames, std::size_t window, double overlap) {
  if (!(overlap >= 0.0 && overlap < 1.0)) throw ArgumentError("recover: overlap must be in [0, 1)");
  if (window == 0) throw ArgumentError("recover: the window must have at least one frame");
  const auto hop =
      static_cast<std::size_t>(std::max<long>(1, std::lround(static_cast<double>(window) * (1.0 - overlap))));
  std::vector<std::size_t> starts;
  if (frames <= window) return {0};
  for (std::size_t s = 0; s + window < frames; s += hop) starts.push_back(s);
  starts.push_back(frames - window);
  return starts;
}

}  // namespace ban
