// ban::BanModel: composition (observed entries pass through bit for bit), options and presets,
// gradients against finite differences, fitting one batch, and save/load.
#include <torch/torch.h>
// c10's logging defines a CHECK macro that would silently replace Catch's.
#undef CHECK
#include <catch2/catch.hpp>

#include <cstring>
#include <sstream>
#include <string>

#include "ban/error.hpp"
#include "ban/nn/loss.hpp"
#include "ban/nn/model.hpp"
#include "support/test_data.hpp"

using ban::BanModelOptions;
using ban::nn::AttentionMode;
using ban::nn::InputFeeding;

namespace {

struct Batch {
  torch::Tensor truth, mask, x_cor;
};

Batch make_batch(int64_t B, int64_t T, int64_t D, double missing = 0.4, torch::Dtype dtype = torch::kFloat) {
  Batch b;
  const auto t = torch::linspace(0, 6.28, T, torch::kDouble).view({1, T, 1});
  const auto phase = torch::rand({B, 1, D}, torch::kDouble) * 6.28;
  b.truth = torch::sin(t + phase).to(dtype) * 0.8;
  b.mask = torch::rand({B, T, D}).gt(missing).to(dtype);
  b.x_cor = b.truth * b.mask;
  return b;
}

}  // namespace

TEST_CASE("presets carry the paper's settings", "[nn][model]") {
  const auto paper = BanModelOptions::paper(93, 64);
  CHECK(paper.input_size() == 93);
  CHECK(paper.window() == 64);
  CHECK(paper.hidden_size() == 512);
  CHECK(paper.attention_size() == 64);
  CHECK(paper.dropout() == Approx(0.4));
  CHECK(paper.input_feeding() == InputFeeding::Attended);
  CHECK(paper.attention() == AttentionMode::Learned);
  CHECK_FALSE(paper.mask_as_input());
  const auto cpu = BanModelOptions::cpu(93, 32);
  CHECK(cpu.hidden_size() == 128);
  CHECK(cpu.attention_size() == 32);
  CHECK(cpu.dropout() == Approx(0.4));
}

TEST_CASE("model output shapes, pretty_print and parameter layout", "[nn][model]") {
  ban::BanModel model(BanModelOptions(6, 10).hidden_size(8).mask_as_input(true));
  const auto batch = make_batch(3, 10, 6);
  const auto out = model->forward_all(batch.x_cor, batch.mask, true);
  CHECK(out.composed.sizes() == torch::IntArrayRef({3, 10, 6}));
  CHECK(out.reconstruction.sizes() == torch::IntArrayRef({3, 10, 6}));
  CHECK(out.encoder_attention.sizes() == torch::IntArrayRef({3, 2, 10, 10}));
  CHECK(out.decoder_attention.sizes() == torch::IntArrayRef({3, 2, 10, 10}));
  CHECK_FALSE(model->forward_all(batch.x_cor, batch.mask).encoder_attention.defined());
  // Mask channels double the encoder input.
  CHECK(model->encoder->forward_layer->cell->weight_ih.size(1) == 12);
  CHECK(model->decoder->forward_layer->cell->weight_ih.size(1) == 16);
  std::ostringstream printed;
  printed << *model;
  const std::string text = printed.str();
  CHECK(text.find("ban::BanModel(input_size=6, window=10, hidden_size=8, attention_size=10, dropout=0.4, "
                  "mask_as_input=true, input_feeding=attended") != std::string::npos);
  CHECK(text.find("attention=learned)") != std::string::npos);
  CHECK(text.find("(encoder): ban::nn::BidirectionalAttentionLSTM") != std::string::npos);
  CHECK(text.find("(output): torch::nn::Linear(in_features=16, out_features=6") != std::string::npos);
  // The model runs on sequences longer than the window too.
  const auto longer = make_batch(2, 17, 6);
  CHECK(model->forward(longer.x_cor, longer.mask).sizes() == torch::IntArrayRef({2, 17, 6}));
}

