#include "batch_sampler.hpp"

#include <torch/torch.h>

#include <cmath>
#include <random>

#include "ban/masking_tensor.hpp"

namespace ban::train_detail {

using torch::Tensor;

namespace {

// A uniform double in [0, 1) from the top 53 bits.
double unit(std::uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

}  // namespace

std::vector<int64_t> mirror_permutation(const Skeleton& s) {
  const std::vector<std::size_t> m = mirror_joints(s);  // ban/skeleton.hpp
  return std::vector<int64_t>(m.begin(), m.end());
}

Tensor window_mask(const MaskProtocol& protocol, int64_t frames, int64_t T, int64_t J, double fps, std::uint64_t seed,
                   int64_t joint) {
  Tensor m;
  if (protocol.kind == MaskProtocol::Kind::LongGap) {
    m = to_tensor(long_gap_mask(frames, J, LongGapMaskOptions().seconds(protocol.seconds).fps(fps).joint(joint), seed));
  } else {
    m = to_tensor(random_joint_mask(frames, J, RandomJointMaskOptions().ratio(protocol.ratio).fps(fps), seed));
  }
  if (frames == T) return m;
  Tensor full = torch::ones({T, J}, torch::kBool);
  full.slice(0, 0, frames).copy_(m);
  return full;
}

MaskProtocol training_protocol(std::uint64_t seed, int64_t frames, double fps) {
  std::mt19937_64 rng(seed);
  const double u = unit(rng());
  const double v = unit(rng());
  MaskProtocol p;
  const double seconds = 0.5 + 1.5 * v;
  if (u < 0.5 && std::lround(seconds * fps) < frames) {
    p.kind = MaskProtocol::Kind::LongGap;
    p.seconds = seconds;
  } else {
    p.kind = MaskProtocol::Kind::RandomJoints;
    p.ratio = 0.1 + 0.3 * v;
  }
  return p;
}

std::array<float, 9> random_rotation(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  auto u = [&] { return unit(rng()); };
  const double u1 = u(), u2 = 2 * M_PI * u(), u3 = 2 * M_PI * u();
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  const double w = a * std::sin(u2), x = a * std::cos(u2), y = b * std::sin(u3), z = b * std::cos(u3);
  return {static_cast<float>(1 - 2 * (y * y + z * z)), static_cast<float>(2 * (x * y - z * w)),
          static_cast<float>(2 * (x * z + y * w)),     static_cast<float>(2 * (x * y + z * w)),
          static_cast<float>(1 - 2 * (x * x + z * z)), static_cast<float>(2 * (y * z - x * w)),
          static_cast<float>(2 * (x * z - y * w)),     static_cast<float>(2 * (y * z + x * w)),
          static_cast<float>(1 - 2 * (x * x + y * y))};
}

Tensor expand3(const Tensor& m, int64_t J) {
  return m.unsqueeze(-1).expand({m.size(0), m.size(1), J, 3}).reshape({m.size(0), m.size(1), 3 * J});
}

std::uint64_t window_seed(std::uint64_t seed, int64_t step, int64_t slot) {
  return mix(seed ^ 0x5EED, mix(static_cast<std::uint64_t>(step), static_cast<std::uint64_t>(slot)));
}

WindowDraw draw_window(const BatchOptions& o, std::uint64_t s, int64_t frames, int64_t T, int64_t J,
                       const std::vector<std::size_t>& extremities,
                       const std::vector<std::vector<std::size_t>>& limbs) {
  int64_t joint = -1;
  if (!extremities.empty() && unit(mix(s, 0xE7)) < o.extremity_share()) {
    joint = static_cast<int64_t>(extremities[static_cast<std::size_t>(mix(s, 0xE8) % extremities.size())]);
  }
  const MaskProtocol protocol = training_protocol(s, frames, o.fps());
  const std::vector<std::size_t>* limb = nullptr;
  if (protocol.kind == MaskProtocol::Kind::LongGap && !limbs.empty() && unit(mix(s, 0x11B)) < o.limb_share()) {
    limb = &limbs[static_cast<std::size_t>(mix(s, 0x11C) % limbs.size())];
    joint = static_cast<int64_t>(limb->front());
  }
  WindowDraw d;
  d.mask = window_mask(protocol, frames, T, J, o.fps(), s + 1, joint);
  if (limb) {  // the whole limb over the first joint's frames
    for (std::size_t k = 1; k < limb->size(); ++k)
      d.mask.select(1, static_cast<int64_t>((*limb)[k])).copy_(d.mask.select(1, joint));
  }
  d.mirrored = o.mirror() && (s >> 7) % 2 == 1;
  if (unit(mix(s, 0x207)) < o.rotate_probability()) d.rotation = random_rotation(mix(s, 0x208));
  return d;
}

BatchSampler::BatchSampler(const MotionWindows& windows, const Skeleton& skeleton, const Normaliser& normaliser,
                           ShardSampler sampler, BatchOptions options)
    : windows_(windows),
      sampler_(std::move(sampler)),
      options_(options),
      T_(windows.window()),
      J_(static_cast<int64_t>(skeleton.size())),
      extremities_(extremity_joints(skeleton)),  // ban/masking.hpp
      limbs_(limb_chains(skeleton)),
      mirror_index_(torch::tensor(mirror_permutation(skeleton), torch::kLong)),
      mean_(normaliser.mean().to(torch::kFloat32).reshape({1, 1, 3 * J_})),
      scale_(static_cast<float>(normaliser.scale())) {}

Tensor BatchSampler::local(const Tensor& x) const { return x * scale_ + mean_; }

Tensor BatchSampler::normalised(const Tensor& p) const { return (p.view({-1, T_, 3 * J_}) - mean_) / scale_; }

void BatchSampler::rotate(Tensor& x, const std::vector<int64_t>& which, const std::vector<Tensor>& rotations) const {
  // About the root (the local frame's origin): un-normalise, p -> R p, normalise.
  const Tensor ti = torch::tensor(which, torch::kLong);
  const Tensor R = torch::stack(rotations);  // [n, 3, 3]
  const Tensor p = torch::bmm(local(x.index_select(0, ti)).view({-1, T_ * J_, 3}), R.transpose(1, 2));
  x.index_copy_(0, ti, normalised(p));
}

void BatchSampler::mirror(Tensor& x, Tensor& observed, const std::vector<int64_t>& which) const {
  // In the local frame: x -> -x and swap left/right joints (un-normalise first, as the mean
  // pose is not symmetric).
  const Tensor fi = torch::tensor(which, torch::kLong);
  Tensor p = local(x.index_select(0, fi)).view({-1, T_, J_, 3}).index_select(2, mirror_index_);
  p.select(3, 0).neg_();
  x.index_copy_(0, fi, normalised(p));
  observed.index_copy_(0, fi, observed.index_select(0, fi).index_select(2, mirror_index_));
}

TrainBatch BatchSampler::batch(int64_t step) const {
  const BatchPlan plan = sampler_.plan(step);
  const Tensor index = torch::tensor(plan.windows, torch::kLong);
  TrainBatch out;
  out.x = windows_.data().index_select(0, index);
  out.observed = windows_.observed().index_select(0, index);
  std::vector<Tensor> masks, rotations;
  std::vector<int64_t> flip, turned;
  for (std::size_t b = 0; b < plan.windows.size(); ++b) {
    const auto& w = windows_.windows()[static_cast<std::size_t>(plan.windows[b])];
    const WindowDraw d = draw_window(options_, window_seed(options_.seed(), step, plan.slots[b]), w.frames, T_, J_,
                                     extremities_, limbs_);
    masks.push_back(d.mask);
    if (d.mirrored) flip.push_back(static_cast<int64_t>(b));
    if (d.rotation) {
      turned.push_back(static_cast<int64_t>(b));
      rotations.push_back(torch::tensor(std::vector<float>(d.rotation->begin(), d.rotation->end())).view({3, 3}));
    }
  }
  if (!turned.empty()) rotate(out.x, turned, rotations);
  if (!flip.empty()) mirror(out.x, out.observed, flip);
  out.keep = torch::stack(masks) & out.observed;
  out.input_mask = expand3(out.keep, J_).to(torch::kFloat32);
  out.loss_mask = expand3(out.keep | ~out.observed, J_).to(torch::kFloat32);
  return out;
}

}  // namespace ban::train_detail
