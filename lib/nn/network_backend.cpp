// libban_torch's side of ban/recover/backend.hpp: a libban model file run on LibTorch.
// ban_network_backend_v1 is the one symbol the torch-free core looks up.
#include <torch/torch.h>

#include <algorithm>
#include <atomic>

#include "ban/preprocess.hpp"
#include "ban/motion_tensor.hpp"
#include "ban/recover/backend.hpp"
#include "ban/runtime.hpp"
#include "ban/train/checkpoint.hpp"
#include "../util/work_sharing.hpp"

namespace ban {

namespace {

using torch::Tensor;

// Triangular cross-fade weights [T, 1]: a window's edges, where it has the least context,
// count least.
Tensor crossfade_weights(int64_t T) {
  std::vector<float> wv(static_cast<std::size_t>(T));
  for (int64_t t = 0; t < T; ++t) wv[static_cast<std::size_t>(t)] = static_cast<float>(std::min(t + 1, T - t));
  return torch::tensor(wv).view({T, 1});
}

class TorchModel final : public NetworkModel {
 public:
  explicit TorchModel(const std::string& path) : loaded_(load_checkpoint(path)) {
    loaded_.network.module().eval();
    const ModelInfo& m = loaded_.info;
    preprocessor_ = Preprocessor(m.skeleton, m.preprocess, m.normaliser);
    info_.architecture = to_string(m.architecture);
    info_.skeleton = m.skeleton;
    info_.fps = m.fps;
    info_.window = static_cast<std::size_t>(m.options.window());
  }

  const NetworkInfo& info() const override { return info_; }

  // The network's estimate of the windows starts[b, b + count) (fewer at the end): [n, T, D].
  Tensor run_batch(const Tensor& data, const Tensor& mask, const std::vector<std::size_t>& starts, std::size_t b,
                   std::size_t count) const {
    const int64_t Fm = data.size(0), T = static_cast<int64_t>(info_.window), D = data.size(1);
    const std::size_t e = std::min(starts.size(), b + count);
    std::vector<Tensor> xs, ms;
    for (std::size_t k = b; k < e; ++k) {
      const auto s = static_cast<int64_t>(starts[k]);
      const int64_t len = std::min(T, Fm - s);
      Tensor x = torch::zeros({T, D}), m = torch::zeros({T, D});
      x.slice(0, 0, len).copy_(data.slice(0, s, s + len));
      m.slice(0, 0, len).copy_(mask.slice(0, s, s + len));
      xs.push_back(x);
      ms.push_back(m);
    }
    return loaded_.network.forward(torch::stack(xs), torch::stack(ms));
  }

  std::vector<double> predict(const Motion& clip, const std::vector<std::size_t>& starts, int batch) const override {
    const int64_t Fm = static_cast<int64_t>(clip.frames()), J = static_cast<int64_t>(info_.skeleton.size());
    const int64_t T = static_cast<int64_t>(info_.window), D = J * 3;
    const Tensor pos = positions_tensor(clip), obs = observed_tensor(clip);
    const Preprocessed pre = preprocessor_.forward(pos, obs);
    const Tensor data = pre.data.to(torch::kFloat32).reshape({Fm, D});
    const Tensor mask = obs.unsqueeze(-1).expand({Fm, J, 3}).reshape({Fm, D}).to(torch::kFloat32);
    const Tensor weights = crossfade_weights(T);
    Tensor sum = torch::zeros({std::max(Fm, T), D});
    Tensor norm = torch::zeros({std::max(Fm, T), 1});
    // Batches are independent: any thread lent to this call (an ensemble thread out of members)
    // takes the next one. Each writes only its own output, and the cross-fade below adds them
    // in order, so the result does not depend on who ran which.
    const std::size_t step = static_cast<std::size_t>(std::max(1, batch));
    const std::size_t batches = (starts.size() + step - 1) / step;
    std::vector<Tensor> outs(batches);
    std::atomic<std::size_t> next{0};
    detail::share([&] {
      torch::InferenceMode guard;
      for (std::size_t i; (i = next.fetch_add(1)) < batches;) outs[i] = run_batch(data, mask, starts, i * step, step);
    });
    {
      torch::InferenceMode guard;
      for (std::size_t i = 0; i < batches; ++i) {
        const std::size_t b = i * step, e = std::min(starts.size(), b + step);
        for (std::size_t k = b; k < e; ++k) {
          const auto s = static_cast<int64_t>(starts[k]);
          sum.slice(0, s, s + T).add_(outs[i][static_cast<int64_t>(k - b)] * weights);
          norm.slice(0, s, s + T).add_(weights);
        }
      }
    }
    const Tensor normalised = (sum.slice(0, 0, Fm) / norm.slice(0, 0, Fm)).to(torch::kFloat64).view({Fm, J, 3});
    const Tensor out = preprocessor_.inverse(normalised, pre.transform).contiguous();
    const double* p = out.data_ptr<double>();
    return std::vector<double>(p, p + out.numel());
  }

 private:
  LoadedModel loaded_;
  Preprocessor preprocessor_;
  NetworkInfo info_;
};

class TorchBackend final : public NetworkBackend {
 public:
  std::unique_ptr<NetworkModel> load(const std::string& path) const override {
    apply_thread_policy();
    return std::make_unique<TorchModel>(path);
  }
};

}  // namespace

}  // namespace ban

extern "C" __attribute__((visibility("default"))) const ban::NetworkBackend* ban_network_backend_v1(int version) {
  static const ban::TorchBackend backend;
  return version == ban::kNetworkBackendVersion ? &backend : nullptr;
}
