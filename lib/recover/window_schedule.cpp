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

std::vector<std::size_t> windows_holding(const std::vector<std::size_t>& starts, std::size_t window,
                                         const std::vector<bool>& needed) {
  std::vector<std::size_t> next(needed.size() + 1, needed.size());  // next needed frame at or after f
  for (std::size_t f = needed.size(); f-- > 0;) next[f] = needed[f] ? f : next[f + 1];
  std::vector<std::size_t> out;
  for (std::size_t s : starts)
    if (s < needed.size() && next[s] < s + window) out.push_back(s);
  return out;
}

}  // namespace ban
