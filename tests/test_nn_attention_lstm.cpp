// Attention-LSTM pieces: parity with torch's LSTM when the attention is pinned, agreement of the
// fused (hand-written backward) path with the autograd reference, attention weights forming a
// distribution, and gradients against central finite differences.
#include <torch/torch.h>
// c10's logging defines a CHECK macro that would silently replace Catch's.
#undef CHECK
#include <catch2/catch.hpp>

#include <functional>
#include <string>
#include <vector>

#include "ban/error.hpp"
#include "ban/nn/attention_lstm.hpp"

using ban::nn::AttentionLSTMOptions;
using ban::nn::AttentionMode;
using ban::nn::InputFeeding;

namespace {

double max_abs_diff(const torch::Tensor& a, const torch::Tensor& b) { return (a - b).abs().max().item<double>(); }

// Copies torch LSTM weights (gate order i, f, g, o in both) into one of our cells.
void copy_lstm_weights(ban::nn::AttentionLSTMCellImpl& cell, const torch::Tensor& w_ih, const torch::Tensor& w_hh,
                       const torch::Tensor& b_ih, const torch::Tensor& b_hh) {
  torch::NoGradGuard no_grad;
  cell.weight_ih.copy_(w_ih);
  cell.weight_hh.copy_(w_hh);
  cell.bias.copy_(b_ih + b_hh);
}

// Central-difference check of d(sum(f() * probe))/d(tensor) for every entry of `tensor`.
double max_fd_error(const std::function<torch::Tensor()>& f, torch::Tensor tensor, const torch::Tensor& analytic,
                    const torch::Tensor& probe, double eps = 1e-6) {
  torch::NoGradGuard no_grad;
  double worst = 0.0;
  auto flat = tensor.view({-1});
  auto grad = analytic.reshape({-1});
  for (int64_t i = 0; i < flat.numel(); ++i) {
    const double saved = flat[i].item<double>();
    flat[i] = saved + eps;
    const double up = (f() * probe).sum().item<double>();
    flat[i] = saved - eps;
    const double down = (f() * probe).sum().item<double>();
    flat[i] = saved;
    const double numeric = (up - down) / (2 * eps);
    worst = std::max(worst, std::abs(numeric - grad[i].item<double>()));
  }
  return worst;
}

}  // namespace

TEST_CASE("cell with current-frame attention matches torch::nn::LSTMCell", "[nn][attention_lstm]") {
  torch::manual_seed(1);
  const int64_t B = 3, T = 5, D = 7, H = 6;
  torch::nn::LSTMCell ref(torch::nn::LSTMCellOptions(D, H));
  ban::nn::AttentionLSTMCell cell(AttentionLSTMOptions(D, H, 4).attention(AttentionMode::CurrentFrame));
  copy_lstm_weights(*cell, ref->weight_ih, ref->weight_hh, ref->bias_ih, ref->bias_hh);

  const auto x = torch::randn({B, T, D});
  const auto p = cell->project(x);
  auto h = torch::zeros({B, H}), c = torch::zeros({B, H});
  auto rh = h.clone(), rc = c.clone();
  for (int64_t t = 0; t < T; ++t) {
    auto [h1, c1, alpha] = cell->step(p, t, h, c);
    std::tie(rh, rc) = ref->forward(x.select(1, t), std::make_tuple(rh, rc));
    CHECK(max_abs_diff(h1, rh) < 1e-5);
    CHECK(max_abs_diff(c1, rc) < 1e-5);
    CHECK(alpha.select(1, t).min().item<float>() == 1.0f);
    CHECK(alpha.sum().item<float>() == static_cast<float>(B));
    h = h1;
    c = c1;
  }
}

TEST_CASE("cell with uniform attention is an LSTMCell on the mean frame", "[nn][attention_lstm]") {
  torch::manual_seed(2);
  const int64_t B = 2, T = 6, D = 4, H = 5;
  torch::nn::LSTMCell ref(torch::nn::LSTMCellOptions(D, H));
  ban::nn::AttentionLSTMCell cell(AttentionLSTMOptions(D, H, 3).attention(AttentionMode::Uniform));
  copy_lstm_weights(*cell, ref->weight_ih, ref->weight_hh, ref->bias_ih, ref->bias_hh);
  const auto x = torch::randn({B, T, D});
  const auto p = cell->project(x);
  auto h = torch::zeros({B, H}), c = torch::zeros({B, H});
  auto rh = h.clone(), rc = c.clone();
  const auto mean = x.mean(1);
  for (int64_t t = 0; t < T; ++t) {
    auto [h1, c1, alpha] = cell->step(p, t, h, c);
    std::tie(rh, rc) = ref->forward(mean, std::make_tuple(rh, rc));
    CHECK(max_abs_diff(h1, rh) < 1e-5);
    CHECK(max_abs_diff(c1, rc) < 1e-5);
    h = h1;
    c = c1;
  }
}

