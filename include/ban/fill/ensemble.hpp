// Model averaging with per-gap self-validation: several gap fillers fill the same clip, and each
// gap takes a weighted mean of their fills, weighted by how well each filler did on *probe gaps*
// of the same joint and length cut into observed stretches of the same clip nearby, where the
// truth is known. No filler wins everywhere (a network on fast motion and long gaps, the pose
// dictionary where the other joints pin the missing one, interpolation on slow motion and short
// gaps); the probes let the clip itself say which is right here. After Tits, Tilmanne & Dutoit
// 2018 (PLoS ONE, "Robust and automatic motion-capture data recovery using soft skeleton
// constraints and model averaging"), which weights fillers by a plausibility score; here the
// score is the measured error on probes. Torch-free; see docs/recovery.md.
#pragma once

#include "ban/export.hpp"

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "ban/fill/bone_constraint.hpp"
#include "ban/fill/gap_filler.hpp"

namespace ban {

struct Gap;  // ban/fill/gap_policy.hpp

namespace ensemble_detail {
using Interval = Gap;  // a gap or a probe: joint, first frame, length
struct ProbeScore;
struct ProbePlan;
struct Limits;
class ProbePlanner;
class ProbePool;
}  // namespace ensemble_detail

struct BAN_API EnsembleOptions {
  // Observed frames kept between a probe and any gap (real or probe) of its joint, as a share of
  // the gap's length, and at least min_guard_seconds: the probe must be a separate gap.
  double guard_fraction = 0.5;
  double min_guard_seconds = 0.1;
  // Probes per gap (the nearest free places before and after it). 0 disables probing: every
  // gap then uses the members' prior weights.
  std::size_t probes_per_gap = 2;
  // A member's weight is 1 / (expected^2 + floor^2), expected its probe RMSE shrunk towards its
  // prior (EnsembleMember; in the clip's units: floor_metres converted), so near-perfect probes
  // cannot take all the weight.
  double floor_metres = 0.002;
  // Only members whose probe error is within this factor of the best member's are averaged.
  double keep_within = 2.0;
  // The exponent p of the weights 1 / (expected^2 + floor^2)^(p/2) of a gap whose evidence is
  // probes on its own joint (sources "probes" and "joint"); other gaps keep p = 2. A larger p
  // leans harder on the member the gap's own probes favour. 2 (the default) = inverse squares
  // everywhere; the marker ensembles use DefaultFillOptions::marker_own_probe_power.
  double own_probe_power = 2.0;
  // true: each gap takes the fill of the one member with the lowest expected error (ties: the
  // first member), not a weighted mean (`ban recover --method auto`). keep_within and floor then
  // play no part in the choice.
  bool pick_best = false;
  // A gap whose own probes cover less than this share of its length takes the errors measured on
  // probes of a comparable length (within this share either way): on its joint near other gaps,
  // then on other joints (borrow_probes), then anywhere in the clip, before the priors.
  double min_probe_share = 0.5;
  // Where no comparable probe fits on the gap's own joint (a clip barely longer than the gap),
  // probes of its length go on other joints (the ones that move most like it first, near the
  // gap in time), filled by every member in a second probed copy of the clip.
  bool borrow_probes = true;
  // Plausibility: a member's fill is left out of a gap frame where it leaves the box of the
  // clip's observed positions grown by plausible_margin of its size on each side, or moves to or
  // from it faster than plausible_speed times the fastest observed step of any joint in the clip
  // (an exploding fill; the frame's weights are then over the other members), or puts the joint
  // farther from the centroid of the frame's observed joints than it ever is in the clip's
  // observed frames (its reach) by more than reach_margin of that reach plus reach_margin of the
  // largest reach of any joint (a joint left behind while the body runs on). When no member
  // passes at a frame, none is left out there. 0 disables a check.
  double plausible_speed = 3.0;
  double plausible_margin = 0.25;
  double reach_margin = 0.5;
  // Consensus: a member whose fill of a gap lies farther (RMS over the gap frames) from the
  // members' median than consensus_factor times the larger of its expected error and the lowest
  // prior error of any member at that length is left out of the gap. The median is per frame and
  // coordinate, each member weighted by the inverse square of its prior error at the gap's
  // length; a member with more than half of that weight, and any member when fewer than three
  // filled the frame, is never left out. Only gaps weighted by probes on other joints or by the
  // priors alone are checked (with probes on the gap's own joint it raised the CMU val split's
  // random 40 % by 21 %): it catches a member that such evidence trusted and that breaks on the
  // gap itself (a rigid-body fill whose donors moved apart). 0 (the default) disables it; the
  // marker ensembles turn it on (DefaultFillOptions::marker_consensus_factor); not used by
  // pick_best.
  double consensus_factor = 0.0;
  // A joint whose observed positions all lie within static_metres of their mean on every axis,
  // observed in one second's worth of frames at least, its first and last observed frames half
  // the clip apart, is static (a marker on the floor, a root pinned at the origin): its gaps are
  // filled by linear interpolation between the gap's edges (held at the clip's ends) whatever the
  // members' evidence, which for such a joint can only come from other, moving joints. The bone
  // step (constrain_bones) still applies after. 0 disables.
  double static_metres = 0.001;
  // How many seconds of probe samples the prior counts as (see EnsembleMember). 0 = probes alone.
  double prior_seconds = 0.25;
  // true: each member fills only the probed copy, and the real gaps take their values from that
  // fill too (half the work; the probes then hide a little context near real gaps; on the val
  // split the RMSE changed by less than 1 %, docs/model.md). false: each member also fills the
  // clip as it is.
  bool single_pass = true;
  // After averaging, pull the filled samples to the bone lengths the clip shows
  // (ban/fill/bone_constraint.hpp). Off = the weighted mean as it is.
  bool constrain_bones = false;
  BoneConstraintOptions bones;
  // A clip without bones (a marker set) gets them for the bone step from its own steadiest marker
  // pairs (ban::rigid_marker_tree of the clip), each filled sample carrying its gap's expected
  // error for bones.min_error_over_spread. false: such a clip has no bone step.
  bool bones_from_marker_tree = false;
  // Members fill at the same time on up to this many threads (0 = one per core; 1 = one after
  // the other), the costliest (EnsembleMember::cost) first. The result does not depend on it.
  std::size_t threads = 0;
};

// A member and its prior: the RMSE it is expected to make on a gap of L seconds,
// prior_metres + prior_metres_per_second * L (fitted on validation data). The prior weights gaps
// where nothing could be probed, and shrinks probe errors measured on few samples:
//   log expected = (n * log probe_rmse + n0 * log prior(L)) / (n + n0),
// n the probe samples, n0 = EnsembleOptions::prior_seconds * fps.
struct BAN_API EnsembleMember {
  EnsembleMember(std::shared_ptr<const GapFiller> f, double metres = 0.03, double metres_per_second = 0.0,
                 std::string n = {})
      : filler(std::move(f)), prior_metres(metres), prior_metres_per_second(metres_per_second), name(std::move(n)) {}
  std::shared_ptr<const GapFiller> filler;
  double prior_metres;             // > 0
  double prior_metres_per_second;  // >= 0
  // >= 0, default 0: for fills whose error grows faster than the gap (interpolation, LRMC).
  double prior_metres_per_second_squared = 0.0;
  std::string name;   // in reports; empty = filler->name()
  double cost = 1.0;  // relative fill time: with several threads the costliest start first
  // A partial member may leave samples missing where it has no estimate (the rigid-body fill
  // of a marker without donors): it is then scored on the probe samples it filled only, and each
  // gap frame it left is weighted over the members that filled it. A member not marked partial
  // that leaves a sample missing is an InternalError.
  bool partial = false;
  // Expected RMSE (metres) of a gap of `seconds`: a + b s + c s².
  double prior(double seconds) const {
    return prior_metres + (prior_metres_per_second + prior_metres_per_second_squared * seconds) * seconds;
  }
};

// One filled gap and how it was filled (the fill report).
struct BAN_API EnsembleGap {
  std::size_t joint = 0, first = 0, frames = 0;  // frames [first, first + frames) of joint
  std::size_t probe_frames = 0;                  // probe samples this gap's weights come from
  std::string source;                 // "probes", "joint", "other joints", "clip", "prior" or "static" (weights all 0)
  std::vector<double> probe_rmse;     // per member (clip units; NaN = not probed)
  std::vector<double> expected_rmse;  // per member, probes and prior together (clip units)
  std::vector<std::size_t> implausible_frames;  // per member: gap frames the plausibility check left out
  std::vector<bool> dissenting;                 // per member: left out by the consensus check
  // Per member, its weight averaged over the gap's frames, summing to 1: a frame that a partial
  // member left, or where the plausibility check left a member out, is weighted over the others.
  std::vector<double> weights;
  // Source "static": the RMS distance of the joint's observed positions from their mean (clip
  // units), the gap's expected error; NaN otherwise.
  double static_rms = std::numeric_limits<double>::quiet_NaN();
  // The gap's expected RMSE (clip units): its members' expected errors weighted by their weights.
  double expected() const noexcept {
    double e = 0.0;
    for (std::size_t k = 0; k < weights.size() && k < expected_rmse.size(); ++k)
      if (weights[k] > 0.0) e += weights[k] * expected_rmse[k];
    return e;
  }
  // The member with the largest weight (under pick_best, the one that filled the gap).
  std::size_t top_member() const noexcept {
    std::size_t best = 0;
    for (std::size_t k = 1; k < weights.size(); ++k)
      if (weights[k] > weights[best]) best = k;
    return best;
  }
};

class BAN_API EnsembleFiller : public GapFiller {
 public:
  // ArgumentError for no members, a null filler, a bad prior or bad options. A clip whose unit's
  // size is unknown (Unit::File without a scale) is filled as if it were in metres.
  EnsembleFiller(std::vector<EnsembleMember> members, EnsembleOptions options = {}, std::string name = "ensemble");

