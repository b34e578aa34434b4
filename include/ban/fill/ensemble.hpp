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

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "ban/fill/gap_filler.hpp"

namespace ban {

struct EnsembleOptions {
  // Observed frames kept between a probe and any gap (real or probe) of its joint, as a share of
  // the gap's length, and at least min_guard_seconds: the probe must be a separate gap.
  double guard_fraction = 0.5;
  double min_guard_seconds = 0.1;
  // Probes per gap (the nearest free places before and after it). 0 disables probing: every
  // gap then uses the members' prior weights.
  std::size_t probes_per_gap = 2;
  // A member's weight is prior * 1 / (error^2 + floor^2), error the RMS over its probes (in the
  // clip's units: floor_metres converted), so near-perfect probes cannot take all the weight.
  double floor_metres = 0.002;
  // Only members whose probe error is within this factor of the best member's are averaged.
  double keep_within = 2.0;
  // Gaps whose probes are shorter than this share of the gap borrow the errors measured on all
  // probes of the same joint, then of the whole clip (pooled), before falling back to priors.
  double min_probe_share = 0.5;
};

struct EnsembleMember {
  EnsembleMember(std::shared_ptr<const GapFiller> f, double p = 1.0, std::string n = {})
      : filler(std::move(f)), prior(p), name(std::move(n)) {}
  std::shared_ptr<const GapFiller> filler;
  double prior;        // relative weight for gaps where nothing could be probed; > 0
  std::string name;    // in reports; empty = filler->name()
};

// One filled gap and how it was filled (the fill report).
struct EnsembleGap {
  std::size_t joint = 0, first = 0, frames = 0;  // frames [first, first + frames) of joint
  std::size_t probe_frames = 0;                  // probe samples this gap's weights come from
  std::string source;                            // "probes", "joint", "clip" or "prior"
  std::vector<double> probe_rmse;                // per member (clip units; NaN = not probed)
  std::vector<double> weights;                   // per member, summing to 1
};

class EnsembleFiller : public GapFiller {
 public:
  // ArgumentError for no members, a null filler, a prior <= 0 or bad options.
  EnsembleFiller(std::vector<EnsembleMember> members, EnsembleOptions options = {}, std::string name = "ensemble");

  std::string name() const override { return name_; }
  Motion fill(const Motion& damaged) const override;
  // The fill and, per gap, the weights used.
  Motion fill(const Motion& damaged, std::vector<EnsembleGap>* report) const;

  const std::vector<EnsembleMember>& members() const noexcept { return members_; }

 private:
  std::vector<EnsembleMember> members_;
  EnsembleOptions options_;
  std::string name_;
};

}  // namespace ban
