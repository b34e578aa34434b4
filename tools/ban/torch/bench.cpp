// `ban bench`: time a BAN training step (forward + backward + Adam) and inference against a fused
// torch::nn::LSTM network of the same size (bidirectional LSTM encoder + bidirectional LSTM
// decoder + linear), on random tensors. Medians over --steps after warm-up.
#include <ATen/Parallel.h>
#include <fmt/core.h>
#include <torch/torch.h>

#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "ban/error.hpp"
#include "ban/nn/loss.hpp"
#include "ban/nn/model.hpp"
#include "ban/runtime.hpp"
#include "../commands.hpp"
#include "../torch_commands.hpp"

namespace ban::cli {

namespace {

struct BenchSettings {
  std::string preset = "cpu";
  int64_t batch = 32;
  int64_t window = 64;
  int64_t input = 93;
  int steps = 10;
  int warmup = 2;
  std::string feeding = "attended";
  bool reference = false;
  bool mask_as_input = false;
  bool malloc_tuning = true;
};

double median_seconds(int warmup, int steps, const std::function<void()>& body) {
  for (int i = 0; i < warmup; ++i) body();
  std::vector<double> times;
  for (int i = 0; i < steps; ++i) {
    const auto start = std::chrono::steady_clock::now();
    body();
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(times.begin(), times.end());
  const size_t n = times.size();
  return n % 2 ? times[n / 2] : 0.5 * (times[n / 2 - 1] + times[n / 2]);
}

// The fused baseline: what BAN would cost if its recurrences were cuDNN-style fused LSTMs.
struct FusedBaselineImpl : torch::nn::Module {
  FusedBaselineImpl(int64_t input, int64_t hidden, double dropout) {
    encoder = register_module(
        "encoder", torch::nn::LSTM(torch::nn::LSTMOptions(input, hidden).bidirectional(true).batch_first(true)));
    decoder = register_module(
        "decoder", torch::nn::LSTM(torch::nn::LSTMOptions(2 * hidden, hidden).bidirectional(true).batch_first(true)));
    drop1 = register_module("drop1", torch::nn::Dropout(dropout));
    drop2 = register_module("drop2", torch::nn::Dropout(dropout));
    output = register_module("output", torch::nn::Linear(2 * hidden, input));
  }
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& mask) {
    auto h = std::get<0>(encoder->forward(x));
    h = std::get<0>(decoder->forward(drop1(h)));
    return torch::where(mask.to(torch::kBool), x, output(drop2(h)));
  }
  torch::nn::LSTM encoder{nullptr}, decoder{nullptr};
  torch::nn::Dropout drop1{nullptr}, drop2{nullptr};
  torch::nn::Linear output{nullptr};
};
TORCH_MODULE(FusedBaseline);

template <typename Net>
std::pair<double, double> time_network(
    Net& net, const torch::Tensor& x, const torch::Tensor& mask, const torch::Tensor& target, const BenchSettings& s,
    const std::function<torch::Tensor(Net&, const torch::Tensor&, const torch::Tensor&)>& fwd) {
  torch::optim::Adam adam(net->parameters(), torch::optim::AdamOptions(1e-3));
  net->train();
  const double train = median_seconds(s.warmup, s.steps, [&] {
    adam.zero_grad();
    auto loss = ban::nn::reconstruction_loss(fwd(net, x, mask), target, mask);
    loss.backward();
    adam.step();
  });
  net->eval();
  const double infer = median_seconds(s.warmup, s.steps, [&] {
    torch::InferenceMode guard;
    auto y = fwd(net, x, mask);
  });
  return {train, infer};
}

void run_preset(const std::string& name, const BenchSettings& s) {
  ban::BanModelOptions options =
      name == "paper" ? ban::BanModelOptions::paper(s.input, s.window) : ban::BanModelOptions::cpu(s.input, s.window);
  options.input_feeding(ban::nn::parse_input_feeding(s.feeding)).mask_as_input(s.mask_as_input);
  torch::manual_seed(0);
  ban::BanModel model(options);
  FusedBaseline baseline(options.input_size(), options.hidden_size(), options.dropout());
  const auto target = torch::randn({s.batch, s.window, s.input}).clamp(-1, 1);
  const auto mask = torch::rand({s.batch, s.window, s.input}).gt(0.4).to(torch::kFloat);
  const auto x = target * mask;

  fmt::print("preset {}: hidden {} per direction, attention {}, input {}, window {}, batch {}, feeding {}{}\n", name,
             options.hidden_size(), options.attention_size(), s.input, s.window, s.batch, s.feeding,
             s.mask_as_input ? ", mask as input" : "");
  std::function<torch::Tensor(ban::BanModel&, const torch::Tensor&, const torch::Tensor&)> ban_fwd =
      [](ban::BanModel& m, const torch::Tensor& a, const torch::Tensor& b) { return m->forward(a, b); };
  const auto [ban_train, ban_infer] = time_network(model, x, mask, target, s, ban_fwd);
  std::function<torch::Tensor(FusedBaseline&, const torch::Tensor&, const torch::Tensor&)> base_fwd =
      [](FusedBaseline& m, const torch::Tensor& a, const torch::Tensor& b) { return m->forward(a, b); };
  const auto [base_train, base_infer] = time_network(baseline, x, mask, target, s, base_fwd);
  fmt::print("  {:<28} {:>10} {:>12} {:>7}\n", "", "BAN", "fused LSTM", "ratio");
  fmt::print("  {:<28} {:>8.3f} s {:>10.3f} s {:>7.2f}\n", "training step (median)", ban_train, base_train,
             ban_train / base_train);
  fmt::print("  {:<28} {:>8.3f} s {:>10.3f} s {:>7.2f}\n", "inference (median)", ban_infer, base_infer,
             ban_infer / base_infer);
  if (s.reference) {
    std::function<torch::Tensor(ban::BanModel&, const torch::Tensor&, const torch::Tensor&)> ref_fwd =
        [](ban::BanModel& m, const torch::Tensor& a, const torch::Tensor& b) {
          return m->forward_reference(a, b).composed;
        };
    const auto [ref_train, ref_infer] = time_network(model, x, mask, target, s, ref_fwd);
    fmt::print("  {:<28} {:>8.3f} s {:>10.3f} s {:>7.2f}\n", "autograd reference, training", ref_train, base_train,
               ref_train / base_train);
    fmt::print("  {:<28} {:>8.3f} s {:>10.3f} s {:>7.2f}\n", "autograd reference, inference", ref_infer, base_infer,
               ref_infer / base_infer);
  }
}

}  // namespace

void add_bench_command(CLI::App& app) {
  auto settings = std::make_shared<BenchSettings>();
  auto* cmd = add_torch_subcommand(app, "bench");
  cmd->add_option("--preset", settings->preset, "Model preset")->check(CLI::IsMember({"cpu", "paper", "both"}));
  cmd->add_option("--batch", settings->batch, "Batch size")->check(CLI::Range(1, 4096));
  cmd->add_option("--window", settings->window, "Frames per sequence (also the attention size)")
      ->check(CLI::Range(2, 4096));
  cmd->add_option("--input", settings->input, "Features per frame")->check(CLI::Range(1, 4096));
  cmd->add_option("--steps", settings->steps, "Timed steps (median reported)")->check(CLI::Range(1, 10000));
  cmd->add_option("--warmup", settings->warmup, "Untimed warm-up steps")->check(CLI::Range(0, 1000));
  cmd->add_option("--feeding", settings->feeding, "LSTM step input")
      ->check(CLI::IsMember({"attended", "attended_and_current"}));
  cmd->add_flag("--mask-as-input", settings->mask_as_input, "Feed the mask as extra encoder channels");
  cmd->add_flag("--reference", settings->reference, "Also time the step-by-step autograd path");
  cmd->add_flag("!--no-malloc-tuning", settings->malloc_tuning,
                "Keep glibc's default allocator thresholds (blocks above the dynamic mmap threshold are "
                "unmapped on free and page-faulted in again on every step)");
  cmd->callback([settings] {
    ban::apply_thread_policy();
    if (settings->malloc_tuning) {
      // Keep freed blocks up to 32 MB in the heap instead of returning them to the kernel: a
      // training step frees and re-allocates the same ~100 MB every time.
      mallopt(M_MMAP_THRESHOLD, 32 << 20);
      mallopt(M_TRIM_THRESHOLD, 1 << 30);
    }
    const ban::RuntimeInfo info = ban::runtime_info();
    fmt::print("threads: torch {} intra-op, BLAS {} ({}); BLAS {}; malloc tuning {}\n", info.torch_threads,
               info.blas_threads < 0 ? std::string("?") : std::to_string(info.blas_threads), info.policy,
               info.blas_library, settings->malloc_tuning ? "on" : "off");
    if (settings->preset == "cpu" || settings->preset == "both") run_preset("cpu", *settings);
    if (settings->preset == "paper" || settings->preset == "both") run_preset("paper", *settings);
  });
}

}  // namespace ban::cli