TEST_CASE("bidirectional layer with current-frame attention matches bidirectional torch::nn::LSTM",
          "[nn][attention_lstm]") {
  torch::manual_seed(3);
  const int64_t B = 4, T = 9, D = 5, H = 8;
  torch::nn::LSTM ref(torch::nn::LSTMOptions(D, H).bidirectional(true).batch_first(true));
  ban::nn::BidirectionalAttentionLSTM layer(AttentionLSTMOptions(D, H, 3).attention(AttentionMode::CurrentFrame));
  copy_lstm_weights(*layer->forward_layer->cell, ref->named_parameters()["weight_ih_l0"],
                    ref->named_parameters()["weight_hh_l0"], ref->named_parameters()["bias_ih_l0"],
                    ref->named_parameters()["bias_hh_l0"]);
  copy_lstm_weights(*layer->backward_layer->cell, ref->named_parameters()["weight_ih_l0_reverse"],
                    ref->named_parameters()["weight_hh_l0_reverse"], ref->named_parameters()["bias_ih_l0_reverse"],
                    ref->named_parameters()["bias_hh_l0_reverse"]);
  const auto x = torch::randn({B, T, D});
  const auto expected = std::get<0>(ref->forward(x));
  const auto fused = layer->forward(x, /*with_attention=*/true);
  const auto reference = layer->forward_reference(x);
  CHECK(fused.output.sizes() == expected.sizes());
  CHECK(max_abs_diff(fused.output, expected) < 1e-5);
  CHECK(max_abs_diff(reference.output, expected) < 1e-5);
  CHECK(fused.attention.sizes() == torch::IntArrayRef({B, 2, T, T}));

  // Gradients through the fused path equal those through torch's LSTM.
  const auto probe = torch::randn_like(expected);
  (std::get<0>(ref->forward(x)) * probe).sum().backward();
  (layer->forward(x).output * probe).sum().backward();
  CHECK(max_abs_diff(layer->forward_layer->cell->weight_hh.grad(), ref->named_parameters()["weight_hh_l0"].grad()) <
        1e-4);
  CHECK(max_abs_diff(layer->backward_layer->cell->weight_ih.grad(),
                     ref->named_parameters()["weight_ih_l0_reverse"].grad()) < 1e-4);
  CHECK(max_abs_diff(layer->backward_layer->cell->bias.grad(), ref->named_parameters()["bias_hh_l0_reverse"].grad()) <
        1e-4);
}

TEST_CASE("fused bidirectional path equals the step-by-step autograd reference", "[nn][attention_lstm]") {
  for (auto feeding : {InputFeeding::Attended, InputFeeding::AttendedAndCurrent}) {
    for (auto mode : {AttentionMode::Learned, AttentionMode::Uniform, AttentionMode::CurrentFrame}) {
      DYNAMIC_SECTION(ban::nn::to_string(feeding) << " / " << ban::nn::to_string(mode)) {
        torch::manual_seed(4);
        const int64_t B = 3, T = 7, D = 5, H = 6, A = 4;
        ban::nn::BidirectionalAttentionLSTM layer(AttentionLSTMOptions(D, H, A).input_feeding(feeding).attention(mode));
        layer->to(torch::kDouble);
        const auto x = torch::randn({B, T, D}, torch::kDouble).requires_grad_(true);
        const auto probe = torch::randn({B, T, 2 * H}, torch::kDouble);

        const auto fused = layer->forward(x, true);
        (fused.output * probe).sum().backward();
        std::vector<torch::Tensor> fused_grads;
        for (auto& p : layer->parameters()) {
          fused_grads.push_back(p.grad().defined() ? p.grad().clone() : torch::zeros_like(p));
          p.mutable_grad() = torch::Tensor();
        }
        const auto fused_x_grad = x.grad().clone();
        x.mutable_grad() = torch::Tensor();

        const auto reference = layer->forward_reference(x, true);
        (reference.output * probe).sum().backward();
        CHECK(max_abs_diff(fused.output, reference.output) < 1e-12);
        CHECK(max_abs_diff(fused.attention, reference.attention) < 1e-12);
        CHECK(max_abs_diff(fused_x_grad, x.grad()) < 1e-10);
        const auto params = layer->named_parameters();
        for (size_t i = 0; i < params.size(); ++i) {
          const auto& p = params[i].value();
          const auto ref_grad = p.grad().defined() ? p.grad() : torch::zeros_like(p);
          INFO(params[i].key());
          CHECK(max_abs_diff(fused_grads[i], ref_grad) < 1e-10);
        }
      }
    }
  }
}

