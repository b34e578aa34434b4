#include "ban/nn/model.hpp"

#include <torch/nn/functional/dropout.h>

#include <string>
#include <vector>

#include "ban/error.hpp"

namespace ban {

using torch::Tensor;

BanModelOptions BanModelOptions::paper(int64_t input_size, int64_t window) {
  return BanModelOptions(input_size, window).hidden_size(512).dropout(0.4);
}

BanModelOptions BanModelOptions::cpu(int64_t input_size, int64_t window) {
  return BanModelOptions(input_size, window).hidden_size(128).dropout(0.4);
}

BanModelImpl::BanModelImpl(const BanModelOptions& options_) : options(options_) { reset(); }

void BanModelImpl::reset() {
  const auto& o = options;
  if (o.input_size() <= 0 || o.window() <= 0 || o.hidden_size() <= 0 || o.attention_size() <= 0)
    throw ArgumentError("ban::BanModel: sizes must be positive (input " + std::to_string(o.input_size()) + ", window " +
                        std::to_string(o.window()) + ", hidden " + std::to_string(o.hidden_size()) + ", attention " +
                        std::to_string(o.attention_size()) + ")");
  if (!(o.dropout() >= 0.0 && o.dropout() < 1.0))
    throw ArgumentError("ban::BanModel: dropout must be in [0, 1), got " + std::to_string(o.dropout()));
  const int64_t encoder_in = o.input_size() * (1 + (o.mask_as_input() ? 1 : 0) + (o.pose_prior() ? 1 : 0));
  auto lstm = [&](int64_t in) {
    return nn::AttentionLSTMOptions(in, o.hidden_size(), o.attention_size())
        .input_feeding(o.input_feeding())
        .attention(o.attention());
  };
  encoder = register_module("encoder", nn::BidirectionalAttentionLSTM(lstm(encoder_in)));
  encoder_dropout = register_module("encoder_dropout", torch::nn::Dropout(o.dropout()));
  decoder = register_module("decoder", nn::BidirectionalAttentionLSTM(lstm(2 * o.hidden_size())));
  decoder_dropout = register_module("decoder_dropout", torch::nn::Dropout(o.dropout()));
  output = register_module("output", torch::nn::Linear(2 * o.hidden_size(), o.input_size()));
  if (o.pose_prior()) {
    pose_mean = register_buffer("pose_mean", torch::zeros({o.input_size()}, torch::kFloat64));
    pose_cov = register_buffer("pose_cov", torch::eye(o.input_size(), torch::kFloat64));
  }
  if (o.residual()) {
    // Start close to the filled input: a small correction, no offset.
    torch::NoGradGuard no_grad;
    output->weight.mul_(0.1);
    output->bias.zero_();
  }
}

void BanModelImpl::pretty_print(std::ostream& stream) const {
  const auto& o = options;
  stream << "ban::BanModel(input_size=" << o.input_size() << ", window=" << o.window()
         << ", hidden_size=" << o.hidden_size() << ", attention_size=" << o.attention_size()
         << ", dropout=" << o.dropout() << ", mask_as_input=" << (o.mask_as_input() ? "true" : "false")
         << ", input_feeding=" << nn::to_string(o.input_feeding()) << ", input_fill=" << nn::to_string(o.input_fill())
         << ", residual=" << (o.residual() ? "true" : "false") << ", pose_prior=" << (o.pose_prior() ? "true" : "false")
         << ", attention=" << nn::to_string(o.attention()) << ")";
}

void BanModelImpl::set_attention_mode(nn::AttentionMode mode) {
  options.attention(mode);
  encoder->set_attention_mode(mode);
  decoder->set_attention_mode(mode);
}

void BanModelImpl::set_pose_prior(const nn::PosePrior& prior) {
  if (!options.pose_prior()) throw ArgumentError("ban::BanModel: set_pose_prior on a model without pose_prior");
  const int64_t D = options.input_size();
  if (!prior.mean.defined() || !prior.cov.defined() || prior.mean.sizes() != torch::IntArrayRef{D} ||
      prior.cov.sizes() != torch::IntArrayRef{D, D})
    throw ArgumentError("ban::BanModel: the pose prior must have mean [" + std::to_string(D) + "] and cov [" +
                        std::to_string(D) + ", " + std::to_string(D) + "]");
  torch::NoGradGuard no_grad;
  pose_mean.copy_(prior.mean);
  pose_cov.copy_(prior.cov);
}

nn::PosePrior BanModelImpl::pose_prior() const {
  if (!options.pose_prior()) throw ArgumentError("ban::BanModel: the model has no pose prior");
  return {pose_mean, pose_cov};
}

Tensor BanModelImpl::forward(const Tensor& x_cor, const Tensor& mask) {
  return run(x_cor, mask, false, false).composed;
}

ModelOutput BanModelImpl::forward_all(const Tensor& x_cor, const Tensor& mask, bool with_attention) {
  return run(x_cor, mask, with_attention, false);
}

ModelOutput BanModelImpl::forward_reference(const Tensor& x_cor, const Tensor& mask, bool with_attention) {
  return run(x_cor, mask, with_attention, true);
}

ModelOutput BanModelImpl::run(const Tensor& x_cor, const Tensor& mask, bool with_attention, bool reference) {
  if (!x_cor.defined() || !mask.defined()) throw ArgumentError("ban::BanModel: x_cor and mask must be defined");
  if (x_cor.dim() != 3 || x_cor.size(2) != options.input_size())
    throw ArgumentError("ban::BanModel: x_cor must be [batch, frames, " + std::to_string(options.input_size()) +
                        "], got " + c10::str(x_cor.sizes()));
  if (mask.sizes() != x_cor.sizes())
    throw ArgumentError("ban::BanModel: mask " + c10::str(mask.sizes()) + " does not match x_cor " +
                        c10::str(x_cor.sizes()));
  if (!x_cor.is_floating_point()) throw ArgumentError("ban::BanModel: x_cor must be a floating-point tensor");
  if (x_cor.size(0) == 0 || x_cor.size(1) == 0) throw ArgumentError("ban::BanModel: empty batch or sequence");

  const Tensor observed = mask.to(torch::kBool);  // any non-zero = observed
  const Tensor mask_values = observed.to(x_cor.scalar_type());
  // Missing entries enter as 0 (X_cor = X * M) or as the linear fill, whatever the caller
  // stored there.
  const Tensor x_in = nn::fill_input(x_cor, observed, options.input_fill());
  std::vector<Tensor> channels{x_in};
  if (options.mask_as_input()) channels.push_back(mask_values);
  const Tensor prior =
      options.pose_prior() ? nn::pose_prior_fill(x_cor, observed, {pose_mean, pose_cov}, x_in) : Tensor();
  if (prior.defined()) channels.push_back(prior);
  const Tensor encoder_in = channels.size() == 1 ? x_in : torch::cat(channels, 2);

  auto run_layer = [&](nn::BidirectionalAttentionLSTM& layer, const Tensor& in) {
    return reference ? layer->forward_reference(in, with_attention) : layer->forward(in, with_attention);
  };
  nn::AttentionLSTMOutput enc = run_layer(encoder, encoder_in);
  nn::AttentionLSTMOutput dec = run_layer(decoder, encoder_dropout(enc.output));
  ModelOutput out;
  out.reconstruction = output(decoder_dropout(dec.output));
  if (options.residual()) out.reconstruction = out.reconstruction + (prior.defined() ? prior : x_in);
  // torch::where, not arithmetic: observed entries are the input's bits exactly.
  out.composed = torch::where(observed, x_cor, out.reconstruction);
  out.encoder_attention = enc.attention;
  out.decoder_attention = dec.attention;
  return out;
}

}  // namespace ban
