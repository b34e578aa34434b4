#include "ban/fill/gap_policy.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "ban/error.hpp"

namespace ban {

namespace {

void check_mask(const Motion& m, const char* what) {
  if (m.observed.size() != m.frames() * m.joints() || m.positions.size() != m.observed.size() * 3) {
    throw DataError(std::string(what) + ": " + std::to_string(m.observed.size()) + " observed flags and " +
                        std::to_string(m.positions.size()) + " values for " + std::to_string(m.joints()) + " joints",
                    m.source);
  }
}

void check_fps(double fps) {
  if (!(fps > 0.0) || !std::isfinite(fps)) {
    throw ArgumentError("a gap's duration needs a positive frame rate, got " + std::to_string(fps));
  }
}

// Makes the samples of `gap` missing in `m`.
void clear_gap(Motion& m, const Gap& gap) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t f = gap.first; f < gap.first + gap.length; ++f) {
    m.observed[f * m.joints() + gap.joint] = 0;
    for (int a = 0; a < 3; ++a) m.at(f, gap.joint, a) = nan;
  }
}

}  // namespace

std::vector<Gap> find_gaps(const Motion& motion) {
  check_mask(motion, "find_gaps");
  std::vector<Gap> gaps;
  const std::size_t frames = motion.frames();
  for (std::size_t j = 0; j < motion.joints(); ++j) {
    for (std::size_t f = 0; f < frames;) {
      if (motion.is_observed(f, j)) {
        ++f;
        continue;
      }
      std::size_t end = f;
      while (end < frames && !motion.is_observed(end, j)) ++end;
      gaps.push_back({j, f, end - f});
      f = end;
    }
  }
  return gaps;
}

double gap_seconds(const Gap& gap, double fps) {
  check_fps(fps);
  return static_cast<double>(gap.length) / fps;
}

bool is_long_gap(const Gap& gap, double fps, double max_gap_seconds) {
  if (std::isnan(max_gap_seconds) || max_gap_seconds < 0.0) {
    throw ArgumentError("the maximum gap must be a non-negative number of seconds, got " +
                        std::to_string(max_gap_seconds));
  }
  return gap_seconds(gap, fps) > max_gap_seconds;
}

namespace {

void check_same_shape(const Motion& damaged, const Motion& filled, const char* what) {
  check_mask(filled, (std::string(what) + " (filled clip)").c_str());
  if (filled.frames() != damaged.frames() || filled.skeleton.names() != damaged.skeleton.names()) {
    throw DataError(std::string(what) + ": the filled clip (" + std::to_string(filled.frames()) + " frames, " +
                        std::to_string(filled.joints()) + " joints) is not the damaged one's shape (" +
                        std::to_string(damaged.frames()) + " frames, " + std::to_string(damaged.joints()) + " joints)",
                    damaged.source);
  }
}

// Clears the gaps `open` says to and reports every gap.
template <typename Open>
std::vector<GapOutcome> leave_open(const Motion& damaged, Motion& filled, Open open, OpenReason reason) {
  std::vector<GapOutcome> out;
  for (const Gap& gap : find_gaps(damaged)) {
    const bool left = open(gap);
    if (left) clear_gap(filled, gap);
    out.push_back({gap, !left, left ? reason : OpenReason::Filled});
  }
  return out;
}

}  // namespace

std::vector<GapOutcome> leave_long_gaps_open(const Motion& damaged, Motion& filled, double max_gap_seconds) {
  check_same_shape(damaged, filled, "leave_long_gaps_open");
  return leave_open(
      damaged, filled, [&](const Gap& gap) { return is_long_gap(gap, damaged.fps, max_gap_seconds); },
      OpenReason::TooLong);
}

std::vector<GapOutcome> leave_joints_open(const Motion& damaged, Motion& filled,
                                          const std::vector<std::string>& joints) {
  check_same_shape(damaged, filled, "leave_joints_open");
  std::vector<bool> open(damaged.joints(), false);
  for (const std::string& name : joints) open[damaged.skeleton.index(name)] = true;  // SkeletonError naming it
  return leave_open(
      damaged, filled, [&](const Gap& gap) { return open[gap.joint]; }, OpenReason::NotToFill);
}

std::vector<GapOutcome> leave_unseen_joints_open(const Motion& damaged, Motion& filled,
                                                 const std::vector<bool>& knows) {
  check_same_shape(damaged, filled, "leave_unseen_joints_open");
  if (!knows.empty() && knows.size() != damaged.joints()) {
    throw DataError("leave_unseen_joints_open: " + std::to_string(knows.size()) + " flags for " +
                        std::to_string(damaged.joints()) + " joints",
                    damaged.source);
  }
  return leave_open(
      damaged, filled,
      [&](const Gap& gap) { return gap.length == damaged.frames() && (knows.empty() || !knows[gap.joint]); },
      OpenReason::NeverObserved);
}

std::vector<GapOutcome> leave_quantities_open(const Motion& damaged, Motion& filled) {
  check_same_shape(damaged, filled, "leave_quantities_open");
  std::vector<bool> open(damaged.joints(), false);
  for (const std::string& name : damaged.quantities)
    if (auto j = damaged.skeleton.find(name)) open[*j] = true;
  return leave_open(
      damaged, filled, [&](const Gap& gap) { return open[gap.joint]; }, OpenReason::NotPosition);
}

std::vector<GapOutcome> leave_unfillable_open(const Motion& damaged, Motion& filled, const std::vector<bool>& knows,
                                              bool fill_unseen) {
  std::vector<GapOutcome> out = leave_quantities_open(damaged, filled);
  if (!fill_unseen) out = both_filled(out, leave_unseen_joints_open(damaged, filled, knows));
  return out;
}

const char* to_string(OpenReason reason) noexcept {
  switch (reason) {
    case OpenReason::TooLong:
      return "longer than the maximum gap";
    case OpenReason::NotToFill:
      return "a joint not to fill";
    case OpenReason::NeverObserved:
      return "never observed in the clip, and no model that knows it filled it";
    case OpenReason::NotPosition:
      return "not a position (an angle, force, moment or power point)";
    default:
      return "";
  }
}

std::vector<GapOutcome> both_filled(const std::vector<GapOutcome>& a, const std::vector<GapOutcome>& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  if (a.size() != b.size()) throw ArgumentError("gap outcomes of different clips");
  std::vector<GapOutcome> out = a;
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i].filled = a[i].filled && b[i].filled;
    if (a[i].filled) out[i].reason = b[i].reason;
  }
  return out;
}

}  // namespace ban
