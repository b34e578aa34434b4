// The learned baselines of the paper's comparison, after Kucherenko & Kjellström 2018 ("A neural
// network approach to missing marker reconstruction in human motion capture"), torch-level and
// behind the same tensor interface as ban::BanModel, so that one trainer, one loss, one checkpoint
// format and one recoverer serve all three (see ban/nn/network.hpp and docs/baselines.md).
//
//   MaskedLSTM   x_cor, mask [B, T, D]
//     -> [filled x_cor ; mask]                        (input fill as ban::BanModel, D mask channels)
//     -> torch::nn::LSTM, bidirectional, L layers     (fused; dropout between layers)
//     -> dropout -> time-distributed Linear(2H -> D)   = x_rec (+ filled input when residual)
//     -> composed = where(mask, x_cor, x_rec)
//
//   WindowFCNN   x_cor, mask [B, T, D]
//     -> windows of F frames (F = options.frames), hop F / 2, the last one ending at T; a
//        sequence shorter than F is padded at the end with missing frames
//     -> per window [filled x_cor ; joint mask] flattened (F x (D + D/3))
//     -> (Linear -> tanh -> dropout) per hidden layer -> Linear -> F x D
//     -> overlapping windows cross-faded with triangular weights  = x_rec (+ filled input)
//     -> composed = where(mask, x_cor, x_rec)
#pragma once

#include "ban/export.hpp"

#include <torch/arg.h>
#include <torch/nn/cloneable.h>
#include <torch/nn/module.h>
#include <torch/nn/modules/container/modulelist.h>
#include <torch/nn/modules/dropout.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/modules/rnn.h>
#include <torch/nn/pimpl.h>
#include <torch/types.h>

#include <cstdint>
#include <ostream>
#include <vector>

#include "ban/nn/input_fill.hpp"
#include "ban/nn/model.hpp"

namespace ban {

struct BAN_API MaskedLSTMOptions {
  explicit MaskedLSTMOptions(int64_t input_size) : input_size_(input_size) {}

  // Kucherenko & Kjellström's long-gap setting: 2 layers of 1024 units, keep probability 0.9.
  static MaskedLSTMOptions paper(int64_t input_size = 93);
  // 2 layers of 128 units per direction: trains in minutes on one CPU core, < 4 MB on disk.
  static MaskedLSTMOptions cpu(int64_t input_size = 93);

  // Features per frame (3 x joints).
  TORCH_ARG(int64_t, input_size);
  // LSTM hidden units per direction, every layer.
  TORCH_ARG(int64_t, hidden_size) = 128;
  TORCH_ARG(int64_t, num_layers) = 2;
  // Between LSTM layers and before the output layer.
  TORCH_ARG(double, dropout) = 0.1;
  // Feed the mask as D extra input channels.
  TORCH_ARG(bool, mask_as_input) = true;
  // What the network sees at missing entries (ban/nn/input_fill.hpp).
  TORCH_ARG(nn::InputFill, input_fill) = nn::InputFill::Linear;
  // Missing entries = filled input + network output (as ban::BanModel's residual option).
  TORCH_ARG(bool, residual) = true;
};

class BAN_API MaskedLSTMImpl : public torch::nn::Cloneable<MaskedLSTMImpl> {
 public:
  explicit MaskedLSTMImpl(const MaskedLSTMOptions& options);
  void reset() override;
  void pretty_print(std::ostream& stream) const override;

  // x_cor, mask: [B, T, input_size] float tensors (mask non-zero = observed); any T >= 1.
  // Returns the composed output. ArgumentError on shape or dtype mismatch.
  torch::Tensor forward(const torch::Tensor& x_cor, const torch::Tensor& mask);
  // Composed output and raw reconstruction (no attention: those fields stay undefined).
  ModelOutput forward_all(const torch::Tensor& x_cor, const torch::Tensor& mask);

  MaskedLSTMOptions options;
  torch::nn::LSTM lstm{nullptr};
  torch::nn::Dropout dropout{nullptr};
  torch::nn::Linear output{nullptr};
};
TORCH_MODULE(MaskedLSTM);

struct BAN_API WindowFCNNOptions {
  explicit WindowFCNNOptions(int64_t input_size) : input_size_(input_size) {}

  // 64-frame windows, 2 hidden layers of 512 units (the authors' long-gap widths), dropout 0.1.
  static WindowFCNNOptions paper(int64_t input_size = 93);
  // 64-frame windows, 2 hidden layers of 128 units: < 8 MB on disk (see docs/baselines.md).
  static WindowFCNNOptions cpu(int64_t input_size = 93);

  // Features per frame (3 x joints).
  TORCH_ARG(int64_t, input_size);
  // Frames per network window F.
  TORCH_ARG(int64_t, frames) = 64;
  // Widths of the hidden layers (at least one).
  TORCH_ARG(std::vector<int64_t>, hidden_sizes) = std::vector<int64_t>{128, 128};
  // After every hidden layer.
  TORCH_ARG(double, dropout) = 0.1;
  // Feed the mask as input_size / 3 extra channels per frame (one per joint: the three
  // coordinates of a joint are observed or missing together in libban's masks).
  TORCH_ARG(bool, mask_as_input) = true;
  TORCH_ARG(nn::InputFill, input_fill) = nn::InputFill::Linear;
  TORCH_ARG(bool, residual) = true;
};

class BAN_API WindowFCNNImpl : public torch::nn::Cloneable<WindowFCNNImpl> {
 public:
  explicit WindowFCNNImpl(const WindowFCNNOptions& options);
  void reset() override;
  void pretty_print(std::ostream& stream) const override;

  // x_cor, mask: [B, T, input_size]; any T >= 1 (windows as in the header comment).
  torch::Tensor forward(const torch::Tensor& x_cor, const torch::Tensor& mask);
  ModelOutput forward_all(const torch::Tensor& x_cor, const torch::Tensor& mask);

  // Start frames of the network windows over a sequence of `frames` frames (T <= F: {0}).
  std::vector<int64_t> window_starts(int64_t frames) const;

  WindowFCNNOptions options;
  torch::nn::ModuleList hidden{nullptr};  // Linear layers
  torch::nn::Linear output{nullptr};
};
TORCH_MODULE(WindowFCNN);

}  // namespace ban
