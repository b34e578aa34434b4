// ban::BanModel: the bi-directional attention network (paper section 3), torch-level.
//
//   x_cor, mask [B, T, D]  (D = 3 x joints, normalised; mask 1 = observed)
//     -> [optional: concat mask as D more channels]
//     -> encoder: BidirectionalAttentionLSTM(D or 2D -> 2H)   attention over the input frames
//     -> dropout
//     -> decoder: BidirectionalAttentionLSTM(2H -> 2H)         attention over the encoder states
//     -> dropout (the penultimate layer)
//     -> time-distributed Linear(2H -> D)                      = x_rec
//     -> composed = where(mask, x_cor, x_rec)                  (eq. 6)
//
// The model sees tensors only; normalisation, windows and files are elsewhere. See docs/model.md.
#pragma once

#include "ban/export.hpp"

#include <torch/arg.h>
#include <torch/nn/cloneable.h>
#include <torch/nn/module.h>
#include <torch/nn/modules/dropout.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/pimpl.h>
#include <torch/types.h>

#include <cstdint>
#include <ostream>

#include "ban/nn/attention_lstm.hpp"
#include "ban/nn/input_fill.hpp"
#include "ban/nn/pose_prior.hpp"

namespace ban {

struct BAN_API BanModelOptions {
  BanModelOptions(int64_t input_size, int64_t window)
      : input_size_(input_size), window_(window), attention_size_(window) {}

  // The paper's settings: 512 hidden units per direction, dropout 0.4, attention size = T, only
  // the attended input fed to the LSTM steps (literal reading of eq. 1-2), mask not an input.
  static BanModelOptions paper(int64_t input_size = 93, int64_t window = 64);
  // What trains in a few hours on 2 CPU cores (hidden 128 per direction; see docs/model.md).
  static BanModelOptions cpu(int64_t input_size = 93, int64_t window = 64);

  // Features per frame (3 x joints).
  TORCH_ARG(int64_t, input_size);
  // The training window T. The model runs on any length; the window only sets the default
  // attention size (the paper's W in R^{T x 2m}).
  TORCH_ARG(int64_t, window);
  // LSTM hidden units per direction (encoder and decoder).
  TORCH_ARG(int64_t, hidden_size) = 512;
  // Attention hidden size (rows of W, U; length of v). Defaults to the window.
  TORCH_ARG(int64_t, attention_size);
  // Dropout after the encoder (the LSTM layer) and after the decoder (the penultimate layer).
  TORCH_ARG(double, dropout) = 0.4;
  // Feed the mask as D extra input channels to the encoder.
  TORCH_ARG(bool, mask_as_input) = false;
  // Attended input only (paper, literal) or [attended; current] (input feeding).
  TORCH_ARG(nn::InputFeeding, input_feeding) = nn::InputFeeding::Attended;
  // What the network sees at missing entries: 0 (the paper, X_cor = X * M) or the linear
  // interpolation between the nearest observed frames (ban/nn/input_fill.hpp).
  TORCH_ARG(nn::InputFill, input_fill) = nn::InputFill::Zeros;
  // Reconstruct the missing entries as (filled input + network output) instead of the network
  // output alone: with the linear input fill, an untrained model already equals linear
  // interpolation, and training learns the correction (see docs/model.md). With pose_prior the
  // base is the prior's estimate instead.
  TORCH_ARG(bool, residual) = false;
  // Feed the Gaussian pose prior's per-frame estimate (ban/nn/pose_prior.hpp: observed entries
  // as they are, missing ones from the frame's observed joints) as input_size extra encoder
  // channels, after the input and the mask; with residual, the network's output is then a
  // correction to that estimate instead of to the filled input. The prior is a buffer of the
  // model (set_pose_prior), saved with its weights; unset it is N(0, I), which estimates every
  // missing entry as 0.
  TORCH_ARG(bool, pose_prior) = false;
  // Learned (BAN); Uniform / CurrentFrame pin the attention (tests, ablations).
  TORCH_ARG(nn::AttentionMode, attention) = nn::AttentionMode::Learned;
};

struct BAN_API ModelOutput {
  torch::Tensor composed;        // [B, T, D] M * x_cor + (1 - M) * x_rec, observed bits untouched
  torch::Tensor reconstruction;  // [B, T, D] x_rec (the raw decoder output)
  // Only when asked: [B, 2 directions, T frames, T attended], rows sum to 1.
  torch::Tensor encoder_attention;  // over input frames
  torch::Tensor decoder_attention;  // over encoder states
};

class BAN_API BanModelImpl : public torch::nn::Cloneable<BanModelImpl> {
 public:
  explicit BanModelImpl(const BanModelOptions& options);
  void reset() override;
  void pretty_print(std::ostream& stream) const override;

  // x_cor, mask: [B, T, input_size] float tensors; mask entries are 0 or 1 (1 = observed).
  // Returns the composed output. Throws ArgumentError on shape or dtype mismatch.
  torch::Tensor forward(const torch::Tensor& x_cor, const torch::Tensor& mask);
  // Everything: composed output, raw reconstruction, optionally the attention weights.
  ModelOutput forward_all(const torch::Tensor& x_cor, const torch::Tensor& mask, bool with_attention = false);
  // The autograd step-by-step path (tests, benchmarks); same function as forward_all.
  ModelOutput forward_reference(const torch::Tensor& x_cor, const torch::Tensor& mask, bool with_attention = false);

  // Switches the attention mode of encoder and decoder (tests, ablations).
  void set_attention_mode(nn::AttentionMode mode);
  // The pose prior (options.pose_prior only: ArgumentError otherwise, or when its size is not
  // input_size). Copied into the model's buffers pose_mean [D] and pose_cov [D, D] (kFloat64).
  void set_pose_prior(const nn::PosePrior& prior);
  nn::PosePrior pose_prior() const;

  BanModelOptions options;
  nn::BidirectionalAttentionLSTM encoder{nullptr};
  nn::BidirectionalAttentionLSTM decoder{nullptr};
  torch::nn::Dropout encoder_dropout{nullptr};
  torch::nn::Dropout decoder_dropout{nullptr};
  torch::nn::Linear output{nullptr};
  torch::Tensor pose_mean, pose_cov;  // options.pose_prior only

 private:
  ModelOutput run(const torch::Tensor& x_cor, const torch::Tensor& mask, bool with_attention, bool reference);
};
TORCH_MODULE(BanModel);

// The names before the three architectures (ban::Model meant this network): deprecated, kept
// for one release.
using Model [[deprecated("use BanModel")]] = BanModel;
using ModelImpl [[deprecated("use BanModelImpl")]] = BanModelImpl;
using ModelOptions [[deprecated("use BanModelOptions")]] = BanModelOptions;

}  // namespace ban
