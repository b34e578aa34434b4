// The trainer's deterministic batches (lib/train/trainer.cpp): which windows a step takes (the
// ShardSampler), the damage mask each window gets and its augmentation (left/right mirroring, a
// random rotation about the root). Everything is a function of (seed, step, the window's slot
// in the global batch), so a resumed run draws what the uninterrupted run drew.
// Internal to libban_torch (not installed); BAN_API only so that tests/test_train_batch.cpp
// can call it.
#pragma once

#include "ban/export.hpp"

#include <ATen/core/Tensor.h>
#include <torch/arg.h>

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "ban/dataset.hpp"
#include "ban/masking.hpp"
#include "ban/skeleton.hpp"
#include "ban/train/distributed.hpp"

namespace ban::train_detail {

// splitmix64 of a combination: the trainer's seed derivation.
inline std::uint64_t mix(std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = a * 0x9E3779B97F4A7C15ULL + b + 0x632BE59BD9B4E019ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// Index permutation that swaps left/right joints (ban::mirror_joints).
BAN_API std::vector<int64_t> mirror_permutation(const Skeleton& s);

// A damage mask [T, J] kBool (true = kept) for a window with `frames` real frames (the padding
// after them is kept); a long gap hits `joint` (-1 = a random one).
BAN_API at::Tensor window_mask(const MaskProtocol& protocol, int64_t frames, int64_t T, int64_t J, double fps,
                               std::uint64_t seed, int64_t joint = -1);

// The training mix: half random joints (10-40 %), half one joint missing for 0.5-2 s (random
// joints when such a gap does not fit in `frames`).
BAN_API MaskProtocol training_protocol(std::uint64_t seed, int64_t frames, double fps);

// A uniformly random rotation (Shoemake's quaternion method) as a row-major 3x3 matrix.
BAN_API std::array<float, 9> random_rotation(std::uint64_t seed);

// [B, T, J] -> [B, T, 3 J]: each joint's value for its x, y and z.
BAN_API at::Tensor expand3(const at::Tensor& mask, int64_t J);

struct BAN_API BatchOptions {
  TORCH_ARG(std::uint64_t, seed) = 1;
  TORCH_ARG(double, fps) = 30.0;
  TORCH_ARG(bool, mirror) = true;               // TrainerOptions::mirror
  TORCH_ARG(double, rotate_probability) = 0.0;  // TrainerOptions::rotate_probability
  TORCH_ARG(double, extremity_share) = -1.0;    // TrainerOptions::extremity_share
  TORCH_ARG(double, limb_share) = 0.0;          // TrainerOptions::limb_share
};

// The seed of the window in global-batch slot `slot` at `step`.
BAN_API std::uint64_t window_seed(std::uint64_t seed, int64_t step, int64_t slot);

// What one window of a batch gets, from its window_seed.
struct BAN_API WindowDraw {
  at::Tensor mask;  // [T, J] kBool, true = kept
  bool mirrored = false;
  std::optional<std::array<float, 9>> rotation;  // applied before the mirroring
};
// A long gap hits one of `limbs` (ban::limb_chains) whole with probability options.limb_share.
BAN_API WindowDraw draw_window(const BatchOptions& options, std::uint64_t seed, int64_t frames, int64_t T, int64_t J,
                               const std::vector<std::size_t>& extremities,
                               const std::vector<std::vector<std::size_t>>& limbs = {});

struct BAN_API TrainBatch {
  at::Tensor x;           // [B, T, 3 J] kFloat32 normalised positions, augmented
  at::Tensor observed;    // [B, T, J] kBool: the truth's own observed mask (mirrored with x)
  at::Tensor keep;        // [B, T, J] kBool: the network's input mask, damage & observed
  at::Tensor input_mask;  // [B, T, 3 J] kFloat32: keep per coordinate
  // [B, T, 3 J] kFloat32: 0 where the loss scores (damaged entries the truth has); padding and
  // entries missing in the truth are neither input nor target, so they count as kept here.
  at::Tensor loss_mask;
};

// Step `step`'s batch: the sampler's windows of `windows`, damaged and augmented.
class BAN_API BatchSampler {
 public:
  // `windows`, `skeleton` and `normaliser` must outlive the sampler.
  BatchSampler(const MotionWindows& windows, const Skeleton& skeleton, const Normaliser& normaliser,
               ShardSampler sampler, BatchOptions options);
  TrainBatch batch(int64_t step) const;

 private:
  at::Tensor local(const at::Tensor& x) const;       // normalised -> local-frame positions
  at::Tensor normalised(const at::Tensor& p) const;  // and back ([n, T, 3 J])
  void rotate(at::Tensor& x, const std::vector<int64_t>& which, const std::vector<at::Tensor>& rotations) const;
  void mirror(at::Tensor& x, at::Tensor& observed, const std::vector<int64_t>& which) const;

  const MotionWindows& windows_;
  ShardSampler sampler_;
  BatchOptions options_;
  int64_t T_, J_;
  std::vector<std::size_t> extremities_;
  std::vector<std::vector<std::size_t>> limbs_;
  at::Tensor mirror_index_, mean_;
  float scale_;
};

}  // namespace ban::train_detail
