// A per-frame spatial estimate for the network's input: the Gaussian pose prior. Frames (in the
// model's normalised local frame, 3 x joints coordinates) are modelled as N(mean, cov), fitted on
// complete training frames; a damaged frame's missing coordinates are estimated by the
// conditional mean given its observed ones,
//   x_m = mean_m + cov_mo (cov_oo + ridge I)^-1 (x_o - mean_o),
// the other joints of the same frame pinning the missing ones (a hip and an ankle place the knee)
// where the linear fill only has time. BanModel feeds it as extra input channels
// (BanModelOptions::pose_prior); see docs/model.md.
#pragma once

#include "ban/export.hpp"

#include <torch/types.h>

#include <vector>

namespace ban::nn {

// The ridge added to cov_oo, relative to the mean of cov's diagonal: the conditional then never
// trusts a near-exact linear relation among the observed coordinates more than the data do.
inline constexpr double kPosePriorRidge = 1e-3;

struct BAN_API PosePrior {
  torch::Tensor mean;  // [D] kFloat64
  torch::Tensor cov;   // [D, D] kFloat64, symmetric positive semi-definite
};

// The mean and covariance (divided by N - 1) of frames [N, D] (N >= 2, finite; ArgumentError
// otherwise), in double precision.
BAN_API PosePrior fit_pose_prior(const torch::Tensor& frames);

// Joints (coordinates in threes) whose spread, sqrt of the trace of their 3 x 3 block, exceeds
// `factor` times the median joint's are decoupled: their covariance with every other joint is set
// to 0, so they neither inform nor are informed by the rest (each is estimated from its own
// coordinates, or by its mean). For a joint that does not move with the body, such as Bandai
// Namco's joint_Root, a floor point that can stay metres behind a walking figure (spread 12x the
// median; CMU's largest, the fingers, is 1.5x). Returns the decoupled joints. ArgumentError when
// D is not a multiple of 3 or factor <= 0.
BAN_API std::vector<int64_t> decouple_unbounded_joints(PosePrior& prior, double factor = 5.0);

// Whether cov + ridge I has a Cholesky factor (what pose_prior_fill needs of any observed subset).
BAN_API bool pose_prior_positive_definite(const PosePrior& prior);

// x, mask: [..., D] (mask non-zero = observed). Returns x's dtype and shape: x where observed,
// the conditional mean where missing (the prior's mean in a frame with nothing observed). Frames
// that share an observed pattern share one Cholesky factorisation. ArgumentError when the shapes
// disagree with the prior's D or the covariance is not positive semi-definite. Computed without
// autograd history.
// With `fallback` (x's shape), the missing coordinates of joints the prior holds independent of
// every other (zero covariance with the rest: decouple_unbounded_joints' joints, a joint that
// never moves) take fallback's values instead (BanModel passes its filled input): the prior
// knows nothing about them beyond their mean. D must then be a multiple of 3.
BAN_API torch::Tensor pose_prior_fill(const torch::Tensor& x, const torch::Tensor& mask, const PosePrior& prior,
                                      const torch::Tensor& fallback = {});

}  // namespace ban::nn
