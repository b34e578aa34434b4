#include "ban/nn/pose_prior.hpp"

#include <ATen/ATen.h>
#include <torch/autograd.h>
#include <torch/linalg.h>

#include <algorithm>
#include <string>

#include "ban/error.hpp"

namespace ban::nn {

using torch::Tensor;

PosePrior fit_pose_prior(const Tensor& frames) {
  if (!frames.defined() || frames.dim() != 2 || frames.size(0) < 2 || frames.size(1) < 1)
    throw ArgumentError("fit_pose_prior: frames must be [N >= 2, D >= 1]");
  torch::NoGradGuard no_grad;
  const Tensor x = frames.to(torch::kFloat64);
  if (!torch::isfinite(x).all().item<bool>()) throw ArgumentError("fit_pose_prior: frames must be finite");
  PosePrior p;
  p.mean = x.mean(0);
  const Tensor c = x - p.mean;
  p.cov = c.t().mm(c) / static_cast<double>(x.size(0) - 1);
  return p;
}

namespace {

// [D, D] kBool: the coordinate pairs that belong to different joints (coordinates in threes).
Tensor across_joints(int64_t D) {
  const Tensor joint = torch::arange(D, torch::kLong).div(3, "floor");
  return joint.view({-1, 1}).ne(joint.view({1, -1}));
}

}  // namespace

std::vector<int64_t> decouple_unbounded_joints(PosePrior& prior, double factor) {
  if (!prior.cov.defined() || prior.cov.dim() != 2 || prior.cov.size(0) % 3 != 0 || !(factor > 0))
    throw ArgumentError("decouple_unbounded_joints: the prior must have 3 x joints coordinates and factor > 0");
  torch::NoGradGuard no_grad;
  const int64_t D = prior.cov.size(0);
  const Tensor spread = prior.cov.diagonal().view({D / 3, 3}).sum(1).clamp_min(0).sqrt();
  const Tensor unbounded = spread.gt(factor * spread.median().item<double>());  // [J]
  const Tensor coordinate = unbounded.repeat_interleave(3);                     // [D]
  const Tensor cut = across_joints(D).logical_and(coordinate.view({-1, 1}).logical_or(coordinate.view({1, -1})));
  prior.cov = prior.cov.masked_fill(cut, 0.0);
  const Tensor joints = unbounded.nonzero().view(-1);
  return {joints.data_ptr<int64_t>(), joints.data_ptr<int64_t>() + joints.numel()};
}

namespace {

void check_prior(const Tensor& x, const Tensor& mask, const PosePrior& prior) {
  if (!x.defined() || !mask.defined() || x.dim() < 1 || mask.sizes() != x.sizes())
    throw ArgumentError("pose_prior_fill: x and mask must have the same shape [..., D]");
  const int64_t D = x.size(-1);
  if (!prior.mean.defined() || !prior.cov.defined() || prior.mean.dim() != 1 || prior.mean.size(0) != D ||
      prior.cov.dim() != 2 || prior.cov.size(0) != D || prior.cov.size(1) != D)
    throw ArgumentError("pose_prior_fill: the prior must have mean [" + std::to_string(D) + "] and cov [" +
                        std::to_string(D) + ", " + std::to_string(D) + "]");
}

// The conditional mean of the rows `rows` of centred X (all with observed pattern `pattern`)
// at their missing coordinates, into fill (centred).
void fill_pattern(const Tensor& X, const Tensor& pattern, const Tensor& rows, const Tensor& cov, double ridge,
                  Tensor& fill) {
  const Tensor o = pattern.nonzero().view({-1});
  const Tensor m = pattern.logical_not().nonzero().view({-1});
  if (o.numel() == 0 || m.numel() == 0) return;  // nothing observed: the mean (0 centred)
  Tensor Soo = cov.index_select(0, o).index_select(1, o);
  Soo.diagonal().add_(ridge);
  const auto [L, info] = torch::linalg_cholesky_ex(Soo);
  if (info.item<int64_t>() != 0)
    throw ArgumentError("pose_prior_fill: the prior's covariance is not positive semi-definite");
  const Tensor Xo = X.index_select(0, rows).index_select(1, o);           // [n, |o|]
  const Tensor Z = torch::cholesky_solve(Xo.t(), L);                      // [|o|, n]
  const Tensor Fm = cov.index_select(0, m).index_select(1, o).mm(Z).t();  // [n, |m|]
  fill.index_put_({rows.view({-1, 1}), m.view({1, -1})}, Fm);
}

double ridge_of(const Tensor& cov) { return kPosePriorRidge * std::max(cov.diagonal().mean().item<double>(), 1e-12); }

}  // namespace

bool pose_prior_positive_definite(const PosePrior& prior) {
  torch::NoGradGuard no_grad;
  const Tensor cov = prior.cov.to(torch::kFloat64);
  Tensor a = cov.clone();
  a.diagonal().add_(ridge_of(cov));
  return std::get<1>(torch::linalg_cholesky_ex(a)).item<int64_t>() == 0;
}

namespace {

// The conditional mean at every missing entry.
Tensor conditional_fill(const Tensor& x, const Tensor& mask, const PosePrior& prior) {
  check_prior(x, mask, prior);
  torch::NoGradGuard no_grad;
  const int64_t D = x.size(-1);
  const Tensor observed = mask.reshape({-1, D}).ne(0);
  const Tensor rows = observed.logical_not().any(1).nonzero().view({-1});
  if (rows.numel() == 0) return x.clone();
  const Tensor mean = prior.mean.to(torch::kFloat64);
  const Tensor cov = prior.cov.to(torch::kFloat64);
  const double ridge = ridge_of(cov);
  const Tensor X = x.reshape({-1, D}).index_select(0, rows).to(torch::kFloat64) - mean;  // damaged rows, centred
  Tensor fill = torch::zeros_like(X);
  const auto unique = at::unique_dim(observed.index_select(0, rows).to(torch::kUInt8), 0, true, true);
  const Tensor patterns = std::get<0>(unique).to(torch::kBool);
  const Tensor inverse = std::get<1>(unique);
  const Tensor order = inverse.argsort();
  const Tensor counts = inverse.bincount(/*weights=*/{}, patterns.size(0));
  const auto* count = counts.data_ptr<int64_t>();
  for (int64_t p = 0, begin = 0; p < patterns.size(0); begin += count[p], ++p) {
    fill_pattern(X, patterns[p], order.slice(0, begin, begin + count[p]), cov, ridge, fill);
  }
  Tensor out = x.reshape({-1, D}).clone();
  const Tensor damaged = out.index_select(0, rows);
  out.index_copy_(0, rows, torch::where(observed.index_select(0, rows), damaged, (fill + mean).to(x.scalar_type())));
  return out.view(x.sizes());
}

// [D] kBool: the coordinates of joints with zero covariance with every coordinate outside the joint.
Tensor independent_coordinates(const Tensor& cov) {
  const int64_t D = cov.size(0);
  if (D % 3 != 0) throw ArgumentError("pose_prior_fill: a fallback needs 3 x joints coordinates");
  const Tensor coupled = cov.ne(0).logical_and(across_joints(D)).any(1).view({D / 3, 3}).any(1);  // per joint
  return coupled.logical_not().repeat_interleave(3);
}

}  // namespace

Tensor pose_prior_fill(const Tensor& x, const Tensor& mask, const PosePrior& prior, const Tensor& fallback) {
  Tensor out = conditional_fill(x, mask, prior);
  if (!fallback.defined()) return out;
  if (fallback.sizes() != x.sizes()) throw ArgumentError("pose_prior_fill: the fallback must have x's shape");
  torch::NoGradGuard no_grad;
  const Tensor use = independent_coordinates(prior.cov).logical_and(mask.ne(0).logical_not());
  return torch::where(use, fallback.to(out.scalar_type()), out);
}

}  // namespace ban::nn
