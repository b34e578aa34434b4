// The learned baselines (masked bidirectional LSTM, window FCNN): shapes, observed entries
// untouched, they can learn, they survive the checkpoint, and the trainer and the recoverer run
// them like BAN. Old BAN files (no architecture field) still load as BAN.
#include <torch/torch.h>  // before Catch: glog's CHECK would shadow Catch's

#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "ban/error.hpp"
#include "ban/eval.hpp"
#include "ban/io/manifest.hpp"
#include "ban/nn/baselines.hpp"
#include "ban/nn/loss.hpp"
#include "ban/nn/network.hpp"
#include "ban/recover.hpp"
#include "ban/train/checkpoint.hpp"
#include "ban/train/checkpoint_file.hpp"
#include "ban/train/trainer.hpp"
#include "ban/util/atomic_file.hpp"
#include "support/test_data.hpp"

namespace {

using torch::Tensor;

// Smooth trajectories [B, T, D] and a mask with whole joints missing over stretches of frames.
std::pair<Tensor, Tensor> batch(int64_t B, int64_t T, int64_t J, uint64_t seed) {
  torch::manual_seed(seed);
  const Tensor t = torch::arange(T, torch::kFloat32).view({1, T, 1}) / 8.0;
  const Tensor phase = torch::rand({B, 1, 3 * J}) * 6.28;
  const Tensor freq = 0.5 + torch::rand({B, 1, 3 * J});
  const Tensor x = torch::sin(t * freq + phase);
  Tensor joint_mask = torch::ones({B, T, J});
  for (int64_t b = 0; b < B; ++b) {
    const int64_t j = (b * 2 + 1) % J, start = (b * 3) % (T / 2);
    joint_mask.index_put_({b, torch::indexing::Slice(start, start + T / 3), j}, 0.0);
  }
  const Tensor mask = joint_mask.unsqueeze(-1).expand({B, T, J, 3}).reshape({B, T, 3 * J}).contiguous();
  return {x, mask};
}

ban::MaskedLSTMOptions tiny_lstm(int64_t D) {
  return ban::MaskedLSTMOptions(D).hidden_size(12).num_layers(2).dropout(0.0);
}
ban::WindowFCNNOptions tiny_fcnn(int64_t D) {
  return ban::WindowFCNNOptions(D).frames(8).hidden_sizes({24, 16}).dropout(0.0);
}

// Observed entries of `out` are the bits of x_cor.
void require_pass_through(const Tensor& out, const Tensor& x_cor, const Tensor& mask) {
  const Tensor keep = mask.to(torch::kBool);
  const Tensor a = out.masked_select(keep).contiguous(), b = x_cor.masked_select(keep).contiguous();
  REQUIRE(a.numel() == b.numel());
  REQUIRE(std::memcmp(a.data_ptr<float>(), b.data_ptr<float>(), sizeof(float) * static_cast<std::size_t>(a.numel())) ==
          0);
}

ban::ModelInfo small_info(ban::Architecture architecture) {
  ban::ModelInfo info;
  info.architecture = architecture;
  info.skeleton = ban::Skeleton({"root", "a", "b"}, {-1, 0, 1});
  info.options = ban::BanModelOptions(9, 16);
  info.lstm = tiny_lstm(9);
  info.fcnn = tiny_fcnn(9);
  info.fps = 30;
  info.normaliser = ban::Normaliser(torch::arange(9, torch::kFloat64).view({3, 3}), 2.5);
  return info;
}

// Steps of Adam on one batch with the trainer's loss; returns (first, last) loss.
std::pair<double, double> overfit(ban::Network net, int steps) {
  auto [x, mask] = batch(4, 24, 3, 11);
  const Tensor x_cor = x * mask;
  net.module().train();
  torch::optim::Adam adam(net.module().parameters(), torch::optim::AdamOptions(1e-2));
  double first = 0, last = 0;
  for (int s = 0; s < steps; ++s) {
    const Tensor loss = ban::nn::reconstruction_loss(net.forward(x_cor, mask), x, mask);
    if (s == 0) first = loss.item<double>();
    last = loss.item<double>();
    adam.zero_grad();
    loss.backward();
    adam.step();
  }
  return {first, last};
}

}  // namespace

TEST_CASE("architecture names round-trip; unknown ones are refused") {
  for (auto a : {ban::Architecture::Ban, ban::Architecture::Lstm, ban::Architecture::Fcnn})
    REQUIRE(ban::parse_architecture(ban::to_string(a)) == a);
  REQUIRE_THROWS_AS(ban::parse_architecture("gru"), ban::ArgumentError);
}

