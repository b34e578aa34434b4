// ban::Network: any of libban's gap-filling architectures (BAN, the masked LSTM and the window
// FCNN baselines) behind one forward, so that the trainer, the checkpoint and the recoverer are
// written once. Like torch::nn::AnyModule, but with the fixed signature every architecture shares
// and the module kept for parameters, train()/eval(), save()/load().
//
//   ban::Network net(ban::MaskedLSTM(ban::MaskedLSTMOptions::cpu()));
//   ban::ModelOutput out = net.forward_all(x_cor, mask);   // composed, reconstruction
#pragma once

#include "ban/export.hpp"

#include <torch/nn/module.h>
#include <torch/types.h>

#include <functional>
#include <memory>
#include <string>

#include "ban/nn/baselines.hpp"
#include "ban/nn/kinds.hpp"
#include "ban/nn/model.hpp"

namespace ban {

// Architecture (with to_string / parse_architecture) is in ban/nn/kinds.hpp.

class BAN_API Network {
 public:
  Network() = default;        // undefined (defined() is false)
  Network(BanModel model);    // NOLINT(google-explicit-constructor): a Network is any of these
  Network(MaskedLSTM model);  // NOLINT(google-explicit-constructor)
  Network(WindowFCNN model);  // NOLINT(google-explicit-constructor)

  bool defined() const noexcept { return module_ != nullptr; }
  Architecture architecture() const noexcept { return architecture_; }

  // x_cor, mask [B, T, D] -> composed output (observed entries bit for bit) and reconstruction.
  ModelOutput forward_all(const torch::Tensor& x_cor, const torch::Tensor& mask) const;
  torch::Tensor forward(const torch::Tensor& x_cor, const torch::Tensor& mask) const;

  // The module itself: parameters(), train(), eval(), save(), load(), pretty printing.
  torch::nn::Module& module() const;
  std::shared_ptr<torch::nn::Module> ptr() const noexcept { return module_; }
  // The typed model; null unless the architecture matches.
  BanModel ban() const;
  MaskedLSTM lstm() const;
  WindowFCNN fcnn() const;

 private:
  Architecture architecture_ = Architecture::Ban;
  std::shared_ptr<torch::nn::Module> module_;
  std::function<ModelOutput(const torch::Tensor&, const torch::Tensor&)> forward_;
};

}  // namespace ban
