#include "ban/metrics_tensor.hpp"

#include <string>
#include <vector>

#include "ban/error.hpp"

namespace ban {

namespace {

std::string shape_of(const at::Tensor& t) {
  if (!t.defined()) return "undefined";
  std::string s = "[";
  for (int64_t d = 0; d < t.dim(); ++d) s += (d ? ", " : "") + std::to_string(t.size(d));
  return s + "]";
}

// A contiguous CPU copy of a mask as 0/1 bytes.
std::vector<std::uint8_t> flags(const at::Tensor& mask) {
  const at::Tensor b = mask.to(at::kCPU).ne(0).contiguous();
  const bool* p = b.data_ptr<bool>();
  return std::vector<std::uint8_t>(p, p + b.numel());
}

}  // namespace

void add(MetricsAccumulator& acc, const at::Tensor& truth, const at::Tensor& recovered, const at::Tensor& mask,
         const std::string& label, const at::Tensor& truth_observed) {
  const auto j = static_cast<int64_t>(acc.skeleton().size());
  if (j == 0) throw ArgumentError("metrics: the accumulator has no skeleton");
  if (!truth.defined() || truth.dim() < 2 || truth.size(-1) != 3 || truth.size(-2) != j) {
    throw ArgumentError("metrics: truth must be [..., " + std::to_string(j) + ", 3], got " + shape_of(truth));
  }
  if (!recovered.defined() || recovered.sizes() != truth.sizes()) {
    throw ArgumentError("metrics: recovered " + shape_of(recovered) + " does not match truth " + shape_of(truth));
  }
  const auto mask_shape = truth.sizes().slice(0, truth.dim() - 1);
  if (!mask.defined() || mask.sizes() != mask_shape)
    throw ArgumentError("metrics: mask must be " + shape_of(truth.select(-1, 0)));
  if (truth_observed.defined() && truth_observed.sizes() != mask_shape) {
    throw ArgumentError("metrics: truth_observed must be " + shape_of(truth.select(-1, 0)));
  }
  const at::Tensor t = truth.to(at::kCPU, at::kDouble).contiguous();
  const at::Tensor r = recovered.to(at::kCPU, at::kDouble).contiguous();
  const std::vector<std::uint8_t> kept = flags(mask);
  const std::vector<std::uint8_t> seen = truth_observed.defined() ? flags(truth_observed) : std::vector<std::uint8_t>();
  const auto frames = static_cast<std::size_t>(t.numel() / (3 * j));
  acc.add(frames, t.data_ptr<double>(), r.data_ptr<double>(), kept.data(), seen.empty() ? nullptr : seen.data(), label);
}

Scores score(const Skeleton& skeleton, const at::Tensor& truth, const at::Tensor& recovered, const at::Tensor& mask,
             const at::Tensor& truth_observed) {
  MetricsAccumulator acc(skeleton);
  add(acc, truth, recovered, mask, {}, truth_observed);
  return acc.total();
}

}  // namespace ban
