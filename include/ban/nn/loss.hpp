// BAN's training losses (paper section 3.4, eq. 7-9).
//
// Reconstruction (eq. 7) compares the composed output M * X_cor + (1 - M) * X_rec with the truth.
// Observed entries of the composed output are the truth itself, so only missing entries
// contribute; by default the squared error is averaged over the missing entries (so the loss
// does not shrink as the missing rate falls, and matches the evaluation's RMSE over n_p missing
// entries). `Normalisation::AllEntries` averages over every entry instead.
//
// Bone length (eq. 8) compares, per frame and bone, the length of the recovered bone with the
// true one, on un-normalised positions [B, T, J, 3]; squared differences averaged over B, T and
// bones. Normalised network outputs are mapped back with a caller-provided function.
#pragma once

#include "ban/export.hpp"

#include <torch/arg.h>
#include <torch/types.h>

#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

namespace ban::nn {

enum class Normalisation {
  MissingEntries,
  AllEntries,
  // The old lowercase spellings: deprecated, kept for one release.
  missing_entries [[deprecated("use MissingEntries")]] = MissingEntries,
  all_entries [[deprecated("use AllEntries")]] = AllEntries,
};
// The American spelling: deprecated, kept for one release.
using Normalization [[deprecated("use Normalisation")]] = Normalisation;

struct BAN_API LossOptions {
  // lambda_rec and lambda_bone of eq. 9 (10-fold cross-validated in the paper).
  TORCH_ARG(double, reconstruction_weight) = 0.95;
  TORCH_ARG(double, bone_weight) = 0.05;
  TORCH_ARG(Normalisation, normalisation) = Normalisation::MissingEntries;

 public:  // (TORCH_ARG leaves the section private)
  // The American spelling: deprecated, kept for one release.
  [[deprecated("use normalisation")]] LossOptions& normalization(Normalisation value) { return normalisation(value); }
  [[deprecated("use normalisation")]] const Normalisation& normalization() const noexcept { return normalisation(); }
  // Added under the square root of bone lengths so that zero-length bones have a gradient.
  TORCH_ARG(double, length_epsilon) = 1e-12;
};

// Bones as (parent, child) joint indices into the J axis.
using BoneList = std::vector<std::pair<int64_t, int64_t>>;

// Maps normalised model-space frames [B, T, D] to positions [B, T, J, 3] (differentiable).
using Unnormalise = std::function<torch::Tensor(const torch::Tensor&)>;
using Unnormalize [[deprecated("use Unnormalise")]] = Unnormalise;  // the American spelling, for one release

struct BAN_API LossTerms {
  torch::Tensor total;           // weighted sum (eq. 9)
  torch::Tensor reconstruction;  // eq. 7
  torch::Tensor bone;            // eq. 8 (0 when bone_weight is 0 or there are no bones)
};

// Eq. 7. composed, target, mask: same shape; mask non-zero = observed. With MissingEntries and
// no missing entry at all the loss is 0 (there is nothing to recover).
BAN_API torch::Tensor reconstruction_loss(const torch::Tensor& composed, const torch::Tensor& target,
                                          const torch::Tensor& mask,
                                          Normalisation normalisation = Normalisation::MissingEntries);

// Per-frame bone lengths: positions [..., J, 3] -> [..., bones].
BAN_API torch::Tensor bone_lengths(const torch::Tensor& positions, const BoneList& bones, double epsilon = 1e-12);

// Eq. 8 on positions [B, T, J, 3] (both un-normalised, same units).
BAN_API torch::Tensor bone_length_loss(const torch::Tensor& recovered, const torch::Tensor& truth,
                                       const BoneList& bones, double epsilon = 1e-12);

// Eq. 9. composed/target/mask are model-space [B, T, D]; `unnormalise` maps them to positions
// for the bone term (may be empty when bone_weight is 0). Throws ArgumentError on mismatch.
BAN_API LossTerms joint_loss(const torch::Tensor& composed, const torch::Tensor& target, const torch::Tensor& mask,
                             const BoneList& bones, const Unnormalise& unnormalise, const LossOptions& options = {});

}  // namespace ban::nn