TEST_CASE("MaskedLSTM: shapes, any length, observed entries bit for bit, bad input refused") {
  torch::manual_seed(3);
  ban::MaskedLSTM lstm(tiny_lstm(9));
  lstm->eval();
  REQUIRE(lstm->lstm->options.bidirectional());
  REQUIRE(lstm->output->options.in_features() == 24);  // 2 directions x 12
  for (int64_t T : {1, 7, 40}) {
    auto [x, mask] = batch(3, std::max<int64_t>(T, 6), 3, 1);
    x = x.slice(1, 0, T);
    mask = mask.slice(1, 0, T);
    const ban::ModelOutput out = lstm->forward_all(x * mask, mask);
    REQUIRE(out.composed.sizes() == x.sizes());
    REQUIRE(out.reconstruction.sizes() == x.sizes());
    REQUIRE(torch::isfinite(out.composed).all().item<bool>());
    require_pass_through(out.composed, x * mask, mask);
  }
  // Residual (the default): an untrained model's missing entries are near the linear fill.
  auto [x, mask] = batch(2, 30, 3, 2);
  const Tensor fill = ban::nn::linear_fill(x * mask, mask);
  const Tensor out = lstm->forward(x * mask, mask);
  REQUIRE((out - fill).abs().max().item<double>() < 0.5);
  REQUIRE_THROWS_AS(lstm->forward(x.slice(2, 0, 6), mask.slice(2, 0, 6)), ban::ArgumentError);
  REQUIRE_THROWS_AS(lstm->forward(x, mask.slice(1, 0, 5)), ban::ArgumentError);
  REQUIRE_THROWS_AS(ban::MaskedLSTM(ban::MaskedLSTMOptions(9).num_layers(0)), ban::ArgumentError);
  REQUIRE_THROWS_AS(ban::MaskedLSTM(ban::MaskedLSTMOptions(9).dropout(1.0)), ban::ArgumentError);
}

TEST_CASE("WindowFCNN: windows slide and cross-fade, short sequences pad, observed entries bit for bit") {
  torch::manual_seed(4);
  ban::WindowFCNN fcnn(tiny_fcnn(9));
  fcnn->eval();
  // 8 frames per window, 3 values + 1 joint-mask channel per joint: 8 x 12 inputs.
  REQUIRE(fcnn->hidden[0]->as<torch::nn::Linear>()->options.in_features() == 8 * 12);
  REQUIRE(fcnn->output->options.out_features() == 8 * 9);
  REQUIRE(fcnn->window_starts(5) == std::vector<int64_t>{0});
  REQUIRE(fcnn->window_starts(8) == std::vector<int64_t>{0});
  REQUIRE(fcnn->window_starts(20) == std::vector<int64_t>{0, 4, 8, 12});
  REQUIRE(fcnn->window_starts(21) == std::vector<int64_t>{0, 4, 8, 12, 13});
  for (int64_t T : {1, 5, 8, 21, 40}) {
    auto [x, mask] = batch(2, std::max<int64_t>(T, 6), 3, 5);
    x = x.slice(1, 0, T);
    mask = mask.slice(1, 0, T);
    const ban::ModelOutput out = fcnn->forward_all(x * mask, mask);
    REQUIRE(out.composed.sizes() == x.sizes());
    REQUIRE(torch::isfinite(out.composed).all().item<bool>());
    require_pass_through(out.composed, x * mask, mask);
  }
  // Windows are local: with everything observed (so the fill couples no frames), frames 0-3 are
  // window 0 alone, i.e. the output of the first 8 frames on their own; frames 12-19 are outside
  // the two windows (0-7, 4-11) that cover frames 0-7, so changing them leaves frames 0-7 alone.
  auto [x, mask] = batch(1, 20, 3, 6);
  const Tensor all = torch::ones_like(mask);
  const Tensor full = fcnn->forward_all(x, all).reconstruction;
  const Tensor first = fcnn->forward_all(x.slice(1, 0, 8), all.slice(1, 0, 8)).reconstruction;
  REQUIRE(torch::allclose(full.slice(1, 0, 4), first.slice(1, 0, 4), 1e-5, 1e-6));
  REQUIRE_FALSE(torch::allclose(full.slice(1, 4, 8), first.slice(1, 4, 8), 1e-5, 1e-6));  // cross-faded
  Tensor moved = x.clone();
  moved.slice(1, 12, 20).add_(5.0);
  const Tensor after = fcnn->forward_all(moved, all).reconstruction;
  REQUIRE(torch::allclose(after.slice(1, 0, 8), full.slice(1, 0, 8), 1e-5, 1e-6));
  REQUIRE_FALSE(torch::allclose(after.slice(1, 12, 20), full.slice(1, 12, 20), 1e-3, 1e-3));
  REQUIRE_THROWS_AS(ban::WindowFCNN(ban::WindowFCNNOptions(8)), ban::ArgumentError);  // not 3 per joint
  REQUIRE_THROWS_AS(ban::WindowFCNN(ban::WindowFCNNOptions(9).hidden_sizes({})), ban::ArgumentError);
  REQUIRE_THROWS_AS(ban::WindowFCNN(ban::WindowFCNNOptions(9).frames(0)), ban::ArgumentError);
}

