// Recovery scores over the missing entries, in the units of the positions given (pass real
// units, i.e. after Preprocessor::inverse). Definitions (docs/preprocessing.md):
//   scored entry: a (frame, joint) that the ground truth observes and the damage mask removed
//     (truth_observed && !mask).
//   rmse (paper eq. 10): sqrt(Σ over scored entries and their 3 coordinates of squared error /
//     (3 × scored entries)) — n_p counts coordinates, as the paper's entries of the 3×J pose.
//   mean_position_error: mean Euclidean distance |truth − recovered| over scored entries.
//   bone_length_error (eq. 11): over frames with at least one scored entry, the mean of
//     |Σ_b l_b(truth) − Σ_b l_b(recovered)|, the sums over bones whose two joints the truth
//     observes (all bones on complete data).
//   bone_error (per-bone variant): mean |l_b(truth) − l_b(recovered)| over (frame, bone) pairs
//     with both joints observed in the truth and at least one of them scored.
// Positions are frames × J × 3 values (row-major), masks frames × J flags (1 = true).
// Torch-free (libban core); ban/metrics_tensor.hpp takes tensors of any leading shape.
#pragma once

#include "ban/export.hpp"

#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "ban/motion.hpp"
#include "ban/skeleton.hpp"

namespace ban {

struct BAN_API Scores {
  static constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  double rmse = kNone;
  double mean_position_error = kNone;
  double bone_length_error = kNone;
  double bone_error = kNone;
  int64_t entries = 0;  // scored (frame, joint) entries; the RMSE divides by 3 × entries
  int64_t frames = 0;   // frames with at least one scored entry (bone_length_error's count;
                        // a skeleton without bones leaves both bone errors NaN)
  int64_t bones = 0;    // (frame, bone) pairs in bone_error
};

// Adds up clips and reports totals, per label (e.g. activity) and per joint. Sums are kept, so
// totals weight every scored entry equally (not every clip).
class BAN_API MetricsAccumulator {
 public:
  MetricsAccumulator() = default;
  explicit MetricsAccumulator(Skeleton skeleton);

  // `frames` frames: truth/recovered frames × J × 3 values; kept frames × J flags, 1 = kept in
  // the damaged input; truth_observed frames × J flags (nullptr = all observed). Throws
  // ArgumentError when the accumulator has no skeleton and DataError when `recovered` is not
  // finite where the truth is observed, or `truth` not finite where it is observed.
  void add(std::size_t frames, const double* truth, const double* recovered, const std::uint8_t* kept,
           const std::uint8_t* truth_observed, const std::string& label = {});
  // Motions: see score(const Motion&, const Motion&, const Motion&) below.
  void add(const Motion& truth, const Motion& recovered, const Motion& damaged, const std::string& label = {});

  Scores total() const;
  std::map<std::string, Scores> by_label() const;
  // Entry j: rmse / mean_position_error / entries of joint j; bone_error / bones of the bone that
  // ends at joint j (none for a root); bone_length_error / frames are not per joint (NaN / 0).
  std::vector<Scores> by_joint() const;

  const Skeleton& skeleton() const noexcept { return skeleton_; }

 private:
  struct Sums {
    double squared = 0, distance = 0, bone_sum_error = 0, bone_error = 0;
    int64_t entries = 0, frames = 0, bone_frames = 0, bones = 0;  // bone_frames: frames when bones exist
    void add(const Sums& o);
    Scores scores() const;
  };
  Skeleton skeleton_;
  Sums total_;
  std::map<std::string, Sums> labels_;
  std::vector<Sums> joints_;  // per joint; bone fields for the bone ending at the joint
};

// Motions: truth and recovered must share skeleton (joint names, in order) and frame count;
// truth_observed = truth.observed; `damaged` gives the mask (its observed cells). SkeletonError /
// DataError when they disagree.
BAN_API Scores score(const Motion& truth, const Motion& recovered, const Motion& damaged);

}  // namespace ban
