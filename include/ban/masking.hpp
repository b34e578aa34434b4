// Seeded, reproducible masks [F, J] (1 = observed) for the paper's damage protocols
// (section 4.1) and the long-gap experiment (4.3). Randomness comes from std::mt19937_64 seeded
// with the explicit seed and libban's own uniform mapping, never from torch's global RNG, so a
// (protocol, clip size, seed) triple gives the same mask on every platform. See
// docs/preprocessing.md. Torch-free (libban core); ban/masking_tensor.hpp has the tensor view.
#pragma once

#include "ban/export.hpp"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "ban/motion.hpp"
#include "ban/util/arg.hpp"

namespace ban {

// A [frames, joints] mask, row-major: keep[f * joints + j] is 1 where the sample is kept
// (observed) and 0 where it is removed.
struct BAN_API Mask {
  std::size_t frames = 0;
  std::size_t joints = 0;
  std::vector<std::uint8_t> keep;

  bool kept(std::size_t frame, std::size_t joint) const { return keep[frame * joints + joint] != 0; }
  // Samples removed (0 entries).
  std::size_t removed() const;
};

// (1) Random joints: round(ratio × J) distinct joints (at least one when ratio > 0) each lose
// gaps of gap_seconds × fps frames (60 frames at 120 fps). A joint's total missing length is
// drawn from a triangular distribution on [one gap, max_fraction × F] with its mode at
// mode_fraction × F (clamped into that range), rounded to a whole number of gaps, and those
// gaps are placed uniformly at random without overlapping (they may touch, forming a longer
// run). A clip shorter than one gap / max_fraction loses a single gap of floor(max_fraction × F)
// frames (at least 1) per chosen joint.
struct BAN_API RandomJointMaskOptions {
  BAN_ARG(double, ratio) = 0.4;
  BAN_ARG(double, fps) = 120.0;
  BAN_ARG(double, gap_seconds) = 0.5;
  BAN_ARG(double, mode_fraction) = 0.4;
  BAN_ARG(double, max_fraction) = 0.8;
};
BAN_API Mask random_joint_mask(int64_t frames, int64_t joints, const RandomJointMaskOptions& options, uint64_t seed);

// (2) Long gap: one joint (`joint`, or a uniformly random one when joint < 0) missing for
// round(seconds × fps) contiguous frames starting at a uniformly random frame. Throws DataError
// when the clip is not longer than the gap.
struct BAN_API LongGapMaskOptions {
  BAN_ARG(double, seconds) = 1.0;
  BAN_ARG(double, fps) = 120.0;
  BAN_ARG(int64_t, joint) = -1;
};
BAN_API Mask long_gap_mask(int64_t frames, int64_t joints, const LongGapMaskOptions& options, uint64_t seed);

// (3) The clip's own missing cells: motion.observed as a mask.
BAN_API Mask mask_from_motion(const Motion& motion);

// A protocol by name, for the CLI and evaluation:
//   "random"            random joints, ratio 0.4      "random:0.2"        ratio 0.2
//   "long-gap"          long gap of 1.0 s, random joint
//   "long-gap:1.5"      1.5 s                          "long-gap:1.5:lhumerus"  that joint
//   "observed"          the clip's own missing cells (nothing added)
//   "extremity:1.5"     a long gap of 1.5 s on one extremity joint (knee, ankle, elbow or wrist,
//                       chosen by the seed among extremity_joints()), where errors are largest
//   "long-random:0.4"   random joints as above, but each chosen joint loses 1 s stretches adding
//                       up to a large share of the clip (mode 70 %, at most 95 %)
//   "limb:1"            a limb segment (one of limb_chains(), chosen by the seed: a forearm and
//                       hand, a shin and foot, the neck and head) missing for 1 s, every joint of
//                       it over the same frames, as one occluded body part looks (a clip without a
//                       hierarchy, such as CSV, gets the CMU one under the CMU joint names)
// Gap lengths follow the clip's fps.
struct BAN_API MaskProtocol {
  enum class Kind { RandomJoints, LongGap, Observed, Extremity, LongRandom, Limb };
  Kind kind = Kind::RandomJoints;
  double ratio = 0.4;    // RandomJoints, LongRandom
  double seconds = 1.0;  // LongGap, Extremity, Limb
  std::string joint;     // LongGap: empty = random joint
};

// Throws ArgumentError naming the text when it is not one of the forms above (ratio in (0, 1],
// seconds > 0).
BAN_API MaskProtocol parse_mask_protocol(std::string_view text);
// The canonical text form, which parse_mask_protocol reads back.
BAN_API std::string to_string(const MaskProtocol& protocol);

// The extremity joints of a skeleton (knees, ankles, elbows, wrists), in skeleton order, under
// the CMU ASF names (the joint at a bone's end: lfemur = knee, ltibia = ankle, lhumerus = elbow,
// lradius = wrist) or the BVH names (a joint at its bone's start: LeftLeg = knee, LeftFoot =
// ankle, LeftForeArm = elbow, LeftHand = wrist; any "prefix:" such as mixamorig: ignored), the
// Bandai Namco names (LowerLeg_L, Foot_L, LowerArm_L, Hand_L, ...) or SMPL's (left_knee, ...).
BAN_API std::vector<std::size_t> extremity_joints(const Skeleton& skeleton);

// The limb segments of a skeleton: every non-root joint taken with all the joints below it, where
// that makes 2 to max_joints joints (CMU's 31: each leg from the hip, knee, ankle or foot down, each
// arm from the elbow, wrist or hand down, the neck and head; 18 in all), ordered by their first
// joint, each listed from it down in skeleton order. Empty for a skeleton without bones.
BAN_API std::vector<std::vector<std::size_t>> limb_chains(const Skeleton& skeleton, std::size_t max_joints = 6);

// One limb chain missing for round(seconds x fps) contiguous frames from a uniformly random frame
// (the long_gap_mask of its first joint, copied to the others). DataError when the clip is not
// longer than the gap; ArgumentError for an empty chain or a joint outside [0, joints).
BAN_API Mask limb_gap_mask(int64_t frames, int64_t joints, const std::vector<std::size_t>& chain, double seconds,
                           double fps, uint64_t seed);

// The protocol's mask for `motion` (its skeleton, frame count and fps) AND the motion's own
// observed mask, so already-missing cells stay missing. SkeletonError for an unknown joint name.
BAN_API Mask make_mask(const MaskProtocol& protocol, const Motion& motion, uint64_t seed);

// A copy of `motion` in which cells where mask is false are missing (NaN, observed = 0).
// mask must be [F, J] (ArgumentError otherwise).
BAN_API Motion apply_mask(const Motion& motion, const Mask& mask);

}  // namespace ban