TEST_CASE("a tiny instance of each overfits one batch (loss falls by 90 % or more)") {
  SECTION("lstm") {
    torch::manual_seed(7);
    // No residual: the network itself has to produce the missing values.
    const auto [first, last] = overfit(ban::MaskedLSTM(tiny_lstm(9).hidden_size(32).residual(false)), 300);
    INFO(first << " -> " << last);
    REQUIRE(last <= 0.1 * first);
  }
  SECTION("fcnn") {
    torch::manual_seed(8);
    const auto [first, last] = overfit(ban::WindowFCNN(tiny_fcnn(9).hidden_sizes({64}).residual(false)), 300);
    INFO(first << " -> " << last);
    REQUIRE(last <= 0.1 * first);
  }
}

TEST_CASE("Network runs every architecture like the typed module") {
  torch::manual_seed(9);
  auto [x, mask] = batch(2, 16, 3, 9);
  ban::MaskedLSTM lstm(tiny_lstm(9));
  ban::WindowFCNN fcnn(tiny_fcnn(9));
  ban::BanModel model(ban::BanModelOptions(9, 16).hidden_size(6).attention_size(5).dropout(0.0));
  for (ban::Network net : {ban::Network(lstm), ban::Network(fcnn), ban::Network(model)}) net.module().eval();
  REQUIRE(torch::equal(ban::Network(lstm).forward(x * mask, mask), lstm->forward(x * mask, mask)));
  REQUIRE(torch::equal(ban::Network(fcnn).forward(x * mask, mask), fcnn->forward(x * mask, mask)));
  REQUIRE(torch::equal(ban::Network(model).forward(x * mask, mask), model->forward(x * mask, mask)));
  REQUIRE(ban::Network(fcnn).architecture() == ban::Architecture::Fcnn);
  REQUIRE(ban::Network(fcnn).fcnn().get() == fcnn.get());
  REQUIRE(ban::Network(fcnn).lstm().is_empty());
  REQUIRE_FALSE(ban::Network().defined());
  REQUIRE_THROWS_AS(ban::Network().forward(x, mask), ban::ArgumentError);
}

