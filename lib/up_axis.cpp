#include "ban/up_axis.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "ban/convention.hpp"
#include "ban/error.hpp"
#include "util/check.hpp"

namespace ban {

namespace {

// out = R p for the rotation taking `up` onto +y (forward) or its inverse; only exact moves.
std::array<double, 3> turn(const double* p, UpAxis up, bool forward) {
  const double x = p[0], y = p[1], z = p[2];
  switch (up) {
    case UpAxis::PosZ:  // about x by -90 degrees
      return forward ? std::array<double, 3>{x, z, -y} : std::array<double, 3>{x, -z, y};
    case UpAxis::NegZ:
      return forward ? std::array<double, 3>{x, -z, y} : std::array<double, 3>{x, z, -y};
    case UpAxis::PosX:  // about z by +90 degrees
      return forward ? std::array<double, 3>{-y, x, z} : std::array<double, 3>{y, -x, z};
    case UpAxis::NegX:
      return forward ? std::array<double, 3>{y, -x, z} : std::array<double, 3>{-y, x, z};
    case UpAxis::NegY:  // about x by 180 degrees (its own inverse)
      return {x, -y, -z};
    default:
      return {x, y, z};
  }
}

Motion turned(const Motion& clip, UpAxis up, bool forward) {
  Motion out = clip;
  out.up = forward ? UpAxis::PosY : up;
  if (up == UpAxis::Unknown || up == UpAxis::PosY) return out;
  for (std::size_t i = 0; i < clip.observed.size(); ++i) {
    const std::array<double, 3> q = turn(&clip.positions[3 * i], up, forward);
    std::copy(q.begin(), q.end(), out.positions.begin() + static_cast<std::ptrdiff_t>(3 * i));
  }
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

UpDetection detect_up_axis(const Motion& clip, double min_ratio) {
  BAN_CHECK(min_ratio >= 1.0, ArgumentError, "detect_up_axis: min_ratio must be >= 1, got {}", min_ratio);
  std::array<std::vector<double>, 3> extents;
  for (std::size_t f = 0; f < clip.frames(); ++f) {
    std::array<double, 3> lo{INFINITY, INFINITY, INFINITY}, hi{-INFINITY, -INFINITY, -INFINITY};
    std::size_t seen = 0;
    for (std::size_t j = 0; j < clip.joints(); ++j) {
      if (!clip.is_observed(f, j)) continue;
      ++seen;
      for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], clip.at(f, j, a)), hi[a] = std::max(hi[a], clip.at(f, j, a));
    }
    if (seen < 3) continue;
    for (int a = 0; a < 3; ++a) extents[a].push_back(hi[a] - lo[a]);
  }
  UpDetection d;
  if (extents[0].empty()) {
    d.why = "no frame has 3 observed points";
    return d;
  }
  for (int a = 0; a < 3; ++a) d.extent[a] = median(extents[a]);
  const int best = static_cast<int>(std::max_element(d.extent, d.extent + 3) - d.extent);
  double next = 0.0;
  for (int a = 0; a < 3; ++a)
    if (a != best) next = std::max(next, d.extent[a]);
  const char* names[] = {"x", "y", "z"};
  d.why = fmt::format("median extents x {:.3g}, y {:.3g}, z {:.3g}", d.extent[0], d.extent[1], d.extent[2]);
  if (!(d.extent[best] >= min_ratio * next) || !(d.extent[best] > 0.0)) {
    d.why += fmt::format(": no axis is {:g}x taller than the others", min_ratio);
    return d;
  }
  d.axis = best == 0 ? UpAxis::PosX : best == 1 ? UpAxis::PosY : UpAxis::PosZ;
  d.why += fmt::format(": the body is tallest along {}", names[best]);
  return d;
}

UpAxis resolve_up_axis(const Motion& clip, UpAxis given, std::string* why) {
  auto say = [&](const std::string& s) {
    if (why) *why = s;
  };
  if (given != UpAxis::Unknown) {
    say(std::string(to_string(given)) + " (given)");
    return given;
  }
  if (clip.up != UpAxis::Unknown) {
    say(std::string(to_string(clip.up)) + " (stated by the file)");
    return clip.up;
  }
  const std::vector<ConventionMatch> ranked = rank_conventions(clip.skeleton.names());
  if (!ranked.empty() && ranked.front().recognised()) {
    say("+y (not stated; " + describe(ranked.front()) + ", a skeleton convention, and those are Y-up)");
    return UpAxis::PosY;
  }
  const UpDetection d = detect_up_axis(clip);
  if (d.axis != UpAxis::Unknown) {
    say(std::string(to_string(d.axis)) + " (detected: " + d.why + ")");
    return d.axis;
  }
  say("+y (not stated, not detected: " + d.why + "; pass --up to say)");
  return UpAxis::PosY;
}

Motion turn_to_y_up(const Motion& clip, UpAxis up) { return turned(clip, up, true); }
Motion turn_from_y_up(const Motion& clip, UpAxis up) { return turned(clip, up, false); }

}  // namespace ban
