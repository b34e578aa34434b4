#include "ban/nn/loss.hpp"

#include <ATen/ATen.h>

#include <string>

#include "ban/error.hpp"

namespace ban::nn {

using torch::Tensor;

namespace {

std::string shape(const Tensor& t) { return t.defined() ? c10::str(t.sizes()) : std::string("(undefined)"); }

void check_same(const Tensor& a, const Tensor& b, const char* what) {
  if (!a.defined() || !b.defined() || a.sizes() != b.sizes())
    throw ArgumentError(std::string(what) + ": shapes differ: " + shape(a) + " vs " + shape(b));
}

}  // namespace

Tensor reconstruction_loss(const Tensor& composed, const Tensor& target, const Tensor& mask,
                           Normalisation normalisation) {
  check_same(composed, target, "reconstruction_loss");
  check_same(composed, mask, "reconstruction_loss (mask)");
  const Tensor observed = mask.to(at::kBool);
  // Observed entries of the composed output equal the truth; dropping them explicitly also keeps
  // a NaN that a caller stored in an unused target entry out of the sum.
  const Tensor diff = at::where(observed, at::zeros({}, composed.options()), composed - target);
  const Tensor squared = (diff * diff).sum();
  if (normalisation == Normalisation::AllEntries) return squared / static_cast<double>(composed.numel());
  const Tensor missing = (~observed).sum().to(composed.scalar_type());
  return squared / missing.clamp_min(1.0);
}

Tensor bone_lengths(const Tensor& positions, const BoneList& bones, double epsilon) {
  if (!positions.defined() || positions.dim() < 2 || positions.size(-1) != 3)
    throw ArgumentError("bone_lengths: positions must be [..., joints, 3], got " + shape(positions));
  const int64_t joints = positions.size(-2);
  std::vector<int64_t> parents, children;
  parents.reserve(bones.size());
  children.reserve(bones.size());
  for (const auto& [parent, child] : bones) {
    if (parent < 0 || parent >= joints || child < 0 || child >= joints || parent == child)
      throw ArgumentError("bone_lengths: bone (" + std::to_string(parent) + ", " + std::to_string(child) +
                          ") is not a pair of distinct joints in [0, " + std::to_string(joints) + ")");
    parents.push_back(parent);
    children.push_back(child);
  }
  const auto index = at::TensorOptions().dtype(at::kLong).device(positions.device());
  const Tensor p = positions.index_select(-2, at::tensor(parents, index));
  const Tensor c = positions.index_select(-2, at::tensor(children, index));
  const Tensor d = c - p;
  return ((d * d).sum(-1) + epsilon).sqrt();
}

Tensor bone_length_loss(const Tensor& recovered, const Tensor& truth, const BoneList& bones, double epsilon) {
  check_same(recovered, truth, "bone_length_loss");
  if (bones.empty()) return at::zeros({}, recovered.options());
  const Tensor diff = bone_lengths(recovered, bones, epsilon) - bone_lengths(truth, bones, epsilon).detach();
  return (diff * diff).mean();
}

LossTerms joint_loss(const Tensor& composed, const Tensor& target, const Tensor& mask, const BoneList& bones,
                     const Unnormalise& unnormalise, const LossOptions& options) {
  if (options.reconstruction_weight() < 0 || options.bone_weight() < 0)
    throw ArgumentError("joint_loss: loss weights must be non-negative");
  LossTerms terms;
  terms.reconstruction = reconstruction_loss(composed, target, mask, options.normalisation());
  if (options.bone_weight() > 0 && !bones.empty()) {
    if (!unnormalise) throw ArgumentError("joint_loss: a bone term needs an un-normalising function");
    terms.bone = bone_length_loss(unnormalise(composed), unnormalise(target), bones, options.length_epsilon());
  } else {
    terms.bone = at::zeros({}, composed.options());
  }
  terms.total = options.reconstruction_weight() * terms.reconstruction + options.bone_weight() * terms.bone;
  return terms;
}

}  // namespace ban::nn