TEST_CASE("save -> load through the checkpoint gives the same options and identical outputs") {
  const std::string dir = ban::test::scratch_dir("nn_baselines_checkpoint");
  auto [x, mask] = batch(2, 16, 3, 10);
  for (auto arch : {ban::Architecture::Lstm, ban::Architecture::Fcnn}) {
    INFO(ban::to_string(arch));
    torch::manual_seed(12);
    const ban::ModelInfo info = small_info(arch);
    ban::Network net = ban::make_network(info);
    REQUIRE(net.architecture() == arch);
    net.module().eval();
    const std::string path = dir + "/" + ban::to_string(arch) + ".pt";
    ban::save_checkpoint(path, info, net);
    const ban::LoadedModel loaded = ban::load_checkpoint(path);
    REQUIRE(loaded.info.architecture == arch);
    REQUIRE(loaded.network.architecture() == arch);
    REQUIRE(loaded.model.is_empty());  // the typed BAN model exists only for BAN files
    REQUIRE(loaded.info.options.input_size() == 9);
    REQUIRE(loaded.info.options.window() == 16);
    if (arch == ban::Architecture::Lstm) {
      REQUIRE(loaded.info.lstm.hidden_size() == 12);
      REQUIRE(loaded.info.lstm.num_layers() == 2);
    } else {
      REQUIRE(loaded.info.fcnn.frames() == 8);
      REQUIRE(loaded.info.fcnn.hidden_sizes() == std::vector<int64_t>{24, 16});
    }
    REQUIRE(torch::equal(loaded.network.forward(x * mask, mask), net.forward(x * mask, mask)));
    // A network of another architecture than the info says is refused.
    ban::ModelInfo wrong = info;
    wrong.architecture = arch == ban::Architecture::Lstm ? ban::Architecture::Fcnn : ban::Architecture::Lstm;
    REQUIRE_THROWS_AS(ban::save_checkpoint(dir + "/wrong.pt", wrong, net), ban::ArgumentError);
  }
  // Damaged metadata: an unknown architecture, weights too small for the options.
  const ban::CheckpointSections good = ban::parse_checkpoint(ban::read_file(dir + "/lstm.pt"), "lstm.pt");
  auto with_meta = [&](const nlohmann::json& meta) {
    ban::CheckpointSections s = good;
    s.set("meta", meta.dump());
    return ban::serialize_checkpoint(s);
  };
  nlohmann::json meta = nlohmann::json::parse(good.at("meta"));
  nlohmann::json bad = meta;
  bad["architecture"] = "gru";
  REQUIRE_THROWS_AS(ban::load_checkpoint_bytes(with_meta(bad), "gru.pt"), ban::CheckpointError);
  bad = meta;
  bad["model"]["hidden_size"] = 100000;
  REQUIRE_THROWS_WITH(ban::load_checkpoint_bytes(with_meta(bad), "huge.pt"), Catch::Contains("too small"));
  bad = meta;
  bad["model"]["num_layers"] = 1.5;
  REQUIRE_THROWS_AS(ban::load_checkpoint_bytes(with_meta(bad), "layers.pt"), ban::CheckpointError);
}

TEST_CASE("BAN files without an architecture field load as BAN; the shipped model loads as BAN") {
  const std::string dir = ban::test::scratch_dir("nn_baselines_old_files");
  const std::string shipped = ban::test::source_dir() + "/models/ban-cmu31.pt";
  REQUIRE(std::filesystem::exists(shipped));
  const ban::LoadedModel model = ban::load_checkpoint(shipped);
  REQUIRE(model.info.architecture == ban::Architecture::Ban);
  REQUIRE_FALSE(model.model.is_empty());
  REQUIRE(model.network.ban().get() == model.model.get());
  REQUIRE(model.info.skeleton.size() == 31);
  // Its resumable training state too.
  const std::string state = ban::test::source_dir() + "/models/training/ban-cmu31.pt.train";
  if (std::filesystem::exists(state)) {
    const ban::LoadedModel resumable = ban::load_checkpoint(state);
    REQUIRE(resumable.info.architecture == ban::Architecture::Ban);
    REQUIRE(resumable.state.has_value());
  }
  // A BAN file written now, with the field removed, loads the same weights.
  torch::manual_seed(13);
  ban::ModelInfo info = small_info(ban::Architecture::Ban);
  info.options = ban::BanModelOptions(9, 16).hidden_size(6).attention_size(5).dropout(0.0);
  ban::BanModel ban_model(info.options);
  ban_model->eval();
  ban::save_checkpoint(dir + "/ban.pt", info, ban_model);
  ban::CheckpointSections sections = ban::parse_checkpoint(ban::read_file(dir + "/ban.pt"), "ban.pt");
  nlohmann::json meta = nlohmann::json::parse(sections.at("meta"));
  REQUIRE(meta.at("architecture") == "ban");
  meta.erase("architecture");
  sections.set("meta", meta.dump());
  const ban::LoadedModel old = ban::load_checkpoint_bytes(ban::serialize_checkpoint(sections), "old.pt");
  REQUIRE(old.info.architecture == ban::Architecture::Ban);
  auto [x, mask] = batch(2, 16, 3, 14);
  REQUIRE(torch::equal(old.network.forward(x * mask, mask), ban_model->forward(x * mask, mask)));
}

