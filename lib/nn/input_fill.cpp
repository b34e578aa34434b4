#include "ban/nn/input_fill.hpp"

#include <ATen/ATen.h>
#include <torch/autograd.h>

#include "ban/error.hpp"

namespace ban::nn {

const char* to_string(InputFill fill) noexcept { return fill == InputFill::Linear ? "linear" : "zeros"; }

InputFill parse_input_fill(const std::string& text) {
  if (text == "zeros") return InputFill::Zeros;
  if (text == "linear") return InputFill::Linear;
  throw ArgumentError("unknown input fill '" + text + "' (use zeros or linear)");
}

torch::Tensor linear_fill(const torch::Tensor& x, const torch::Tensor& mask) {
  if (x.dim() != 3 || mask.sizes() != x.sizes()) throw ArgumentError("linear_fill: x and mask must both be [B, T, D]");
  torch::NoGradGuard no_grad;
  const int64_t T = x.size(1);
  const auto observed = mask.to(torch::kBool);
  const auto opts = torch::TensorOptions().dtype(torch::kLong).device(x.device());
  const auto t = torch::arange(T, opts).view({1, T, 1}).expand_as(x);
  // Last observed frame at or before t (-1: none) and first at or after t (T: none).
  const auto prev = std::get<0>(torch::where(observed, t, torch::full_like(t, -1)).cummax(1));
  const auto next = std::get<0>(torch::where(observed, t, torch::full_like(t, T)).flip({1}).cummin(1)).flip({1});
  const auto has_prev = prev.ge(0), has_next = next.lt(T);
  const auto prev_value = x.gather(1, prev.clamp_min(0));
  const auto next_value = x.gather(1, next.clamp_max(T - 1));
  const auto span = (next - prev).clamp_min(1).to(x.scalar_type());
  const auto w = (t - prev).to(x.scalar_type()) / span;
  auto value = prev_value + w * (next_value - prev_value);
  value = torch::where(has_prev & has_next, value,
                       torch::where(has_prev, prev_value, torch::where(has_next, next_value, torch::zeros_like(x))));
  return torch::where(observed, x, value);
}

torch::Tensor fill_input(const torch::Tensor& x, const torch::Tensor& mask, InputFill fill) {
  if (fill == InputFill::Linear) return linear_fill(x, mask);
  return torch::where(mask.to(torch::kBool), x, torch::zeros_like(x));
}

}  // namespace ban::nn