TEST_CASE("observed entries of the output are the input, bit for bit", "[nn][model]") {
  torch::manual_seed(7);
  for (auto feeding : {InputFeeding::Attended, InputFeeding::AttendedAndCurrent}) {
    ban::BanModel model(BanModelOptions(9, 12).hidden_size(16).input_feeding(feeding));
    auto batch = make_batch(4, 12, 9);
    // Values whose low bits an arithmetic blend would disturb.
    batch.x_cor = (batch.x_cor * 1234.5678 + 1e-3).mul(batch.mask);
    for (bool training : {true, false}) {
      model->train(training);
      const auto out = model->forward_all(batch.x_cor, batch.mask);
      const auto observed = batch.mask.to(torch::kBool);
      const auto a = out.composed.masked_select(observed).contiguous();
      const auto b = batch.x_cor.masked_select(observed).contiguous();
      REQUIRE(a.numel() == b.numel());
      CHECK(std::memcmp(a.data_ptr(), b.data_ptr(), static_cast<size_t>(a.numel()) * sizeof(float)) == 0);
      // Missing entries come from the reconstruction.
      const auto missing = observed.logical_not();
      CHECK(torch::equal(out.composed.masked_select(missing), out.reconstruction.masked_select(missing)));
    }
  }
}

TEST_CASE("missing entries do not leak into the result", "[nn][model]") {
  torch::manual_seed(8);
  ban::BanModel model(BanModelOptions(5, 8).hidden_size(8));
  model->eval();
  auto batch = make_batch(2, 8, 5);
  const auto clean = model->forward(batch.x_cor, batch.mask);
  // Whatever a caller stored in missing entries (here NaN and junk) must not matter.
  const auto junk = torch::where(batch.mask.to(torch::kBool), batch.x_cor, torch::full_like(batch.x_cor, NAN));
  CHECK(torch::equal(model->forward(junk, batch.mask).masked_select(batch.mask.to(torch::kBool)),
                     clean.masked_select(batch.mask.to(torch::kBool))));
  CHECK(torch::allclose(
      torch::where(batch.mask.to(torch::kBool), torch::zeros_like(clean), model->forward(junk, batch.mask)),
      torch::where(batch.mask.to(torch::kBool), torch::zeros_like(clean), clean)));
}

TEST_CASE("fused and reference model paths agree; gradients match finite differences", "[nn][model]") {
  torch::manual_seed(9);
  for (auto feeding : {InputFeeding::Attended, InputFeeding::AttendedAndCurrent}) {
    DYNAMIC_SECTION(ban::nn::to_string(feeding)) {
      ban::BanModel model(
          BanModelOptions(4, 5).hidden_size(3).attention_size(3).input_feeding(feeding).mask_as_input(true));
      model->to(torch::kDouble);
      model->eval();  // no dropout: a deterministic function
      const auto batch = make_batch(2, 5, 4, 0.5, torch::kDouble);
      auto loss_of = [&](bool reference) {
        const auto out =
            reference ? model->forward_reference(batch.x_cor, batch.mask) : model->forward_all(batch.x_cor, batch.mask);
        return ban::nn::reconstruction_loss(out.composed, batch.truth, batch.mask);
      };
      CHECK(std::abs(loss_of(true).item<double>() - loss_of(false).item<double>()) < 1e-12);
      model->zero_grad();
      loss_of(false).backward();
      double worst = 0.0;
      int64_t checked = 0;
      for (auto& item : model->named_parameters()) {
        auto flat = item.value().detach().view({-1});
        const auto grad = item.value().grad().view({-1});
        // Every entry of the small tensors, a strided subset of the larger ones.
        const int64_t stride = std::max<int64_t>(1, flat.numel() / 12);
        for (int64_t i = 0; i < flat.numel(); i += stride) {
          torch::NoGradGuard no_grad;
          const double saved = flat[i].item<double>(), eps = 1e-6;
          flat[i] = saved + eps;
          const double up = loss_of(false).item<double>();
          flat[i] = saved - eps;
          const double down = loss_of(false).item<double>();
          flat[i] = saved;
          worst = std::max(worst, std::abs((up - down) / (2 * eps) - grad[i].item<double>()));
          ++checked;
        }
      }
      CHECK(checked > 100);
      CHECK(worst < 1e-7);
    }
  }
}

