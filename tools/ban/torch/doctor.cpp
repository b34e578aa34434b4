// `ban doctor`: which BLAS serves sgemm in this process, thread counts, data folder.
#include <fmt/core.h>

#include <memory>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include <filesystem>

#include "ban/io/manifest.hpp"
#include "ban/runtime.hpp"
#include "ban/version.hpp"
#include "../commands.hpp"
#include "../huge_pages.hpp"
#include "../torch_commands.hpp"

namespace ban::cli {

namespace {

template <class F>
double median_seconds(int reps, F&& f) {
  f();  // warm-up
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    const auto a = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

// Three small measurements that show whether BLAS and threads are set up well: a large sgemm,
// an LSTM-cell loop with backward (the recurrent pattern) and batched attention (bmm).
void run_bench() {
  torch::manual_seed(0);
  auto a = torch::randn({1024, 1024}), b = torch::randn({1024, 1024});
  const double gemm = median_seconds(5, [&] { (void)torch::mm(a, b); });
  fmt::print("sgemm 1024^3:        {:.1f} GFLOP/s\n", 2.0 * 1024 * 1024 * 1024 / gemm / 1e9);

  const int64_t B = 32, T = 64, D = 93, H = 128;
  auto x = torch::randn({T, B, D});
  auto wi = torch::randn({D, 4 * H}, torch::requires_grad()), wh = torch::randn({H, 4 * H}, torch::requires_grad());
  const double cell = median_seconds(5, [&] {
    auto h = torch::zeros({B, H}), c = torch::zeros({B, H});
    auto xs = torch::mm(x.reshape({T * B, D}), wi).reshape({T, B, 4 * H}).unbind(0);
    for (int64_t t = 0; t < T; ++t) {
      auto g = (xs[static_cast<std::size_t>(t)] + torch::mm(h, wh)).chunk(4, 1);
      c = torch::sigmoid(g[1]) * c + torch::sigmoid(g[0]) * torch::tanh(g[2]);
      h = torch::sigmoid(g[3]) * torch::tanh(c);
    }
    h.sum().backward();
  });
  fmt::print("LSTM-cell loop:      {:.1f} ms (T={} B={} H={}, forward + backward)\n", cell * 1e3, T, B, H);

  auto q = torch::randn({2 * B, T, H}), k = torch::randn({2 * B, H, T});
  const double att = median_seconds(20, [&] {
    for (int i = 0; i < 16; ++i) (void)torch::softmax(torch::bmm(q, k), -1);
  });
  fmt::print("batched attention:   {:.1f} ms (16 x bmm [{}x{}x{}] x [{}x{}] + softmax)\n", att * 1e3, 2 * B, T, H, H,
             T);
}

}  // namespace

void add_doctor_command(CLI::App& app) {
  auto* cmd = add_torch_subcommand(app, "doctor");
  auto bench = std::make_shared<bool>(false);
  cmd->add_flag("--bench", *bench, "also time sgemm, an LSTM-cell loop and batched attention");
  cmd->callback([bench] {
    ban::apply_thread_policy();
    const ban::RuntimeInfo info = ban::runtime_info();
    fmt::print("libban {}\n", ban::version());
    fmt::print("cores online:        {}\n", info.cores);
    fmt::print("sgemm served by:     {}\n", info.blas_library);
    if (!info.blas_config.empty()) fmt::print("BLAS config:         {}\n", info.blas_config);
    fmt::print("BLAS threads:        {}\n",
               info.blas_threads < 0 ? std::string("(not reported)") : std::to_string(info.blas_threads));
    fmt::print("torch threads:       {} intra-op, {} inter-op\n", info.torch_threads, info.torch_interop_threads);
    fmt::print("thread policy:       {}\n", info.policy);
    fmt::print("heap huge pages:     {}\n", huge_pages_status());
    fmt::print("heap top pad:        {}\n", heap_top_pad_status());
    const bool reference = info.blas_library.find("/blas/") != std::string::npos;
    const bool pthread = info.blas_library.find("openblas-pthread") != std::string::npos;
    if (reference) {
      fmt::print("warning: the netlib reference BLAS is selected (4-26x slower); install libopenblas0-openmp\n");
    } else if (pthread) {
      fmt::print(
          "warning: OpenBLAS pthread build: its threads compete with torch's OpenMP pool; "
          "prefer libopenblas0-openmp\n");
    }
    const std::string data = ban::io::default_data_dir();
    const bool has_data = std::filesystem::exists(std::filesystem::path(data) / "cmu" / "manifest.tsv");
    if (*bench) run_bench();
    fmt::print("data folder:         {} ({})\n", data,
               has_data ? "cmu/manifest.tsv found" : "not found; set BAN_DATA_DIR");
  });
}

}  // namespace ban::cli
