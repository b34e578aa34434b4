// Low-rank matrix completion (LRMC) baseline: the clip as a matrix, completed by singular value
// thresholding (SVT, Cai, Candes & Shen 2010), as Lai et al. 2011 ("Motion capture data
// completion and denoising by singular value thresholding") do for mocap, with the
// trajectory-segment arrangement of Tan et al. 2013 by default. Torch-free; see
// docs/baselines.md for the choices made.
#pragma once

#include "ban/export.hpp"

#include <cstddef>
#include <string>

#include "ban/fill/gap_filler.hpp"

namespace ban {

struct BAN_API LrmcOptions {
  enum class Representation {
    // Frame matrix: one row per frame, one column per joint coordinate (F x 3J), as Lai et al.
    Frame,
    // Trajectory-segment matrix: the clip cut into segments of `segment_frames` frames, one
    // column per segment holding every coordinate's trajectory over it (3J*W x ceil(F/W));
    // entries past the last frame are missing. Tan et al.'s trajectory-based arrangement.
    Trajectory,
  };
  Representation representation = Representation::Trajectory;
  std::size_t segment_frames = 2;  // W (Trajectory only), >= 1
  // Subtract each coordinate's observed mean before completing (and add it back). Off by
  // default: the means of partly observed coordinates are biased by where the gaps fall, and
  // that bias is a weak extra rank-1 component the completion cannot pin down.
  bool centre = false;
  enum class Solver {
    // Cai, Candes & Shen's SVT iteration (the algorithm Lai et al. use): min tau ||X||_* +
    // 1/2 ||X||_F^2 subject to agreeing with the observed entries. Slow to converge tightly.
    Svt,
    // Accelerated proximal gradient with continuation (Toh & Yun 2010): min mu ||X||_* +
    // 1/2 ||P_obs(X - M)||_F^2 with mu shrinking to mu_min_ratio * ||P_obs(M)||_2; the same
    // thresholding step, far fewer iterations.
    Apg,
  };
  Solver solver = Solver::Apg;
  // Svt: threshold tau = tau_factor * sqrt(rows * cols) * RMS of the observed (centred) entries;
  // Cai et al. use tau = 5 n for entries of unit size.
  double tau_factor = 5.0;
  // Svt: step delta = step_factor / (fraction of entries observed); Cai et al. use 1.2.
  double step_factor = 1.2;
  // Apg: final mu relative to the observed matrix's spectral norm, and mu's decay per iteration.
  double mu_min_ratio = 1e-8;
  double mu_decay = 0.7;
  std::size_t max_iterations = 500;
  // Svt: stop when ||P_obs(X - M)||_F / ||P_obs(M)||_F < tolerance (Cai et al.'s criterion).
  // Apg: stop at mu_min when an iteration changes X by less than tolerance (relative).
  double tolerance = 1e-4;
};

class BAN_API LrmcFiller : public GapFiller {
 public:
  // Throws ArgumentError for segment_frames == 0, a non-positive tau_factor, step_factor,
  // max_iterations or tolerance, mu_min_ratio outside (0, 1] or mu_decay outside (0, 1).
  explicit LrmcFiller(LrmcOptions options = {});
  std::string name() const override { return "lrmc"; }
  // Entries whose matrix row or column has no observed value (a joint never observed, a
  // segment with nothing observed) are not determined by the completion: they take
  // LinearFiller's value.
  Motion fill(const Motion& damaged) const override;

  const LrmcOptions& options() const noexcept { return options_; }

 private:
  LrmcOptions options_;
};

}  // namespace ban
