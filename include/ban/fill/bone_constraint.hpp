// Soft skeleton constraint after a fill (after Tits, Tilmanne & Dutoit 2018): each filled sample
// is pulled so its bones have the lengths the clip itself shows where both ends are observed.
// A bone whose length the clip never shows is left alone; observed samples never move.
// Torch-free.
#pragma once

#include "ban/export.hpp"

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "ban/fill/gap_filler.hpp"

namespace ban {

struct BAN_API BoneConstraintOptions {
  // Gauss-Seidel sweeps over the bones of each frame that has a filled sample.
  std::size_t iterations = 10;
  // A bone's target length is the median over the frames where both ends are observed; a bone
  // observed in fewer frames than this is not constrained.
  std::size_t min_frames = 10;
  // A pair whose observed length varies (standard deviation) by more than this share of its
  // median is not a rigid bone (a BVH root's ground projection, joints with their own
  // translation channels) and is not constrained. CMU ASF bones vary by 0.
  double max_relative_spread = 0.05;
  // Each sweep moves a filled end this share of the way to the target length (1 = all the way).
  double stiffness = 1.0;
  // Per-gap rule, for pairs that are only nearly rigid (a marker set's steadiest pairs vary by
  // millimetres): a filled end moves only where its expected error (constrain_bone_lengths'
  // `expected`, clip units) exceeds this many times the pair's own spread (the standard deviation
  // of its observed length). 0 = every filled end moves (the joint default: ASF bones vary by 0).
  double min_error_over_spread = 0.0;
};

class BAN_API BoneConstraintFiller : public GapFiller {
 public:
  // ArgumentError for a null filler or a stiffness outside (0, 1].
  explicit BoneConstraintFiller(std::shared_ptr<const GapFiller> inner, BoneConstraintOptions options = {});
  std::string name() const override { return inner_->name(); }
  Motion fill(const Motion& damaged) const override;

 private:
  std::shared_ptr<const GapFiller> inner_;
  BoneConstraintOptions options_;
};

// The constraint alone: `filled` is `damaged` after some fill (same shape); moves the samples
// missing in `damaged`. `expected` (frames x joints, clip units; may be null) is each filled
// sample's expected error, for options.min_error_over_spread (a sample without one, NaN, does not
// move under that rule). Returns the number of (frame, bone) corrections made.
BAN_API std::size_t constrain_bone_lengths(const Motion& damaged, Motion& filled,
                                           const BoneConstraintOptions& options = {},
                                           const std::vector<double>* expected = nullptr);

}  // namespace ban