  std::string name() const override { return name_; }
  Motion fill(const Motion& damaged) const override;
  // The fill and, per gap, the weights used; member_seconds (may be null) gets each member's
  // fill time.
  Motion fill(const Motion& damaged, std::vector<EnsembleGap>* report,
              std::vector<double>* member_seconds = nullptr) const;

  const std::vector<EnsembleMember>& members() const noexcept { return members_; }
  const EnsembleOptions& options() const noexcept { return options_; }

 private:
  using Interval = ensemble_detail::Interval;
  using ProbeScore = ensemble_detail::ProbeScore;
  using ProbePool = ensemble_detail::ProbePool;
  struct Fills {
    std::vector<Motion> probed, borrowed, clip;  // per member; clip empty when single_pass
    std::vector<double> seconds;
  };
  // Up to probes_per_gap probe stretches per gap, alternating before and after it, and the
  // borrowed probes of gaps with none of a comparable length.
  // Per member, the frames of `gap` where its fill fails the plausibility check (EnsembleOptions).
  std::vector<std::vector<std::uint8_t>> implausible(const Interval& gap, const std::vector<Motion>& fills,
                                                     const ensemble_detail::Limits& limits) const;
  ensemble_detail::ProbePlan plan_probes(const Motion& damaged, const std::vector<Interval>& gaps) const;
  void plan_borrowed(const Motion& damaged, const std::vector<Interval>& gaps, ensemble_detail::ProbePlanner& planner,
                     ensemble_detail::ProbePlan& plan) const;
  std::size_t guard_frames(const Interval& gap, double fps) const;
  bool comparable(std::size_t probe_length, std::size_t gap_length) const;
  struct Evidence;
  Fills fill_members(const Motion& damaged, const ensemble_detail::ProbePlan& plan) const;
  Evidence score_probes(const Motion& damaged, const ensemble_detail::ProbePlan& plan, const Fills& fills) const;
  // The bone step on `out` (options_.bones; a clip without bones: bones_from_marker_tree).
  void constrain_bones(const Motion& damaged, const std::vector<double>& expected, Motion& out) const;
  std::pair<ProbeScore, std::string> evidence(const Interval& gap, const ProbeScore& own, const ProbeScore& borrowed,
                                              const ProbePool& joint, const ProbePool& clip) const;
  // A gap's expected error per member (probes shrunk towards priors) and its weights.
  EnsembleGap gap_weights(const Interval& gap, const ensemble_detail::ProbeScore* score, const std::string& source,
                          double fps, double metres) const;
  // The report of a gap of a static joint (EnsembleOptions::static_metres) of that RMS spread.
  EnsembleGap static_gap(const Interval& gap, double rms) const;
  // The weights of expected errors (clip units; +inf = no fill) of a gap whose evidence came from
  // `source` (EnsembleGap::source): pick_best, or inverse powers (own_probe_power).
  std::vector<double> weigh(const std::vector<double>& expected, double metres, const std::string& source) const;

  std::vector<EnsembleMember> members_;
  EnsembleOptions options_;
  std::string name_;
};

}  // namespace ban
