// Training BAN (or a learned baseline, TrainerOptions::architecture) on a mocap manifest: Adam, windows in batches,
// damage masks drawn on the fly from a mix of the paper's protocols, validation RMSE on the val split with fixed seeded
// masks, best-model keeping, JSONL log, progress line, and crash-safe resumable checkpoints.
//
// Files: `out` is the best model so far (by mean validation RMSE; inference-ready, no optimizer
// state); `out + ".train"` is the latest resumable checkpoint (weights + Adam state + progress),
// written atomically every `checkpoint_seconds`, at the end and on SIGINT/SIGTERM.
//
// Reproducibility: batch order, masks and dropout are all functions of (seed, step), so a run
// resumed at step s computes what the uninterrupted run would have computed from step s (with
// several ranks also of data_shards and the global batch; dropout masks are drawn per rank).
#pragma once

#include "ban/export.hpp"

#include <torch/arg.h>

#include "ban/nn/kinds.hpp"
#include "ban/train/distributed.hpp"

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace ban {

// The network sizes a run starts from, per architecture: `Cpu` (BAN: hidden 128, the shipped
// models), `Paper` (the paper's sizes) or `Tiny` (tests); named "cpu", "paper", "tiny".
enum class Preset {
  Cpu,
  Paper,
  Tiny,
  // The old lowercase spellings: deprecated, kept for one release.
  cpu [[deprecated("use Cpu")]] = Cpu,
  paper [[deprecated("use Paper")]] = Paper,
  tiny [[deprecated("use Tiny")]] = Tiny,
};
BAN_API const char* to_string(Preset preset) noexcept;  // "cpu" | "paper" | "tiny"
BAN_API Preset parse_preset(const std::string& text);   // ArgumentError for anything else

struct BAN_API TrainerOptions {
  TORCH_ARG(std::string, data_dir);                           // folder with manifest.tsv (or holding cmu/manifest.tsv)
  TORCH_ARG(std::vector<std::string>, manifests) = {};        // instead of manifest.tsv: DatasetOptions::manifests
  TORCH_ARG(std::string, out);                                // model file (best by validation)
  TORCH_ARG(Architecture, architecture) = Architecture::Ban;  // BAN or a learned baseline
  TORCH_ARG(Preset, preset) = Preset::Cpu;
  TORCH_ARG(int64_t, max_steps) = 0;   // 0 = no step limit
  TORCH_ARG(double, max_minutes) = 0;  // 0 = no time limit (this invocation's wall time)
  TORCH_ARG(std::string, log_path);    // JSONL log; empty = none
  TORCH_ARG(bool, resume) = false;     // continue from out + ".train"
  // Fine-tuning: start from this model file's weights, architecture, options and normaliser
  // (a fresh optimizer, step 0, fresh best-model tracking); preset, hidden size and dropout
  // are then the model's. Empty = a fresh model. Ignored on resume (the state file has it).
  TORCH_ARG(std::string, init);
  TORCH_ARG(uint64_t, seed) = 1;
  TORCH_ARG(int64_t, batch_size) = 32;
  TORCH_ARG(double, learning_rate) = 1e-3;
  TORCH_ARG(double, fps) = 30.0;     // model frame rate
  TORCH_ARG(int64_t, window) = 128;  // T frames (4.3 s at 30 fps: room for 2 s gaps)
  TORCH_ARG(int64_t, stride) = 16;
  TORCH_ARG(int64_t, hidden_size) = 0;  // 0 = the preset's (fcnn: every hidden layer)
  TORCH_ARG(double, dropout) = -1;      // < 0 = the preset's (BAN: the paper's 0.4)
  TORCH_ARG(int64_t, frames) = 0;       // fcnn: frames per network window; 0 = the preset's
  TORCH_ARG(nn::InputFeeding, input_feeding) = nn::InputFeeding::AttendedAndCurrent;  // attended: the paper
  TORCH_ARG(bool, mask_as_input) = true;
  TORCH_ARG(nn::InputFill, input_fill) = nn::InputFill::Linear;  // zeros: the paper
  TORCH_ARG(bool, residual) = true;                              // missing entries = filled input + network output
  // BAN: feed the Gaussian pose prior's per-frame estimate as extra input channels
  // (BanModelOptions::pose_prior), the prior fitted on the training frames; with residual, the
  // output is a correction to the prior's estimate. With --init from a model without one, the
  // model is widened: the new channels' weights and the output layer start at 0, so training
  // starts from the prior's estimate and the init model's features.
  TORCH_ARG(bool, pose_prior) = false;
  TORCH_ARG(bool, mirror) = true;  // left/right mirrored copies as augmentation
  // Probability that a training window is turned by one random rotation (uniform on SO(3), so
  // upside-down and lying poses too) about the root, in the local frame; 0 = off.
  TORCH_ARG(double, rotate_probability) = 0.0;
  // Share of the one-joint long gaps that hit an extremity joint (knee, ankle, elbow, wrist:
  // the ends of femur, tibia, humerus, radius); the rest pick any joint. < 0 = uniform (as before).
  TORCH_ARG(double, extremity_share) = -1.0;
  // Share of the one-joint long gaps that take a whole limb segment instead (ban::limb_chains: the
  // joint and every joint below it, over the same frames: an occluded forearm and hand, shin and
  // foot). 0 = one joint (as before).
  TORCH_ARG(double, limb_share) = 0.0;
  TORCH_ARG(double, bone_weight) = 0.05;  // eq. 9; reconstruction weight is 1 - bone_weight
  TORCH_ARG(int64_t, val_every) = 250;    // steps between validations
  TORCH_ARG(int64_t, log_every) = 10;
  TORCH_ARG(double, checkpoint_seconds) = 120;
  TORCH_ARG(std::vector<std::string>, val_protocols) = std::vector<std::string>{
      "long-gap:0.5", "long-gap:1", "long-gap:1.5", "long-gap:2", "random:0.4"};
  TORCH_ARG(uint64_t, val_seed) = 20260101;
  TORCH_ARG(std::size_t, max_clips) = 0;  // 0 = all (tests use a few)
  TORCH_ARG(bool, progress) = true;       // progress line on a terminal
  // Data-parallel training (ban/train/distributed.hpp, docs/distributed.md): batch_size is per
  // rank, so a step takes world size x batch_size windows; rank 0 alone validates and writes
  // the model, the state file and the log.
  TORCH_ARG(DistributedOptions, distributed) = {};
  // Shards the training clips are dealt to (a multiple of the world size); 0 = the world size.
  // Batches depend on (seed, step, data_shards, global batch), not on the world size.
  TORCH_ARG(int64_t, data_shards) = 0;
};

struct BAN_API TrainResult {
  int64_t step = 0;       // steps done in total (including resumed ones)
  double seconds = 0;     // training wall time in total
  double best_score = 0;  // best mean validation RMSE (cm)
  int64_t best_step = -1;
  std::map<std::string, double> last_validation;  // protocol -> RMSE (cm)
  double last_loss = 0;                           // mean training loss of this invocation's last 10 steps
  double first_loss = 0;                          // ... and of its first 10 steps
  bool interrupted = false;                       // stopped by SIGINT/SIGTERM
  int64_t rank = 0, world_size = 1;               // data-parallel: rank 0 alone validates and writes
};

// Throws ban::Error on bad options or data; returns after max_steps / max_minutes / a signal.
BAN_API TrainResult train(const TrainerOptions& options);

}  // namespace ban
