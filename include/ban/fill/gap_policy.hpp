// Gaps and the maximum-gap policy: which runs of missing samples a clip has, and which of them
// a fill should leave open because they are too long to trust a filler with (an animator would
// rather re-shoot or hand-key a 3 s hole than accept an invented trajectory). Fillers fill
// every gap; the policy is applied afterwards by restoring the long gaps of the damaged clip as
// missing in the filled one. Torch-free.
#pragma once

#include "ban/export.hpp"

#include <cstddef>
#include <string>
#include <vector>

#include "ban/motion.hpp"

namespace ban {

// One gap: frames [first, first + length) of `joint` are missing, and the frames just outside
// that range (when they exist) are observed.
struct BAN_API Gap {
  std::size_t joint = 0;
  std::size_t first = 0;
  std::size_t length = 0;  // frames, >= 1

  bool operator==(const Gap& o) const { return joint == o.joint && first == o.first && length == o.length; }
  bool operator!=(const Gap& o) const { return !(*this == o); }
};

// The maximal runs of missing samples of `motion`, per joint in joint order, then by first
// frame. A gap may touch the clip's start or end. Throws DataError when the observed mask's size
// is not frames * joints.
BAN_API std::vector<Gap> find_gaps(const Motion& motion);

// The gap's duration in seconds: length / fps. ArgumentError when fps is not positive and finite.
BAN_API double gap_seconds(const Gap& gap, double fps);

// Whether a gap is too long to fill: its duration exceeds `max_gap_seconds`. A non-finite (+inf)
// limit keeps every gap fillable. ArgumentError when max_gap_seconds is negative or NaN, or fps is
// not positive and finite.
BAN_API bool is_long_gap(const Gap& gap, double fps, double max_gap_seconds);

// Why a gap was left missing (GapOutcome::reason).
enum class OpenReason {
  Filled,         // not left open
  TooLong,        // longer than the maximum gap (leave_long_gaps_open)
  NotToFill,      // of a joint not to fill (leave_joints_open: --only / --exclude)
  NeverObserved,  // the joint is never observed in the clip and no model that knows it filled it
  NotPosition,    // a point holding another quantity (Motion::quantities: an angle, a force, ...)
};

// "", "longer than the maximum gap", "a joint not to fill", "never observed in the clip, and no
// model that knows it filled it", "not a position (an angle, force, moment or power point)".
BAN_API const char* to_string(OpenReason reason) noexcept;

struct BAN_API GapOutcome {
  Gap gap;
  bool filled = false;  // false: left missing, for `reason`
  OpenReason reason = OpenReason::Filled;
};

// The policy applied after a fill: `filled` is `damaged` after some GapFiller (same skeleton
// names, frame count and fps; every sample observed). Every gap of `damaged` longer than
// `max_gap_seconds` is made missing again in `filled` (NaN positions, observed = 0); every other
// sample of `filled` is left bit for bit. Returns every gap of `damaged` (find_gaps order) with
// whether it stays filled. DataError when the two clips' shapes differ; ArgumentError as
// is_long_gap.
BAN_API std::vector<GapOutcome> leave_long_gaps_open(const Motion& damaged, Motion& filled, double max_gap_seconds);

// The same for joints: every gap of the joints named in `joints` (SkeletonError for a name the
// clip lacks) is left missing in `filled`, the rest bit for bit (`ban recover --only/--exclude`).
BAN_API std::vector<GapOutcome> leave_joints_open(const Motion& damaged, Motion& filled,
                                                  const std::vector<std::string>& joints);

// The same for joints never observed in `damaged` (one gap covering every frame) unless
// `knows[j]` (MethodFill::knows: the fill drew on data beyond the clip for that joint, a network
// or a trained pose dictionary). Without such data no fill can know where a joint the clip never
// shows is: the classical fills put it at its nearest observed ancestor or the observed joints'
// mean (tens of centimetres off), and a marker file's never-used points (a C3D's unused labels,
// a modelled output such as a joint power) would be written as measured trajectories. An empty
// `knows` counts as all false; DataError when it has another size than the clip's joints.
BAN_API std::vector<GapOutcome> leave_unseen_joints_open(const Motion& damaged, Motion& filled,
                                                         const std::vector<bool>& knows);
// The gaps of damaged.quantities' points (which fill_with leaves as they are), reported as open
// (OpenReason::NotPosition) and made missing in `filled` should anything have filled them.
BAN_API std::vector<GapOutcome> leave_quantities_open(const Motion& damaged, Motion& filled);
// What every front end applies after fill_with: leave_quantities_open, then (unless
// fill_unseen) leave_unseen_joints_open with `knows` (MethodFill::knows), joined by both_filled.
BAN_API std::vector<GapOutcome> leave_unfillable_open(const Motion& damaged, Motion& filled,
                                                      const std::vector<bool>& knows, bool fill_unseen);
// Two policies' outcomes of one clip together: a gap stays filled when both left it filled
// (an empty list counts as "every gap filled"); an open gap keeps the first policy's reason.
BAN_API std::vector<GapOutcome> both_filled(const std::vector<GapOutcome>& a, const std::vector<GapOutcome>& b);

}  // namespace ban