TEST_CASE("learned attention weights are a distribution over the frames", "[nn][attention_lstm]") {
  torch::manual_seed(5);
  const int64_t B = 2, T = 11, D = 6, H = 8;
  ban::nn::BidirectionalAttentionLSTM layer(AttentionLSTMOptions(D, H, T));
  // Larger scores than the default init, so the softmax is far from uniform.
  {
    torch::NoGradGuard no_grad;
    for (auto& p : layer->parameters()) p.mul_(4.0);
  }
  const auto x = torch::randn({B, T, D});
  for (bool fused : {true, false}) {
    const auto out = fused ? layer->forward(x, true) : layer->forward_reference(x, true);
    REQUIRE(out.attention.sizes() == torch::IntArrayRef({B, 2, T, T}));
    CHECK(out.attention.min().item<float>() >= 0.0f);
    CHECK(max_abs_diff(out.attention.sum(-1), torch::ones({B, 2, T})) < 1e-5);
    // Not uniform: some frame gets clearly more than 1/T.
    CHECK(out.attention.max().item<float>() > 2.0f / T);
  }
  torch::InferenceMode inference;
  const auto out = layer->forward(x, true);
  CHECK(max_abs_diff(out.attention.sum(-1), torch::ones({B, 2, T})) < 1e-5);
}

TEST_CASE("fused path gradients match central finite differences (double)", "[nn][attention_lstm]") {
  for (auto feeding : {InputFeeding::Attended, InputFeeding::AttendedAndCurrent}) {
    DYNAMIC_SECTION(ban::nn::to_string(feeding)) {
      torch::manual_seed(6);
      const int64_t B = 2, T = 4, D = 3, H = 3, A = 3;
      ban::nn::BidirectionalAttentionLSTM layer(AttentionLSTMOptions(D, H, A).input_feeding(feeding));
      layer->to(torch::kDouble);
      {
        torch::NoGradGuard no_grad;
        for (auto& p : layer->parameters()) p.mul_(2.0);  // sharper attention: a stricter test
      }
      const auto x = torch::randn({B, T, D}, torch::kDouble).requires_grad_(true);
      const auto probe = torch::randn({B, T, 2 * H}, torch::kDouble);
      (layer->forward(x).output * probe).sum().backward();
      auto f = [&] { return layer->forward(x).output; };
      CHECK(max_fd_error(f, x.detach(), x.grad(), probe) < 1e-7);
      for (auto& item : layer->named_parameters()) {
        INFO(item.key());
        CHECK(max_fd_error(f, item.value().detach(), item.value().grad(), probe) < 1e-7);
      }
    }
  }
}

TEST_CASE("attention LSTM rejects bad shapes and options", "[nn][attention_lstm]") {
  CHECK_THROWS_AS(ban::nn::BidirectionalAttentionLSTM(AttentionLSTMOptions(0, 4, 4)), ban::ArgumentError);
  ban::nn::BidirectionalAttentionLSTM layer(AttentionLSTMOptions(3, 4, 4));
  CHECK_THROWS_AS(layer->forward(torch::zeros({2, 5, 4})), ban::ArgumentError);
  CHECK_THROWS_AS(layer->forward(torch::zeros({5, 3})), ban::ArgumentError);
  CHECK_THROWS_AS(layer->forward(torch::zeros({2, 0, 3})), ban::ArgumentError);
  CHECK_THROWS_AS(ban::nn::parse_attention_mode("soft"), ban::ArgumentError);
  CHECK(ban::nn::parse_input_feeding("attended_and_current") == InputFeeding::AttendedAndCurrent);
  std::ostringstream printed;
  printed << *layer;
  CHECK(printed.str().find("BidirectionalAttentionLSTM(input_size=3, hidden_size=4") != std::string::npos);
}

TEST_CASE("fused path stays exact when attention pre-activations are huge", "[nn][attention_lstm]") {
  // |U m| far beyond the exp-table range: the kernels must switch to the exact formula
  // (e^-k e^-q would be inf * 0 = NaN otherwise).
  torch::manual_seed(13);
  const int64_t B = 2, T = 6, D = 4, H = 5, A = 3;
  ban::nn::BidirectionalAttentionLSTM layer(AttentionLSTMOptions(D, H, A));
  {
    torch::NoGradGuard no_grad;
    layer->forward_layer->cell->attention_input.mul_(300.0);
    layer->backward_layer->cell->attention_state.mul_(300.0);
  }
  const auto x = torch::randn({B, T, D}).requires_grad_(true);
  const auto probe = torch::randn({B, T, 2 * H});
  const auto fused = layer->forward(x, true);
  (fused.output * probe).sum().backward();
  const auto fused_grad = x.grad().clone();
  x.mutable_grad() = torch::Tensor();
  const auto reference = layer->forward_reference(x, true);
  (reference.output * probe).sum().backward();
  CHECK(torch::isfinite(fused.output).all().item<bool>());
  CHECK(torch::isfinite(fused_grad).all().item<bool>());
  CHECK(max_abs_diff(fused.output, reference.output) < 1e-5);
  CHECK(max_abs_diff(fused.attention, reference.attention) < 1e-5);
  CHECK(max_abs_diff(fused_grad, x.grad()) < 1e-3 * (1.0 + x.grad().abs().max().item<double>()));
}
