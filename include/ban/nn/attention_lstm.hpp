// Attention-LSTM building blocks of BAN (paper sections 3.2-3.3), in the spirit of PyTorch's
// benchmarks/fastrnns/custom_lstms.py: a cell, a layer, a reverse layer and a bidirectional
// layer as separate small pieces.
//
// One direction of BAN's encoder (eq. 1-2) or decoder (eq. 4) is an LSTM whose input at step t
// is an attention-weighted sum over a whole "memory" sequence m_1..m_T (the input frames for the
// encoder, the encoder states for the decoder), scored from the previous hidden and cell state:
//   e_t^i = v^T tanh(W [h_{t-1}; c_{t-1}] + U m_i),  alpha_t = softmax_i(e_t),
//   m~_t  = sum_i alpha_t^i m_i,                     (h_t, c_t) = LSTM(m~_t [; m_t], h_{t-1}, c_{t-1}).
//
// Two execution paths compute the same function:
//  * the cells/layers below run it step by step with autograd (the readable reference);
//  * BidirectionalAttentionLSTM::forward runs both directions at once through a hand-written
//    recurrence with a hand-written backward (lib/nn/attention_lstm.cpp), 3-4x faster because
//    one autograd node replaces ~20 per step. Tests check the two agree, values and gradients.
#pragma once

#include "ban/export.hpp"
#include "ban/nn/kinds.hpp"

#include <torch/arg.h>
#include <torch/nn/cloneable.h>
#include <torch/nn/module.h>
#include <torch/nn/pimpl.h>
#include <torch/types.h>

#include <cstdint>
#include <ostream>
#include <string>
#include <tuple>

namespace ban::nn {

// AttentionMode and InputFeeding (with to_string / parse) are in ban/nn/kinds.hpp.

struct BAN_API AttentionLSTMOptions {
  AttentionLSTMOptions(int64_t input_size, int64_t hidden_size, int64_t attention_size)
      : input_size_(input_size), hidden_size_(hidden_size), attention_size_(attention_size) {}
  // Size of one memory entry m_i (and of m_t when it is fed as well).
  TORCH_ARG(int64_t, input_size);
  // LSTM hidden size H (per direction).
  TORCH_ARG(int64_t, hidden_size);
  // Rows of W and U, length of v (the paper's T: W in R^{T x 2m}).
  TORCH_ARG(int64_t, attention_size);
  TORCH_ARG(InputFeeding, input_feeding) = InputFeeding::Attended;
  TORCH_ARG(AttentionMode, attention) = AttentionMode::Learned;
};

// The memory projections a cell needs, computed once per sequence (not per step).
struct BAN_API AttentionProjections {
  torch::Tensor keys;     // U m_i             [B, T, A]
  torch::Tensor values;   // W_ih m_i          [B, T, 4H]  (alpha @ values = W_ih m~_t)
  torch::Tensor current;  // W_cur m_t + bias  [B, T, 4H]  (bias only without input feeding)
};

// One direction's parameters and one time step. Gate order i, f, g, o as in torch::nn::LSTM.
class BAN_API AttentionLSTMCellImpl : public torch::nn::Cloneable<AttentionLSTMCellImpl> {
 public:
  explicit AttentionLSTMCellImpl(const AttentionLSTMOptions& options);
  void reset() override;
  void pretty_print(std::ostream& stream) const override;

  AttentionProjections project(const torch::Tensor& memory) const;
  // One step at frame t given the memory projections: returns (h_t, c_t, alpha_t [B, T]).
  std::tuple<torch::Tensor, torch::Tensor, torch::Tensor> step(const AttentionProjections& projections, int64_t t,
                                                               const torch::Tensor& h, const torch::Tensor& c) const;

  AttentionLSTMOptions options;
  torch::Tensor weight_ih;         // [4H, D]  on the attended input m~_t
  torch::Tensor weight_current;    // [4H, D]  on the current entry m_t (input feeding only)
  torch::Tensor weight_hh;         // [4H, H]
  torch::Tensor bias;              // [4H]     (torch's b_ih + b_hh in one)
  torch::Tensor attention_state;   // W [A, 2H] on [h_{t-1}; c_{t-1}]
  torch::Tensor attention_input;   // U [A, D]  on m_i
  torch::Tensor attention_vector;  // v [A]
};
TORCH_MODULE(AttentionLSTMCell);

// Output of a layer: hidden states aligned with the input frames, and the attention weights
// (alpha[b][t][i]: weight of memory entry i when computing the state at frame t).
struct BAN_API AttentionLSTMOutput {
  torch::Tensor output;     // [B, T, H] (bidirectional: [B, T, 2H], forward half first)
  torch::Tensor attention;  // [B, T, T] (bidirectional: [B, 2, T, T]); undefined unless asked
};

// Runs a cell forward in time over the memory (reference path, autograd per step).
class BAN_API AttentionLSTMLayerImpl : public torch::nn::Cloneable<AttentionLSTMLayerImpl> {
 public:
  explicit AttentionLSTMLayerImpl(const AttentionLSTMOptions& options, bool reverse = false);
  void reset() override;
  void pretty_print(std::ostream& stream) const override;
  AttentionLSTMOutput forward(const torch::Tensor& memory, bool with_attention = false);

  AttentionLSTMOptions options;
  bool reverse;
  AttentionLSTMCell cell{nullptr};
};
TORCH_MODULE(AttentionLSTMLayer);

// The same, backward in time (frame T-1 first).
class BAN_API ReverseAttentionLSTMLayerImpl : public AttentionLSTMLayerImpl {
 public:
  explicit ReverseAttentionLSTMLayerImpl(const AttentionLSTMOptions& options)
      : AttentionLSTMLayerImpl(options, /*reverse=*/true) {}
};
TORCH_MODULE(ReverseAttentionLSTMLayer);

// Both directions; outputs concatenated [forward; backward] per frame (eq. 3 / eq. 5).
class BAN_API BidirectionalAttentionLSTMImpl : public torch::nn::Cloneable<BidirectionalAttentionLSTMImpl> {
 public:
  explicit BidirectionalAttentionLSTMImpl(const AttentionLSTMOptions& options);
  void reset() override;
  void pretty_print(std::ostream& stream) const override;

  // Fast path: both directions batched, hand-written recurrence and backward.
  AttentionLSTMOutput forward(const torch::Tensor& memory, bool with_attention = false);
  // Reference path: the two layers, step by step through autograd.
  AttentionLSTMOutput forward_reference(const torch::Tensor& memory, bool with_attention = false);

  // Switches the attention mode of both directions (tests, ablations).
  void set_attention_mode(AttentionMode mode);

  AttentionLSTMOptions options;
  AttentionLSTMLayer forward_layer{nullptr};
  ReverseAttentionLSTMLayer backward_layer{nullptr};
};
TORCH_MODULE(BidirectionalAttentionLSTM);

}  // namespace ban::nn
