// PCA gap filling after Gloersen & Federolf 2016 ("Predicting missing marker trajectories in
// human motion data using marker intercorrelations", PLoS ONE 11(3): e0152616): the clip's own
// poses give a PCA model of how the joints move together, and a damaged frame's missing joints
// are read from the model fitted to the joints it does have. Torch-free; see docs/baselines.md.
#pragma once

#include "ban/export.hpp"

#include <cstddef>
#include <string>

#include "ban/fill/gap_filler.hpp"

namespace ban {

struct BAN_API PcaFillerOptions {
  // Components kept: the fewest whose eigenvalues reach this fraction of the total variance
  // (the paper keeps 99 %), unless `components` > 0 fixes the count.
  double variance_kept = 0.99;
  std::size_t components = 0;
  // Per missing joint, weight every joint's coordinates by exp(-d^2 / (2 (weight_scale * dbar)^2)),
  // d its mean distance to the missing joint, dbar the mean of those distances (the paper's
  // distance-weighted reconstruction, R2). false = one unweighted model for all joints (R1).
  bool distance_weighting = true;
  double weight_scale = 1.0;
  // The model comes from the frames in which every joint is observed when there are at least
  // this many (0 = as many as the joints modelled, at least 10); otherwise from all frames, alternating
  // model and reconstruction (iterative PCA, started from linear interpolation) until the
  // filled values change by less than `tolerance` (relative to their spread) or max_iterations.
  std::size_t min_complete_frames = 0;
  std::size_t max_iterations = 20;
  double tolerance = 1e-4;
};

class BAN_API PcaFiller : public GapFiller {
 public:
  // Throws ArgumentError for variance_kept outside (0, 1], a non-positive weight_scale or
  // tolerance, or max_iterations == 0.
  explicit PcaFiller(PcaFillerOptions options = {});
  std::string name() const override { return "pca"; }
  // A joint never observed in the clip is not determined by the model: it takes
  // LinearFiller's value (its nearest observed ancestor).
  Motion fill(const Motion& damaged) const override;

  const PcaFillerOptions& options() const noexcept { return options_; }

 private:
  PcaFillerOptions options_;
};

}  // namespace ban
