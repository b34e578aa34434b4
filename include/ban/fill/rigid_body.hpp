// The fills marker users know from Vicon Nexus, QTM and Motive, for any marker set (or joint
// set), needing no model: rigid-body fill (a missing marker follows three or more markers that
// move rigidly with it) and pattern fill (a missing marker follows one donor marker's motion).
// Donors are found from the clip itself: the markers whose distance to the missing one varies
// least over the frames where both are observed. Torch-free; docs/recovery.md ("Marker fills").
//
// Both fill each gap from its edges: with reference frames r0 (the last frame before the gap
// where the marker and its donors are all observed) and r1 (the first after), a gap frame f gets
//   rigid body: T_r(f) applied to the marker at r, T_r(f) the least-squares rigid transform
//     (Kabsch) taking the donors at r onto the donors at f;
//   pattern:    the donor at f plus the marker's offset from the donor at r;
// each computed from r0 and from r1 and blended linearly across the gap (one side alone when
// the gap touches the clip's start or end). A gap whose donors are not observed over the whole
// gap and at a reference frame, or where no donor qualifies, gets the linear fill (LinearFiller),
// or stays missing with linear_fallback off (as an ensemble member: EnsembleMember::partial).
#pragma once

#include "ban/export.hpp"

#include <cstddef>
#include <string>
#include <vector>

#include "ban/fill/gap_filler.hpp"

namespace ban {

struct BAN_API DonorOptions {
  // A donor must be observed together with the marker in at least this many frames.
  std::size_t min_common_frames = 10;
  // ... and its distance to the marker must vary (standard deviation over those frames) by at
  // most this share of the mean distance: 0.1 keeps markers on the same limb segment.
  double max_relative_spread = 0.1;
};

// The clip's candidate donors of `joint`, best first (smallest spread of the distance), each
// passing DonorOptions; never the joint itself.
BAN_API std::vector<std::size_t> rank_donors(const Motion& clip, std::size_t joint, const DonorOptions& options = {});

struct BAN_API RigidBodyOptions {
  DonorOptions donors;
  std::size_t cluster_size = 3;  // donors per gap (>= 3), the best ranked observed over the gap
  bool linear_fallback = true;   // samples without a donor estimate: linear fill (true) or left missing
};

struct BAN_API PatternOptions {
  DonorOptions donors;
  bool linear_fallback = true;  // as in RigidBodyOptions
};

class BAN_API RigidBodyFiller : public GapFiller {
 public:
  explicit RigidBodyFiller(const RigidBodyOptions& options = {});
  std::string name() const override { return "rigid-body"; }
  Motion fill(const Motion& damaged) const override;

 private:
  RigidBodyOptions options_;
};

class BAN_API PatternFiller : public GapFiller {
 public:
  explicit PatternFiller(const PatternOptions& options = {}) : options_(options) {}
  explicit PatternFiller(const DonorOptions& donors) : options_{donors, true} {}
  std::string name() const override { return "pattern"; }
  Motion fill(const Motion& damaged) const override;

 private:
  PatternOptions options_;
};

}  // namespace ban
