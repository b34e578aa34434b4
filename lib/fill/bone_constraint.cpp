#include "ban/fill/bone_constraint.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "ban/error.hpp"
#include "../util/check.hpp"

namespace ban {

namespace {

double distance(const Motion& m, std::size_t f, std::size_t a, std::size_t b) {
  double d2 = 0.0;
  for (int k = 0; k < 3; ++k) {
    const double d = m.at(f, b, k) - m.at(f, a, k);
    d2 += d * d;
  }
  return std::sqrt(d2);
}

// Standard deviation of `lengths` over their median (0 for fewer than 2).
double relative_spread(const std::vector<double>& lengths, double median) {
  if (lengths.size() < 2 || !(median > 0.0)) return 0.0;
  double mean = 0.0, m2 = 0.0;
  for (double l : lengths) mean += l;
  mean /= static_cast<double>(lengths.size());
  for (double l : lengths) m2 += (l - mean) * (l - mean);
  return std::sqrt(m2 / static_cast<double>(lengths.size() - 1)) / median;
}

struct BoneTarget {
  double length = std::nan("");  // NaN: not constrained
  double spread = 0.0;           // standard deviation of the observed length (clip units)
};

// Median observed length per bone (NaN where observed in fewer than min_frames frames, or where
// the length varies by more than max_relative_spread: not a rigid bone), and its spread.
std::vector<BoneTarget> target_lengths(const Motion& damaged, std::size_t min_frames, double max_relative_spread) {
  std::vector<BoneTarget> out;
  for (const auto& [p, c] : damaged.skeleton.bones()) {
    std::vector<double> lengths;
    for (std::size_t f = 0; f < damaged.frames(); ++f) {
      const auto a = static_cast<std::size_t>(p), b = static_cast<std::size_t>(c);
      if (damaged.is_observed(f, a) && damaged.is_observed(f, b)) lengths.push_back(distance(damaged, f, a, b));
    }
    out.emplace_back();
    if (lengths.size() < std::max<std::size_t>(min_frames, 1)) continue;
    std::vector<double> sorted = lengths;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    const double median = sorted[sorted.size() / 2];
    const double spread = relative_spread(lengths, median);
    if (spread > max_relative_spread) continue;
    out.back() = {median, spread * median};
  }
  return out;
}

}  // namespace

std::size_t constrain_bone_lengths(const Motion& damaged, Motion& filled, const BoneConstraintOptions& o,
                                   const std::vector<double>* expected) {
  if (filled.frames() != damaged.frames() || filled.joints() != damaged.joints()) {
    throw ArgumentError("bone constraint: the filled clip has another shape", damaged.source);
  }
  const std::size_t J = damaged.joints();
  const bool per_gap = o.min_error_over_spread > 0.0;
  if (per_gap && (!expected || expected->size() != damaged.frames() * J))
    throw ArgumentError("bone constraint: the per-gap rule needs an expected error per sample", damaged.source);
  const std::vector<BoneTarget> target = target_lengths(damaged, o.min_frames, o.max_relative_spread);
  const auto& bones = damaged.skeleton.bones();
  // Whether the sample (f, j) of a bone with this spread may move.
  auto movable = [&](std::size_t f, std::size_t j, double spread) {
    if (damaged.is_observed(f, j)) return false;
    return !per_gap || (*expected)[f * J + j] > o.min_error_over_spread * spread;
  };
  std::size_t corrections = 0;
  for (std::size_t f = 0; f < damaged.frames(); ++f) {
    for (std::size_t it = 0; it < o.iterations; ++it) {
      for (std::size_t b = 0; b < bones.size(); ++b) {
        const auto p = static_cast<std::size_t>(bones[b].first), c = static_cast<std::size_t>(bones[b].second);
        if (std::isnan(target[b].length)) continue;
        const bool mp = movable(f, p, target[b].spread), mc = movable(f, c, target[b].spread);
        if (!mp && !mc) continue;
        const double d = distance(filled, f, p, c);
        if (!(d > 1e-12)) continue;
        // Move the filled end(s) along the bone so its length becomes the target.
        const double excess = o.stiffness * (d - target[b].length) / d;
        const double share_p = mp && mc ? 0.5 : (mp ? 1.0 : 0.0), share_c = 1.0 - share_p;
        for (int k = 0; k < 3; ++k) {
          const double v = filled.at(f, c, k) - filled.at(f, p, k);
          if (mp) filled.at(f, p, k) += share_p * excess * v;
          if (mc) filled.at(f, c, k) -= share_c * excess * v;
        }
        if (it == 0) ++corrections;
      }
    }
  }
  return corrections;
}

BoneConstraintFiller::BoneConstraintFiller(std::shared_ptr<const GapFiller> inner, BoneConstraintOptions options)
    : inner_(std::move(inner)), options_(options) {
  BAN_CHECK(inner_, ArgumentError, "bone constraint: no filler");
  BAN_CHECK(options_.stiffness > 0.0 && options_.stiffness <= 1.0, ArgumentError,
            "bone constraint: stiffness must be in (0, 1], got {}", options_.stiffness);
  BAN_CHECK(options_.min_error_over_spread == 0.0, ArgumentError,
            "bone constraint: a filler has no expected errors for the per-gap rule (min_error_over_spread)");
}

Motion BoneConstraintFiller::fill(const Motion& damaged) const {
  Motion out = inner_->fill(damaged);
  (void)constrain_bone_lengths(damaged, out, options_);
  return out;
}

}  // namespace ban