TEST_CASE("the trainer trains each baseline; the recoverer fills a real clip with it") {
  const std::string dir = ban::test::scratch_dir("nn_baselines_train");
  ban::io::LoadOptions lo;
  lo.unit = ban::Unit::Centimetre;
  const ban::Motion clip = ban::io::read_motion(ban::test::cmu_dir() + "/running/09_01.amc", lo);
  for (const char* arch : {"lstm", "fcnn"}) {
    INFO(arch);
    const std::string out = dir + "/" + arch + ".pt";
    const ban::TrainResult r = ban::train(ban::TrainerOptions()
                                              .data_dir(ban::test::cmu_dir())
                                              .out(out)
                                              .architecture(ban::parse_architecture(arch))
                                              .preset(ban::Preset::Tiny)
                                              .window(32)
                                              .batch_size(4)
                                              .max_clips(3)
                                              .max_steps(4)
                                              .val_every(2)
                                              .progress(false)
                                              .val_protocols({"long-gap:0.5"}));
    REQUIRE(r.step == 4);
    REQUIRE(std::isfinite(r.best_score));
    const ban::LoadedModel loaded = ban::load_checkpoint(out);
    REQUIRE(ban::to_string(loaded.info.architecture) == std::string(arch));
    REQUIRE(loaded.info.options.window() == 32);
    // Resuming with another architecture is refused.
    REQUIRE_THROWS_AS(
        ban::train(ban::TrainerOptions()
                       .data_dir(ban::test::cmu_dir())
                       .out(out)
                       .architecture(std::string(arch) == "lstm" ? ban::Architecture::Fcnn : ban::Architecture::Lstm)
                       .preset(ban::Preset::Tiny)
                       .window(32)
                       .batch_size(4)
                       .max_clips(3)
                       .max_steps(6)
                       .progress(false)
                       .val_protocols({"long-gap:0.5"})
                       .resume(true)),
        ban::ArgumentError);

    ban::RecoverOptions ro;
    ro.model_path = out;
    const ban::Recoverer recoverer(ro);
    REQUIRE(recoverer.name() == arch);
    ban::Motion damaged = clip;
    const std::size_t J = clip.joints();
    for (std::size_t f = 20; f < 100; ++f) {
      for (std::size_t j : {std::size_t{3}, std::size_t{12}}) {
        damaged.observed[f * J + j] = 0;
        for (int a = 0; a < 3; ++a) damaged.at(f, j, a) = std::nan("");
      }
    }
    const ban::Recovery rec = recoverer.recover(damaged);
    REQUIRE(rec.stats.filled == damaged.frames() * J - damaged.observed_count());
    REQUIRE(rec.stats.filled >= 2 * 80);
    for (double v : rec.motion.positions) REQUIRE(std::isfinite(v));
    for (std::size_t i = 0; i < damaged.observed.size(); ++i) {
      if (!damaged.observed[i]) continue;
      REQUIRE(std::memcmp(&rec.motion.positions[i * 3], &damaged.positions[i * 3], 3 * sizeof(double)) == 0);
    }
  }

  // `ban eval` finds them in a baselines folder by name, and refuses a file of another architecture.
  namespace fs = std::filesystem;
  const std::string shelf = ban::test::scratch_dir("nn_baselines_shelf");
  REQUIRE_THROWS_AS(ban::baseline_model_path("lstm", shelf), ban::IoError);
  REQUIRE_THROWS_AS(ban::baseline_model_path("ban", shelf), ban::ArgumentError);
  fs::copy_file(dir + "/lstm.pt", shelf + "/lstm-cmu31.pt");
  const auto methods = ban::available_methods({}, shelf);
  REQUIRE(std::count(methods.begin(), methods.end(), "lstm") == 1);
  REQUIRE(std::count(methods.begin(), methods.end(), "fcnn") == 0);
  ban::FillerSources sources;
  sources.baseline_dir = shelf;
  REQUIRE(ban::make_filler("lstm", sources)->name() == "lstm");
  // Another model set's baselines by its tag (ban-bn22.pt: lstm-bn22.pt).
  REQUIRE_THROWS_AS(ban::baseline_model_path("lstm", shelf, "bn22"), ban::IoError);
  fs::copy_file(dir + "/lstm.pt", shelf + "/lstm-bn22.pt");
  REQUIRE(ban::baseline_model_path("lstm", shelf, "bn22") == shelf + "/lstm-bn22.pt");
  REQUIRE(ban::baseline_model_path("lstm", shelf, "") == shelf + "/lstm-cmu31.pt");
  fs::copy_file(dir + "/lstm.pt", shelf + "/fcnn-cmu31.pt");
  REQUIRE_THROWS_WITH(ban::make_filler("fcnn", sources), Catch::Contains("architecture 'lstm'"));
}