TEST_CASE("a tiny model fits one batch", "[nn][model]") {
  torch::manual_seed(10);
  ban::BanModel model(
      BanModelOptions(6, 16).hidden_size(24).dropout(0.0).input_feeding(InputFeeding::AttendedAndCurrent));
  const auto batch = make_batch(8, 16, 6, 0.3);
  torch::optim::Adam adam(model->parameters(), torch::optim::AdamOptions(1e-2));
  double first = 0.0, last = 0.0;
  for (int step = 0; step < 150; ++step) {
    adam.zero_grad();
    auto loss = ban::nn::reconstruction_loss(model->forward(batch.x_cor, batch.mask), batch.truth, batch.mask);
    if (step == 0) first = loss.item<double>();
    last = loss.item<double>();
    loss.backward();
    adam.step();
  }
  INFO("first " << first << " last " << last);
  CHECK(last < 0.1 * first);
}

TEST_CASE("save and load give identical outputs", "[nn][model]") {
  torch::manual_seed(11);
  const auto options = BanModelOptions(7, 9).hidden_size(12).input_feeding(InputFeeding::AttendedAndCurrent);
  ban::BanModel model(options);
  model->eval();
  const auto batch = make_batch(3, 9, 7);
  const auto before = model->forward_all(batch.x_cor, batch.mask, true);
  const std::string path = ban::test::scratch_dir("nn_model") + "/roundtrip.pt";
  torch::save(model, path);
  torch::manual_seed(12);
  ban::BanModel loaded(options);  // different initial weights
  loaded->eval();
  CHECK_FALSE(torch::equal(loaded->forward(batch.x_cor, batch.mask), before.composed));
  torch::load(loaded, path);
  const auto after = loaded->forward_all(batch.x_cor, batch.mask, true);
  CHECK(torch::equal(after.composed, before.composed));
  CHECK(torch::equal(after.reconstruction, before.reconstruction));
  CHECK(torch::equal(after.decoder_attention, before.decoder_attention));
}

TEST_CASE("model rejects bad inputs and options", "[nn][model]") {
  CHECK_THROWS_AS(ban::BanModel(BanModelOptions(0, 8)), ban::ArgumentError);
  CHECK_THROWS_AS(ban::BanModel(BanModelOptions(4, 8).dropout(1.0)), ban::ArgumentError);
  CHECK_THROWS_AS(ban::BanModel(BanModelOptions(4, 8).hidden_size(-1)), ban::ArgumentError);
  ban::BanModel model(BanModelOptions(4, 8).hidden_size(4));
  const auto x = torch::zeros({2, 8, 4});
  CHECK_THROWS_AS(model->forward(torch::zeros({2, 8, 5}), torch::ones({2, 8, 5})), ban::ArgumentError);
  CHECK_THROWS_AS(model->forward(x, torch::ones({2, 7, 4})), ban::ArgumentError);
  CHECK_THROWS_AS(model->forward(torch::zeros({8, 4}), torch::ones({8, 4})), ban::ArgumentError);
  CHECK_THROWS_AS(model->forward(torch::zeros({2, 8, 4}, torch::kLong), torch::ones({2, 8, 4})), ban::ArgumentError);
  CHECK_THROWS_AS(model->forward(torch::zeros({0, 8, 4}), torch::ones({0, 8, 4})), ban::ArgumentError);
  CHECK_THROWS_AS(model->forward(x, torch::Tensor()), ban::ArgumentError);
}
