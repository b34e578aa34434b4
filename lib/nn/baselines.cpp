#include "ban/nn/baselines.hpp"

#include <torch/nn/functional/dropout.h>

#include <algorithm>
#include <string>

#include "ban/error.hpp"

namespace ban {

using torch::Tensor;

namespace {

// The checks every gap network makes on (x_cor, mask); returns the boolean observed mask.
Tensor check_inputs(const char* who, const Tensor& x_cor, const Tensor& mask, int64_t input_size) {
  const std::string w = who;
  if (!x_cor.defined() || !mask.defined()) throw ArgumentError(w + ": x_cor and mask must be defined");
  if (x_cor.dim() != 3 || x_cor.size(2) != input_size)
    throw ArgumentError(w + ": x_cor must be [batch, frames, " + std::to_string(input_size) + "], got " +
                        c10::str(x_cor.sizes()));
  if (mask.sizes() != x_cor.sizes())
    throw ArgumentError(w + ": mask " + c10::str(mask.sizes()) + " does not match x_cor " + c10::str(x_cor.sizes()));
  if (!x_cor.is_floating_point()) throw ArgumentError(w + ": x_cor must be a floating-point tensor");
  if (x_cor.size(0) == 0 || x_cor.size(1) == 0) throw ArgumentError(w + ": empty batch or sequence");
  return mask.to(torch::kBool);  // any non-zero = observed
}

void check_common(const char* who, int64_t input_size, double dropout) {
  if (input_size <= 0) throw ArgumentError(std::string(who) + ": input size must be positive");
  if (!(dropout >= 0.0 && dropout < 1.0))
    throw ArgumentError(std::string(who) + ": dropout must be in [0, 1), got " + std::to_string(dropout));
}

// Residual models start close to the filled input: a small correction, no offset.
void shrink_output(torch::nn::Linear& layer) {
  torch::NoGradGuard no_grad;
  layer->weight.mul_(0.1);
  layer->bias.zero_();
}

std::string fill_name(nn::InputFill f) { return nn::to_string(f); }

}  // namespace

// ---- MaskedLSTM ---------------------------------------------------------------------------------

MaskedLSTMOptions MaskedLSTMOptions::paper(int64_t input_size) {
  return MaskedLSTMOptions(input_size).hidden_size(1024).num_layers(2).dropout(0.1);
}

MaskedLSTMOptions MaskedLSTMOptions::cpu(int64_t input_size) {
  return MaskedLSTMOptions(input_size).hidden_size(128).num_layers(2).dropout(0.1);
}

MaskedLSTMImpl::MaskedLSTMImpl(const MaskedLSTMOptions& options_) : options(options_) { reset(); }

void MaskedLSTMImpl::reset() {
  const auto& o = options;
  check_common("ban::MaskedLSTM", o.input_size(), o.dropout());
  if (o.hidden_size() <= 0 || o.num_layers() <= 0)
    throw ArgumentError("ban::MaskedLSTM: hidden size and layers must be positive (hidden " +
                        std::to_string(o.hidden_size()) + ", layers " + std::to_string(o.num_layers()) + ")");
  const int64_t in = o.mask_as_input() ? 2 * o.input_size() : o.input_size();
  lstm = register_module("lstm", torch::nn::LSTM(torch::nn::LSTMOptions(in, o.hidden_size())
                                                     .num_layers(o.num_layers())
                                                     .dropout(o.num_layers() > 1 ? o.dropout() : 0.0)
                                                     .batch_first(true)
                                                     .bidirectional(true)));
  dropout = register_module("dropout", torch::nn::Dropout(o.dropout()));
  output = register_module("output", torch::nn::Linear(2 * o.hidden_size(), o.input_size()));
  if (o.residual()) shrink_output(output);
}

void MaskedLSTMImpl::pretty_print(std::ostream& stream) const {
  const auto& o = options;
  stream << "ban::MaskedLSTM(input_size=" << o.input_size() << ", hidden_size=" << o.hidden_size()
         << ", num_layers=" << o.num_layers() << ", dropout=" << o.dropout()
         << ", mask_as_input=" << (o.mask_as_input() ? "true" : "false") << ", input_fill=" << fill_name(o.input_fill())
         << ", residual=" << (o.residual() ? "true" : "false") << ")";
}

Tensor MaskedLSTMImpl::forward(const Tensor& x_cor, const Tensor& mask) { return forward_all(x_cor, mask).composed; }

ModelOutput MaskedLSTMImpl::forward_all(const Tensor& x_cor, const Tensor& mask) {
  const Tensor observed = check_inputs("ban::MaskedLSTM", x_cor, mask, options.input_size());
  const Tensor x_in = nn::fill_input(x_cor, observed, options.input_fill());
  const Tensor in = options.mask_as_input() ? torch::cat({x_in, observed.to(x_cor.scalar_type())}, 2) : x_in;
  // The fused LSTM wants float32 parameters and input of the same type.
  const Tensor h = std::get<0>(lstm->forward(in.to(output->weight.scalar_type())));
  ModelOutput out;
  out.reconstruction = output(dropout(h)).to(x_cor.scalar_type());
  if (options.residual()) out.reconstruction = out.reconstruction + x_in;
  // torch::where, not arithmetic: observed entries are the input's bits exactly.
  out.composed = torch::where(observed, x_cor, out.reconstruction);
  return out;
}

// ---- WindowFCNN ---------------------------------------------------------------------------------

WindowFCNNOptions WindowFCNNOptions::paper(int64_t input_size) {
  return WindowFCNNOptions(input_size).frames(64).hidden_sizes({512, 512}).dropout(0.1);
}

WindowFCNNOptions WindowFCNNOptions::cpu(int64_t input_size) {
  return WindowFCNNOptions(input_size).frames(64).hidden_sizes({128, 128}).dropout(0.1);
}

WindowFCNNImpl::WindowFCNNImpl(const WindowFCNNOptions& options_) : options(options_) { reset(); }

void WindowFCNNImpl::reset() {
  const auto& o = options;
  check_common("ban::WindowFCNN", o.input_size(), o.dropout());
  if (o.frames() <= 0) throw ArgumentError("ban::WindowFCNN: frames must be positive");
  if (o.hidden_sizes().empty()) throw ArgumentError("ban::WindowFCNN: at least one hidden layer");
  for (int64_t h : o.hidden_sizes())
    if (h <= 0) throw ArgumentError("ban::WindowFCNN: hidden sizes must be positive");
  if (o.mask_as_input() && o.input_size() % 3 != 0)
    throw ArgumentError("ban::WindowFCNN: a joint mask needs 3 features per joint (input size " +
                        std::to_string(o.input_size()) + ")");
  const int64_t per_frame = o.input_size() + (o.mask_as_input() ? o.input_size() / 3 : 0);
  hidden = register_module("hidden", torch::nn::ModuleList());
  int64_t in = o.frames() * per_frame;
  for (int64_t h : o.hidden_sizes()) {
    hidden->push_back(torch::nn::Linear(in, h));
    in = h;
  }
  output = register_module("output", torch::nn::Linear(in, o.frames() * o.input_size()));
  if (o.residual()) shrink_output(output);
}

void WindowFCNNImpl::pretty_print(std::ostream& stream) const {
  const auto& o = options;
  stream << "ban::WindowFCNN(input_size=" << o.input_size() << ", frames=" << o.frames() << ", hidden_sizes=[";
  for (std::size_t i = 0; i < o.hidden_sizes().size(); ++i) stream << (i ? ", " : "") << o.hidden_sizes()[i];
  stream << "], dropout=" << o.dropout() << ", mask_as_input=" << (o.mask_as_input() ? "true" : "false")
         << ", input_fill=" << fill_name(o.input_fill()) << ", residual=" << (o.residual() ? "true" : "false") << ")";
}

std::vector<int64_t> WindowFCNNImpl::window_starts(int64_t frames) const {
  const int64_t F = options.frames();
  if (frames <= F) return {0};
  const int64_t hop = std::max<int64_t>(1, F / 2);
  std::vector<int64_t> starts;
  for (int64_t s = 0; s + F < frames; s += hop) starts.push_back(s);
  starts.push_back(frames - F);
  return starts;
}

Tensor WindowFCNNImpl::forward(const Tensor& x_cor, const Tensor& mask) { return forward_all(x_cor, mask).composed; }

ModelOutput WindowFCNNImpl::forward_all(const Tensor& x_cor, const Tensor& mask) {
  const auto& o = options;
  const Tensor observed = check_inputs("ban::WindowFCNN", x_cor, mask, o.input_size());
  const int64_t B = x_cor.size(0), T = x_cor.size(1), D = o.input_size(), F = o.frames();
  const auto dtype = output->weight.scalar_type();
  // Short sequences: pad at the end with missing frames, so the fill extends the last pose.
  const int64_t Tp = std::max(T, F);
  Tensor x = x_cor, obs = observed;
  if (Tp > T) {
    x = torch::cat({x_cor, torch::zeros({B, Tp - T, D}, x_cor.options())}, 1);
    obs = torch::cat({observed, torch::zeros({B, Tp - T, D}, observed.options())}, 1);
  }
  const Tensor x_in = nn::fill_input(x, obs, o.input_fill());
  Tensor frame_in = x_in.to(dtype);
  if (o.mask_as_input()) {
    // One channel per joint: observed if any of its coordinates is.
    const Tensor joint_mask = obs.reshape({B, Tp, D / 3, 3}).any(-1).to(dtype);
    frame_in = torch::cat({frame_in, joint_mask}, 2);
  }
  const std::vector<int64_t> starts = window_starts(Tp);
  const auto W = static_cast<int64_t>(starts.size());
  std::vector<Tensor> windows;
  windows.reserve(starts.size());
  for (int64_t s : starts) windows.push_back(frame_in.slice(1, s, s + F));
  Tensor h = torch::stack(windows, 1).reshape({B * W, -1});  // [B * W, F * per_frame]
  for (const auto& layer : *hidden) {
    h = torch::tanh(layer->as<torch::nn::Linear>()->forward(h));
    h = torch::nn::functional::dropout(
        h, torch::nn::functional::DropoutFuncOptions().p(o.dropout()).training(is_training()));
  }
  const Tensor y = output(h).view({B, W, F, D});
  Tensor rec;
  if (W == 1) {
    rec = y.select(1, 0);
  } else {
    // Triangular cross-fade: a window's edges, where it has the least context, count least.
    std::vector<float> wv(static_cast<std::size_t>(F));
    for (int64_t t = 0; t < F; ++t) wv[static_cast<std::size_t>(t)] = static_cast<float>(std::min(t + 1, F - t));
    const Tensor weights = torch::tensor(wv).to(dtype).view({F, 1});
    Tensor sum = torch::zeros({B, Tp, D}, y.options());
    Tensor norm = torch::zeros({Tp, 1}, y.options());
    for (int64_t k = 0; k < W; ++k) {
      const int64_t s = starts[static_cast<std::size_t>(k)];
      // Out-of-place so autograd sees every window's contribution.
      sum = sum.index_add(1, torch::arange(s, s + F, torch::kLong), y.select(1, k) * weights);
      norm.slice(0, s, s + F).add_(weights);
    }
    rec = sum / norm;
  }
  ModelOutput out;
  out.reconstruction = rec.to(x_cor.scalar_type());
  if (o.residual()) out.reconstruction = out.reconstruction + x_in;
  out.reconstruction = out.reconstruction.slice(1, 0, T);
  out.composed = torch::where(observed, x_cor, out.reconstruction);
  return out;
}

}  // namespace ban
