#include "ban/nn/network.hpp"

#include "ban/error.hpp"

namespace ban {

const char* to_string(Architecture architecture) noexcept {
  switch (architecture) {
    case Architecture::Lstm:
      return "lstm";
    case Architecture::Fcnn:
      return "fcnn";
    case Architecture::Ban:
      break;
  }
  return "ban";
}

Architecture parse_architecture(const std::string& text) {
  if (text == "ban") return Architecture::Ban;
  if (text == "lstm") return Architecture::Lstm;
  if (text == "fcnn") return Architecture::Fcnn;
  throw ArgumentError("unknown architecture '" + text + "' (use ban, lstm or fcnn)");
}

Network::Network(BanModel model) : architecture_(Architecture::Ban), module_(model.ptr()) {
  forward_ = [m = model.ptr()](const torch::Tensor& x, const torch::Tensor& k) { return m->forward_all(x, k); };
}

Network::Network(MaskedLSTM model) : architecture_(Architecture::Lstm), module_(model.ptr()) {
  forward_ = [m = model.ptr()](const torch::Tensor& x, const torch::Tensor& k) { return m->forward_all(x, k); };
}

Network::Network(WindowFCNN model) : architecture_(Architecture::Fcnn), module_(model.ptr()) {
  forward_ = [m = model.ptr()](const torch::Tensor& x, const torch::Tensor& k) { return m->forward_all(x, k); };
}

ModelOutput Network::forward_all(const torch::Tensor& x_cor, const torch::Tensor& mask) const {
  if (!defined()) throw ArgumentError("ban::Network: forward on an undefined network");
  return forward_(x_cor, mask);
}

torch::Tensor Network::forward(const torch::Tensor& x_cor, const torch::Tensor& mask) const {
  return forward_all(x_cor, mask).composed;
}

torch::nn::Module& Network::module() const {
  if (!defined()) throw ArgumentError("ban::Network: the network is undefined");
  return *module_;
}

BanModel Network::ban() const {
  if (!defined() || architecture_ != Architecture::Ban) return BanModel(nullptr);
  return BanModel(std::dynamic_pointer_cast<BanModelImpl>(module_));
}

MaskedLSTM Network::lstm() const {
  if (!defined() || architecture_ != Architecture::Lstm) return MaskedLSTM(nullptr);
  return MaskedLSTM(std::dynamic_pointer_cast<MaskedLSTMImpl>(module_));
}

WindowFCNN Network::fcnn() const {
  if (!defined() || architecture_ != Architecture::Fcnn) return WindowFCNN(nullptr);
  return WindowFCNN(std::dynamic_pointer_cast<WindowFCNNImpl>(module_));
}

}  // namespace ban
