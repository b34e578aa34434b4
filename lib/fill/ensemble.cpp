#include "ban/fill/ensemble.hpp"

#include <numeric>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>

#include "../util/parallel.hpp"
#include "ban/error.hpp"
#include "ban/fill/gap_policy.hpp"
#include "ban/fill/interpolate.hpp"
#include "ban/fill/rigid_body.hpp"
#include "ban/marker_tree.hpp"
#include "../util/check.hpp"

namespace ban {

namespace ensemble_detail {

// Per joint, which frames a probe may not touch (missing, or already a probe), with prefix sums
// so a candidate place is checked in O(1).
class ProbePlanner {
 public:
  ProbePlanner(const Motion& m) : F_(m.frames()), blocked_(m.joints()), prefix_(m.joints()) {
    for (std::size_t j = 0; j < m.joints(); ++j) {
      blocked_[j].resize(F_);
      for (std::size_t f = 0; f < F_; ++f) blocked_[j][f] = !m.is_observed(f, j);
      rebuild(j);
    }
  }
  // Frames [a, b) of joint j are free (inside the clip, nothing blocked).
  bool free(std::size_t j, std::ptrdiff_t a, std::ptrdiff_t b) const {
    if (a < 0 || b > static_cast<std::ptrdiff_t>(F_) || a >= b) return false;
    return prefix_[j][static_cast<std::size_t>(b)] == prefix_[j][static_cast<std::size_t>(a)];
  }
  void block(const Interval& p) {
    for (std::size_t f = p.first; f < p.first + p.length; ++f) blocked_[p.joint][f] = 1;
    rebuild(p.joint);
  }
  // The nearest place for a probe of `length` frames with `guard` free frames on both sides,
  // searching away from [first, first + gap) in direction dir (-1 before, +1 after).
  bool place(std::size_t j, std::size_t first, std::size_t gap, std::size_t length, std::size_t guard, int dir,
             Interval& out) const {
    const auto L = static_cast<std::ptrdiff_t>(length), g = static_cast<std::ptrdiff_t>(guard);
    if (dir < 0) {
      for (std::ptrdiff_t p = static_cast<std::ptrdiff_t>(first) - g - L; p - g >= 0; --p) {
        if (free(j, p - g, p + L + g)) return out = {j, static_cast<std::size_t>(p), length}, true;
      }
    } else {
      for (std::ptrdiff_t p = static_cast<std::ptrdiff_t>(first + gap) + g;
           p + L + g <= static_cast<std::ptrdiff_t>(F_); ++p) {
        if (free(j, p - g, p + L + g)) return out = {j, static_cast<std::size_t>(p), length}, true;
      }
    }
    return false;
  }
  // The place for a probe of `length` frames on joint j, with `guard` free frames on both sides
  // (or up to the clip's start or end), whose start is nearest to `start`.
  bool place_near(std::size_t j, std::size_t start, std::size_t length, std::size_t guard, Interval& out) const {
    const auto L = static_cast<std::ptrdiff_t>(length), g = static_cast<std::ptrdiff_t>(guard);
    const auto s = static_cast<std::ptrdiff_t>(start), F = static_cast<std::ptrdiff_t>(F_);
    for (std::ptrdiff_t d = 0; d <= F; ++d) {
      for (std::ptrdiff_t p : {s - d, s + d}) {
        if (p < 0 || p + L > F) continue;
        if (free(j, std::max<std::ptrdiff_t>(0, p - g), std::min(F, p + L + g)))
          return out = {j, static_cast<std::size_t>(p), length}, true;
      }
    }
    return false;
  }

 private:
  void rebuild(std::size_t j) {
    prefix_[j].assign(F_ + 1, 0);
    for (std::size_t f = 0; f < F_; ++f) prefix_[j][f + 1] = prefix_[j][f] + blocked_[j][f];
  }
  std::size_t F_;
  std::vector<std::vector<std::uint8_t>> blocked_;
  std::vector<std::vector<std::size_t>> prefix_;
};

// Metres per unit of the clip's positions; 0 when unknown.
double clip_metres(const Motion& m) {
  if (m.unit == Unit::File) return m.file_unit_metres;
  return metres_per(m.unit);
}

// Squared-error sums of each member over a set of probes, the probe frames, and per member the
// frames it filled (a partial member may leave some unfilled: they do not count for it).
struct ProbeScore {
  std::vector<double> sse;
  std::vector<std::size_t> filled;
  std::size_t frames = 0;
  void add(const std::vector<Motion>& probe_fills, const Motion& truth, const Interval& p) {
    if (sse.empty()) sse.assign(probe_fills.size(), 0.0), filled.assign(probe_fills.size(), 0);
    for (std::size_t k = 0; k < probe_fills.size(); ++k) {
      for (std::size_t f = p.first; f < p.first + p.length; ++f) {
        if (!probe_fills[k].is_observed(f, p.joint)) continue;
        for (int a = 0; a < 3; ++a) {
          const double d = probe_fills[k].at(f, p.joint, a) - truth.at(f, p.joint, a);
          sse[k] += d * d;
        }
        ++filled[k];
      }
    }
    frames += p.length;
  }
  void add(const ProbeScore& other) {
    if (other.frames == 0) return;
    if (sse.empty()) sse.assign(other.sse.size(), 0.0), filled.assign(other.sse.size(), 0);
    for (std::size_t k = 0; k < sse.size(); ++k) sse[k] += other.sse[k], filled[k] += other.filled[k];
    frames += other.frames;
  }
  std::vector<double> rmse() const {  // NaN for a member that filled none of the probe frames
    std::vector<double> r(sse.size(), std::numeric_limits<double>::quiet_NaN());
    for (std::size_t k = 0; k < sse.size(); ++k)
      if (filled[k] > 0) r[k] = std::sqrt(sse[k] / (3.0 * static_cast<double>(filled[k])));
    return r;
  }
};

// Inverse-squared-error weights over the members whose expected error is within keep_within of
// the best: 1 / (e² + floor²)^(power / 2), power 2 = inverse squares.
std::vector<double> inverse_square_weights(const std::vector<double>& expected, double floor, double keep_within,
                                           double power) {
  const double best = *std::min_element(expected.begin(), expected.end());
  std::vector<double> w(expected.size(), 0.0);
  double sum = 0.0;
  for (std::size_t k = 0; k < expected.size(); ++k) {
    if (!(expected[k] <= keep_within * best + floor)) continue;
    const double v = expected[k] * expected[k] + floor * floor;
    w[k] = power == 2.0 ? 1.0 / v : std::pow(v, -0.5 * power);
    sum += w[k];
  }
  for (double& v : w) v /= sum;
  return w;
}

// Scores of probes by length: the summed score of those whose length is in [lo, hi], in
// O(log n) (prefix sums over the probes sorted by length).
class ProbePool {
 public:
  void add(std::size_t length, const ProbeScore& score) { items_.emplace_back(length, score); }
  void build() {
    std::stable_sort(items_.begin(), items_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    prefix_.assign(1, ProbeScore{});
    for (const auto& [length, score] : items_) {
      ProbeScore next = prefix_.back();
      next.add(score);
      prefix_.push_back(std::move(next));
    }
  }
  ProbeScore within(double lo, double hi) const {
    const auto a = std::lower_bound(items_.begin(), items_.end(), lo,
                                    [](const auto& item, double v) { return static_cast<double>(item.first) < v; });
    const auto b = std::upper_bound(items_.begin(), items_.end(), hi,
                                    [](double v, const auto& item) { return v < static_cast<double>(item.first); });
    ProbeScore out;
    if (b <= a) return out;
    const ProbeScore &upper = prefix_[static_cast<std::size_t>(b - items_.begin())],
                     &lower = prefix_[static_cast<std::size_t>(a - items_.begin())];
    out.sse = upper.sse;
    out.filled = upper.filled;
    out.frames = upper.frames - lower.frames;
    for (std::size_t k = 0; k < out.sse.size() && k < lower.sse.size(); ++k)
      out.sse[k] -= lower.sse[k], out.filled[k] -= lower.filled[k];
    return out;
  }

 private:
  std::vector<std::pair<std::size_t, ProbeScore>> items_;
  std::vector<ProbeScore> prefix_;
};

// Probes for each gap: near it on its own joint, and where those do not fit, of its length on
// other joints (borrowed; filled in a second probed copy).
struct ProbePlan {
  std::vector<std::vector<Interval>> own, borrowed;
};

// What a plausible fill stays within (EnsembleOptions::plausible_speed, plausible_margin).
struct Limits {
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  double max_step = 0.0;  // the fastest observed frame-to-frame move of any joint
  // Per frame, the sum and count of the observed joints' positions (their centroid, which in a
  // gap frame leaves the gap's joint out); per joint, its reach: the farthest it is from the
  // centroid of the other observed joints of a frame (three or more), NaN if never measured;
  // body: the largest reach. Static joints (static_joints) are not part of the body: left out of
  // the centroids and never measured (a root pinned at the origin while the body runs away made
  // the body's reach metres, and the check moot).
  std::vector<std::array<double, 3>> sum;
  std::vector<std::size_t> count;
  std::vector<double> reach;
  double body = 0.0;
};

// Limits::sum, count, reach and body of `m`, without the joints whose `still` is finite.
void body_reach(const Motion& m, const std::vector<double>& still, Limits& l) {
  const std::size_t F = m.frames(), J = m.joints();
  l.sum.assign(F, {0.0, 0.0, 0.0});
  l.count.assign(F, 0);
  l.reach.assign(J, std::numeric_limits<double>::quiet_NaN());
  auto body = [&](std::size_t f, std::size_t j) { return m.is_observed(f, j) && !std::isfinite(still[j]); };
  for (std::size_t f = 0; f < F; ++f)
    for (std::size_t j = 0; j < J; ++j)
      if (body(f, j)) {
        ++l.count[f];
        for (int a = 0; a < 3; ++a) l.sum[f][static_cast<std::size_t>(a)] += m.at(f, j, a);
      }
  for (std::size_t f = 0; f < F; ++f) {
    if (l.count[f] < 4) continue;  // the joint and three others
    const double others = static_cast<double>(l.count[f] - 1);
    for (std::size_t j = 0; j < J; ++j) {
      if (!body(f, j)) continue;
      double d2 = 0.0;
      for (int a = 0; a < 3; ++a) {
        const double c = (l.sum[f][static_cast<std::size_t>(a)] - m.at(f, j, a)) / others;
        d2 += std::pow(m.at(f, j, a) - c, 2);
      }
      const double d = std::sqrt(d2);
      if (std::isnan(l.reach[j]) || d > l.reach[j]) l.reach[j] = d;
    }
  }
  for (double r : l.reach)
    if (std::isfinite(r)) l.body = std::max(l.body, r);
}

// The plausibility limits of `m` (the box grown by `margin` of its size), with the body reach of
// its moving joints (`still` finite = a static joint).
Limits clip_limits(const Motion& m, double margin, const std::vector<double>& still) {
  Limits l;
  for (int a = 0; a < 3; ++a) l.lo[a] = INFINITY, l.hi[a] = -INFINITY;
  const std::size_t J = m.joints();
  for (std::size_t f = 0; f < m.frames(); ++f) {
    for (std::size_t j = 0; j < J; ++j) {
      if (!m.is_observed(f, j)) continue;
      double step = 0.0;
      for (int a = 0; a < 3; ++a) {
        l.lo[a] = std::min(l.lo[a], m.at(f, j, a)), l.hi[a] = std::max(l.hi[a], m.at(f, j, a));
        if (f > 0 && m.is_observed(f - 1, j)) step += std::pow(m.at(f, j, a) - m.at(f - 1, j, a), 2);
      }
      l.max_step = std::max(l.max_step, std::sqrt(step));
    }
  }
  double size = 0.0;
  for (int a = 0; a < 3; ++a) size = std::max(size, l.hi[a] - l.lo[a]);
  for (int a = 0; a < 3; ++a) l.lo[a] -= margin * size, l.hi[a] += margin * size;
  body_reach(m, still, l);
  return l;
}

// Whether `fill` puts `joint` at frame f (a gap frame) farther from the centroid of the frame's
// observed joints than its reach grown by `margin` of itself and of the body's (a joint left
// behind while the body runs on, or thrown off it). Not checked with fewer than three observed
// joints in the frame or an unmeasured reach.
bool beyond_reach(const Motion& fill, std::size_t f, std::size_t joint, const Limits& l, double margin) {
  if (l.count[f] < 3 || !std::isfinite(l.reach[joint])) return false;
  double d2 = 0.0;
  for (int a = 0; a < 3; ++a)
    d2 += std::pow(fill.at(f, joint, a) - l.sum[f][static_cast<std::size_t>(a)] / static_cast<double>(l.count[f]), 2);
  return std::sqrt(d2) > (1.0 + margin) * l.reach[joint] + margin * l.body;
}

// All the weight on the member with the lowest expected error (the first of equals).
std::vector<double> pick_best_weights(const std::vector<double>& expected) {
  std::size_t best = 0;
  for (std::size_t k = 1; k < expected.size(); ++k)
    if (expected[k] < expected[best] || !(expected[best] == expected[best])) best = k;
  std::vector<double> w(expected.size(), 0.0);
  w[best] = 1.0;
  return w;
}

// `damaged` with the probes hidden too (NaN, not observed).
Motion hidden(const Motion& damaged, const std::vector<std::vector<Interval>>& probes) {
  Motion probed = damaged;
  for (const auto& list : probes) {
    for (const Interval& p : list) {
      for (std::size_t f = p.first; f < p.first + p.length; ++f) {
        probed.observed[f * damaged.joints() + p.joint] = 0;
        for (int a = 0; a < 3; ++a) probed.at(f, p.joint, a) = std::numeric_limits<double>::quiet_NaN();
      }
    }
  }
  return probed;
}

Motion checked_fill(const EnsembleMember& member, const Motion& clip, const Motion& damaged) {
  Motion filled = member.filler->fill(clip);
  if (filled.frames() != damaged.frames() || filled.joints() != damaged.joints()) {
    throw InternalError("ensemble member '" + member.name + "' returned a clip of another shape", damaged.source);
  }
  if (!member.partial && filled.observed_count() != filled.observed.size()) {
    throw InternalError("ensemble member '" + member.name + "' left samples missing (mark it partial)", damaged.source);
  }
  return filled;
}

// Per member, the gap's frames (offsets from gap.first) where its fill is implausible.
using FrameFlags = std::vector<std::vector<std::uint8_t>>;

// The weighted median of values[k] over the members with weight w[k] > 0 (the lower one at a tie).
double weighted_median(std::vector<std::pair<double, double>>& value_weight) {
  std::sort(value_weight.begin(), value_weight.end());
  double total = 0.0;
  for (const auto& [v, w] : value_weight) total += w;
  double run = 0.0;
  for (const auto& [v, w] : value_weight) {
    run += w;
    if (run >= 0.5 * total) return v;
  }
  return value_weight.back().first;
}

// Per member, whether its fill of the gap dissents from the members' median (per frame and
// coordinate, each member weighted by the inverse square of its prior error for the gap, so that
// the median is what the members expected to be good at this length agree on) by more than
// `factor` times the larger of its own expected error and the lowest prior error (the median
// itself may be off by that much). Only a member with at least half of the gap's weight can
// dissent (the others change the mean little, and several similar ones, the splines, would
// outvote a right one); one with more than half the median's weight never does. Frames a
// member left missing or filled implausibly do not count.
std::vector<bool> dissenting(const EnsembleGap& g, const std::vector<Motion>& fills, const FrameFlags& bad,
                             const std::vector<double>& prior, double factor) {
  const std::size_t K = fills.size();
  std::vector<double> w(K), sq(K, 0.0), n(K, 0.0);
  double total = 0.0;
  for (std::size_t k = 0; k < K; ++k) total += (w[k] = 1.0 / (prior[k] * prior[k]));
  const double lowest_prior = *std::min_element(prior.begin(), prior.end());
  std::vector<std::pair<double, double>> vw;
  for (std::size_t i = 0; i < g.frames; ++i) {
    const std::size_t f = g.first + i;
    auto counts = [&](std::size_t k) { return fills[k].is_observed(f, g.joint) && !bad[k][i]; };
    for (int a = 0; a < 3; ++a) {
      vw.clear();
      for (std::size_t k = 0; k < K; ++k)
        if (counts(k)) vw.emplace_back(fills[k].at(f, g.joint, a), w[k]);
      if (vw.size() < 3) break;  // two members: no majority to dissent from
      const double median = weighted_median(vw);
      for (std::size_t k = 0; k < K; ++k) {
        if (!counts(k)) continue;
        sq[k] += std::pow(fills[k].at(f, g.joint, a) - median, 2);
        n[k] += a == 0 ? 1.0 : 0.0;
      }
    }
  }
  std::vector<bool> out(K, false);
  for (std::size_t k = 0; k < K; ++k) {
    if (!(n[k] > 0.0) || w[k] > 0.5 * total) continue;
    const double rms = std::sqrt(sq[k] / (3.0 * n[k]));  // per coordinate, as the expected errors
    out[k] = rms > factor * std::max(g.expected_rmse[k], lowest_prior);
  }
  return out;
}

// The gap's weights for frame f: `weights` when every weighted member filled it plausibly; else
// weights over the members that did (`weigh` of the expected errors with the others at +inf);
// when none did plausibly, over those that filled it at all.
template <typename Weigh>
std::vector<double> frame_weights(const EnsembleGap& g, std::size_t f, const std::vector<Motion>& fills,
                                  const FrameFlags& bad, Weigh weigh) {
  auto usable = [&](std::size_t k) { return fills[k].is_observed(f, g.joint) && !bad[k][f - g.first]; };
  bool all_weighted = true;  // the common case: every weighted member filled the frame plausibly
  for (std::size_t k = 0; k < fills.size() && all_weighted; ++k) all_weighted = !(g.weights[k] > 0.0) || usable(k);
  if (all_weighted) return g.weights;
  std::vector<double> expected = g.expected_rmse, filled = g.expected_rmse;
  bool any = false;
  for (std::size_t k = 0; k < fills.size(); ++k) {
    if (!fills[k].is_observed(f, g.joint)) filled[k] = std::numeric_limits<double>::infinity();
    if (usable(k))
      any = true;
    else
      expected[k] = std::numeric_limits<double>::infinity();
  }
  return weigh(any ? expected : filled);
}

// The gap's samples in `out`: the members' fills weighted (per frame, over the members that
// filled it plausibly), marked observed. Returns each member's weight averaged over the frames.
template <typename Weigh>
std::vector<double> blend_gap(const EnsembleGap& gap, const std::vector<Motion>& fills, const FrameFlags& bad,
                              Weigh weigh, Motion& out) {
  std::vector<double> mean(fills.size(), 0.0);
  for (std::size_t f = gap.first; f < gap.first + gap.frames; ++f) {
    const std::vector<double> weights = frame_weights(gap, f, fills, bad, weigh);
    for (std::size_t k = 0; k < fills.size(); ++k) mean[k] += weights[k];
    for (int a = 0; a < 3; ++a) {
      double v = 0.0;
      for (std::size_t k = 0; k < fills.size(); ++k) {
        if (weights[k] > 0.0) v += weights[k] * fills[k].at(f, gap.joint, a);
      }
      out.at(f, gap.joint, a) = v;
    }
    out.observed[f * out.joints() + gap.joint] = 1;
  }
  for (double& w : mean) w /= static_cast<double>(gap.frames);
  return mean;
}

// Per joint, the RMS distance of its observed positions from their mean when every one lies
// within `tolerance` of that mean on each axis, it is observed in one second's worth of frames at
// least, and its first and last observed frames are half the clip apart (a static joint,
// EnsembleOptions::static_metres); NaN otherwise.
std::vector<double> static_joints(const Motion& m, double tolerance) {
  const std::size_t F = m.frames(), J = m.joints();
  std::vector<double> out(J, std::numeric_limits<double>::quiet_NaN());
  if (!(tolerance > 0.0)) return out;
  for (std::size_t j = 0; j < J; ++j) {
    std::size_t n = 0, first = F, last = 0;
    double mean[3] = {0, 0, 0};
    for (std::size_t f = 0; f < F; ++f)
      if (m.is_observed(f, j)) {
        ++n;
        first = std::min(first, f), last = f;
        for (int a = 0; a < 3; ++a) mean[a] += m.at(f, j, a);
      }
    if (n == 0 || static_cast<double>(n) < m.fps || 2 * (last - first) < F) continue;
    for (double& v : mean) v /= static_cast<double>(n);
    double worst = 0.0, sum = 0.0;
    for (std::size_t f = 0; f < F; ++f)
      if (m.is_observed(f, j))
        for (int a = 0; a < 3; ++a) {
          const double d = m.at(f, j, a) - mean[a];
          worst = std::max(worst, std::abs(d));
          sum += d * d;
        }
    if (worst <= tolerance) out[j] = std::sqrt(sum / static_cast<double>(n));
  }
  return out;
}

// The gap's samples of `from` into `out`, marked observed.
void copy_gap(const Interval& gap, const Motion& from, Motion& out) {
  for (std::size_t f = gap.first; f < gap.first + gap.length; ++f) {
    for (int a = 0; a < 3; ++a) out.at(f, gap.joint, a) = from.at(f, gap.joint, a);
    out.observed[f * out.joints() + gap.joint] = 1;
  }
}

// The gap's expected error (EnsembleGap::expected) into the gap's samples of `expected` (frames x joints).
void set_expected(const Interval& gap, const EnsembleGap& g, std::size_t joints, std::vector<double>& expected) {
  const double e = g.expected();
  for (std::size_t f = gap.first; f < gap.first + gap.length; ++f) expected[f * joints + gap.joint] = e;
}

}  // namespace ensemble_detail

using namespace ensemble_detail;

EnsembleFiller::EnsembleFiller(std::vector<EnsembleMember> members, EnsembleOptions options, std::string name)
    : members_(std::move(members)), options_(options), name_(std::move(name)) {
  BAN_CHECK(!members_.empty(), ArgumentError, "ensemble: at least one member is needed");
  for (const auto& m : members_) {
    BAN_CHECK(m.filler, ArgumentError, "ensemble: member '{}' has no filler", m.name);
    BAN_CHECK(m.prior_metres > 0.0 && std::isfinite(m.prior_metres) && m.prior_metres_per_second >= 0.0 &&
                  std::isfinite(m.prior_metres_per_second) && m.prior_metres_per_second_squared >= 0.0 &&
                  std::isfinite(m.prior_metres_per_second_squared),
              ArgumentError,
              "ensemble: member priors must be finite, positive at 0 s and not falling with the gap's length, got "
              "{} + {}/s + {}/s²",
              m.prior_metres, m.prior_metres_per_second, m.prior_metres_per_second_squared);
  }
  BAN_CHECK(!std::all_of(members_.begin(), members_.end(), [](const EnsembleMember& m) { return m.partial; }),
            ArgumentError, "ensemble: at least one member must fill every sample (not partial)");
  for (auto& m : members_)
    if (m.name.empty()) m.name = m.filler->name();
  const auto& o = options_;
  BAN_CHECK(o.guard_fraction >= 0 && o.min_guard_seconds >= 0 && o.floor_metres >= 0 && o.keep_within >= 1 &&
                o.min_probe_share >= 0 && o.min_probe_share <= 1 && o.prior_seconds >= 0 && o.plausible_speed >= 0 &&
                o.plausible_margin >= 0 && o.reach_margin >= 0 && o.consensus_factor >= 0 && o.static_metres >= 0 &&
                o.own_probe_power > 0 && std::isfinite(o.own_probe_power),
            ArgumentError,
            "ensemble: guard, floor, probe share, plausibility and static limits must be >= 0, keep_within >= 1, "
            "own_probe_power finite and > 0");
}

Motion EnsembleFiller::fill(const Motion& damaged) const { return fill(damaged, nullptr); }

ensemble_detail::FrameFlags EnsembleFiller::implausible(const Interval& gap, const std::vector<Motion>& fills,
                                                        const Limits& limits) const {
  const double speed = options_.plausible_speed * limits.max_step;
  const bool check_speed = options_.plausible_speed > 0 && limits.max_step > 0,
             check_box = options_.plausible_margin > 0, check_reach = options_.reach_margin > 0;
  FrameFlags bad(fills.size(), std::vector<std::uint8_t>(gap.length, 0));
  for (std::size_t k = 0; k < fills.size(); ++k) {
    const Motion& m = fills[k];
    for (std::size_t i = 0; i < gap.length; ++i) {
      const std::size_t f = gap.first + i;
      if (!m.is_observed(f, gap.joint)) continue;
      for (int a = 0; a < 3; ++a) {
        const double v = m.at(f, gap.joint, a);
        if (check_box && (v < limits.lo[a] || v > limits.hi[a])) bad[k][i] = 1;
      }
      if (check_reach && beyond_reach(m, f, gap.joint, limits, options_.reach_margin)) bad[k][i] = 1;
      // A step faster than any the clip shows: both of its frames (within the gap) are suspect.
      if (!check_speed || i + 1 >= gap.length || !m.is_observed(f + 1, gap.joint)) continue;
      double step = 0.0;
      for (int a = 0; a < 3; ++a) step += std::pow(m.at(f + 1, gap.joint, a) - m.at(f, gap.joint, a), 2);
      if (std::sqrt(step) > speed) bad[k][i] = bad[k][i + 1] = 1;
    }
  }
  return bad;
}

std::size_t EnsembleFiller::guard_frames(const Interval& gap, double fps) const {
  return static_cast<std::size_t>(
      std::ceil(std::max(options_.min_guard_seconds * fps, options_.guard_fraction * static_cast<double>(gap.length))));
}

ProbePlan EnsembleFiller::plan_probes(const Motion& damaged, const std::vector<Interval>& gaps) const {
  ProbePlanner planner(damaged);
  ProbePlan plan;
  plan.own.resize(gaps.size());
  plan.borrowed.resize(gaps.size());
  for (std::size_t round = 0; round < options_.probes_per_gap; ++round) {
    const int dir = round % 2 == 0 ? -1 : 1;
    for (std::size_t i = 0; i < gaps.size(); ++i) {
      const Interval& gap = gaps[i];
      if (gap.length >= damaged.frames()) continue;
      const std::size_t guard = guard_frames(gap, damaged.fps);
      // The gap's own length first, then halves down to min_probe_share of it.
      const double shortest = std::max(1.0, options_.min_probe_share * static_cast<double>(gap.length));
      Interval p;
      bool ok = false;
      for (std::size_t length = gap.length; static_cast<double>(length) >= shortest && !ok; length /= 2) {
        ok = planner.place(gap.joint, gap.first, gap.length, length, guard, dir, p) ||
             planner.place(gap.joint, gap.first, gap.length, length, guard, -dir, p);
      }
      if (!ok) continue;
      planner.block(p);
      plan.own[i].push_back(p);
    }
  }
  if (options_.borrow_probes) plan_borrowed(damaged, gaps, planner, plan);
  return plan;
}

// A probe's length is evidence for a gap's when it is within min_probe_share of it either way.
bool EnsembleFiller::comparable(std::size_t probe, std::size_t gap) const {
  const double share = std::max(options_.min_probe_share, 1e-9);
  return static_cast<double>(probe) >= share * static_cast<double>(gap) &&
         static_cast<double>(probe) * share <= static_cast<double>(gap);
}

void EnsembleFiller::plan_borrowed(const Motion& damaged, const std::vector<Interval>& gaps, ProbePlanner& planner,
                                   ProbePlan& plan) const {
  std::vector<Interval> planned;
  for (const auto& list : plan.own) planned.insert(planned.end(), list.begin(), list.end());
  std::vector<std::vector<std::size_t>> candidates(damaged.joints());
  std::vector<bool> ranked(damaged.joints(), false);
  for (std::size_t i = 0; i < gaps.size(); ++i) {
    const Interval& gap = gaps[i];
    std::size_t own = 0;
    for (const Interval& p : plan.own[i]) own += p.length;
    const bool evidence = static_cast<double>(own) >= options_.min_probe_share * static_cast<double>(gap.length) ||
                          std::any_of(planned.begin(), planned.end(),
                                      [&](const Interval& p) { return comparable(p.length, gap.length); });
    if (evidence || gap.length >= damaged.frames()) continue;
    if (!ranked[gap.joint]) {  // the joints that move most like it first: its donors, then the rest
      candidates[gap.joint] = rank_donors(damaged, gap.joint);
      for (std::size_t k = 0; k < damaged.joints(); ++k)
        if (k != gap.joint &&
            std::find(candidates[gap.joint].begin(), candidates[gap.joint].end(), k) == candidates[gap.joint].end())
          candidates[gap.joint].push_back(k);
      ranked[gap.joint] = true;
    }
    const std::size_t guard = guard_frames(gap, damaged.fps);
    const double shortest = std::max(1.0, options_.min_probe_share * static_cast<double>(gap.length));
    for (std::size_t k : candidates[gap.joint]) {
      if (plan.borrowed[i].size() >= options_.probes_per_gap) break;
      Interval p;
      bool ok = false;
      for (std::size_t length = gap.length; static_cast<double>(length) >= shortest && !ok; length /= 2)
        ok = planner.place_near(k, gap.first, length, guard, p);
      if (!ok) continue;
      planner.block(p);
      plan.borrowed[i].push_back(p);
      planned.push_back(p);
    }
  }
}

EnsembleGap EnsembleFiller::gap_weights(const Interval& gap, const ProbeScore* score, const std::string& source,
                                        double fps, double metres) const {
  const std::size_t K = members_.size();
  EnsembleGap g;
  g.joint = gap.joint;
  g.first = gap.first;
  g.frames = gap.length;
  g.source = source;
  const double n0 = options_.prior_seconds * fps;
  g.probe_frames = score ? score->frames : 0;
  g.probe_rmse = score ? score->rmse() : std::vector<double>(K, std::numeric_limits<double>::quiet_NaN());
  const double seconds = static_cast<double>(gap.length) / fps;
  for (std::size_t k = 0; k < K; ++k) {
    const double prior = members_[k].prior(seconds) / metres;
    // Geometric shrinkage: a slow clip's interpolation error of 2 mm on its probes must not be
    // pulled up to the centimetres its prior expects on average (the squared mean did that).
    const double n = score ? static_cast<double>(score->filled[k]) : 0.0;  // the frames it was scored on
    const double probe = std::max(g.probe_rmse[k], 1e-12);
    g.expected_rmse.push_back(n > 0 ? std::exp((n * std::log(probe) + n0 * std::log(prior)) / (n + n0)) : prior);
  }
  g.weights = weigh(g.expected_rmse, metres, source);
  return g;
}

EnsembleGap EnsembleFiller::static_gap(const Interval& gap, double rms) const {
  const std::size_t K = members_.size();
  EnsembleGap g;
  g.joint = gap.joint;
  g.first = gap.first;
  g.frames = gap.length;
  g.source = "static";
  g.probe_rmse.assign(K, std::numeric_limits<double>::quiet_NaN());
  g.expected_rmse.assign(K, rms);
  g.implausible_frames.assign(K, 0);
  g.dissenting.assign(K, false);
  g.weights.assign(K, 0.0);
  g.static_rms = rms;
  return g;
}

std::vector<double> EnsembleFiller::weigh(const std::vector<double>& expected, double metres,
                                          const std::string& source) const {
  if (options_.pick_best) return pick_best_weights(expected);
  const bool own_joint = source == "probes" || source == "joint";
  return inverse_square_weights(expected, options_.floor_metres / metres, options_.keep_within,
                                own_joint ? options_.own_probe_power : 2.0);
}

// Every member's fill of the probed copy, of the borrowed-probe copy (when there is one) and of
// the clip itself (unless single_pass), costliest members first, on options_.threads threads;
// a thread with no member left lends itself to a member that shares its work (the network's
// batches of windows: lib/util/work_sharing.hpp).
EnsembleFiller::Fills EnsembleFiller::fill_members(const Motion& damaged, const ProbePlan& plan) const {
  const std::size_t K = members_.size();
  auto any = [](const std::vector<std::vector<Interval>>& lists) {
    return std::any_of(lists.begin(), lists.end(), [](const auto& l) { return !l.empty(); });
  };
  const bool any_probe = any(plan.own), any_borrowed = any(plan.borrowed);
  const Motion probed = any_probe ? hidden(damaged, plan.own) : Motion{};
  const Motion borrowed = any_borrowed ? hidden(damaged, plan.borrowed) : Motion{};
  Fills out;
  out.probed.resize(any_probe ? K : 0);
  out.borrowed.resize(any_borrowed ? K : 0);
  out.clip.resize(any_probe && options_.single_pass ? 0 : K);
  out.seconds.assign(K, 0.0);
  std::vector<std::size_t> order(K);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return members_[a].cost > members_[b].cost; });
  detail::parallel_for(
      K, options_.threads,
      [&](std::size_t i) {
        const std::size_t k = order[i];
        const auto started = std::chrono::steady_clock::now();
        if (any_probe) out.probed[k] = checked_fill(members_[k], probed, damaged);
        if (any_borrowed) out.borrowed[k] = checked_fill(members_[k], borrowed, damaged);
        if (!out.clip.empty()) out.clip[k] = checked_fill(members_[k], damaged, damaged);
        out.seconds[k] = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
      },
      /*lend=*/true);  // a thread out of members helps the network member with its windows
  return out;
}

// What a gap's weights come from, in order: its own probes ("probes"); probes of a comparable
// length on its joint near other gaps ("joint"); probes of its length on other joints
// ("other joints"); comparable probes anywhere in the clip ("clip"); else the priors.
std::pair<ProbeScore, std::string> EnsembleFiller::evidence(const Interval& gap, const ProbeScore& own,
                                                            const ProbeScore& borrowed, const ProbePool& joint,
                                                            const ProbePool& clip) const {
  const double L = static_cast<double>(gap.length), share = std::max(options_.min_probe_share, 1e-9);
  if (own.frames > 0 && static_cast<double>(own.frames) >= options_.min_probe_share * L) return {own, "probes"};
  if (ProbeScore s = joint.within(share * L, L / share); s.frames > 0) return {s, "joint"};
  if (borrowed.frames > 0) return {borrowed, "other joints"};
  if (ProbeScore s = clip.within(share * L, L / share); s.frames > 0) return {s, "clip"};
  return {ProbeScore{}, "prior"};
}

struct EnsembleFiller::Evidence {
  std::vector<ProbeScore> own, borrowed;  // per gap
  std::vector<ProbePool> joint;           // per joint
  ProbePool clip;
};

// Each probe scored once against its copy's fills: per gap its own and its borrowed probes, and
// pools by length per joint (own probes) and over the clip (all).
EnsembleFiller::Evidence EnsembleFiller::score_probes(const Motion& damaged, const ProbePlan& plan,
                                                      const Fills& fills) const {
  Evidence ev;
  ev.own.resize(plan.own.size());
  ev.borrowed.resize(plan.borrowed.size());
  ev.joint.resize(damaged.joints());
  for (std::size_t i = 0; i < plan.own.size(); ++i) {
    for (const Interval& p : plan.own[i]) {
      ProbeScore s;
      s.add(fills.probed, damaged, p);
      ev.own[i].add(s);
      ev.joint[p.joint].add(p.length, s);
      ev.clip.add(p.length, s);
    }
    for (const Interval& p : plan.borrowed[i]) {
      ProbeScore s;
      s.add(fills.borrowed, damaged, p);
      ev.borrowed[i].add(s);
      ev.clip.add(p.length, s);
    }
  }
  for (ProbePool& pool : ev.joint) pool.build();
  ev.clip.build();
  return ev;
}

void EnsembleFiller::constrain_bones(const Motion& damaged, const std::vector<double>& expected, Motion& out) const {
  const std::vector<double>* per_sample = expected.empty() ? nullptr : &expected;
  if (!damaged.skeleton.bones().empty() || !options_.bones_from_marker_tree) {
    (void)constrain_bone_lengths(damaged, out, options_.bones, per_sample);
    return;
  }
  Motion tree = damaged;  // the clip with its steadiest marker pairs as bones (only `damaged` gives them)
  tree.skeleton = rigid_marker_tree({&damaged});
  (void)constrain_bone_lengths(tree, out, options_.bones, per_sample);
}

Motion EnsembleFiller::fill(const Motion& damaged, std::vector<EnsembleGap>* report,
                            std::vector<double>* member_seconds) const {
  damaged.validate();
  if (damaged.frames() == 0) throw DataError("the clip has no frames", damaged.source);
  if (damaged.observed_count() == 0) throw DataError("nothing to recover from: every value is missing", damaged.source);
  const std::vector<Interval> gaps = find_gaps(damaged);
  const ProbePlan plan = plan_probes(damaged, gaps);
  const Fills fills = fill_members(damaged, plan);
  if (member_seconds) *member_seconds = fills.seconds;
  const std::vector<Motion>& used = fills.clip.empty() ? fills.probed : fills.clip;

  const Evidence ev = score_probes(damaged, plan, fills);
  double metres = clip_metres(damaged);
  if (!(metres > 0.0)) metres = 1.0;  // unknown unit: read as metres
  const std::vector<double> still = static_joints(damaged, options_.static_metres / metres);
  const Limits limits = clip_limits(damaged, std::max(options_.plausible_margin, 0.0), still);
  const bool any_still =
      std::any_of(gaps.begin(), gaps.end(), [&](const Interval& g) { return std::isfinite(still[g.joint]); });
  const Motion linear = any_still ? LinearFiller().fill(damaged) : Motion{};  // a static joint's gaps
  Motion out = damaged;
  std::vector<double> expected;  // per filled sample, clip units: only the bone step's per-gap rule reads it
  if (options_.constrain_bones && options_.bones.min_error_over_spread > 0.0)
    expected.assign(damaged.observed.size(), std::nan(""));
  for (std::size_t i = 0; i < gaps.size(); ++i) {
    if (std::isfinite(still[gaps[i].joint])) {
      copy_gap(gaps[i], linear, out);
      if (report) report->push_back(static_gap(gaps[i], still[gaps[i].joint]));
      continue;
    }
    const auto [score, source] = evidence(gaps[i], ev.own[i], ev.borrowed[i], ev.joint[gaps[i].joint], ev.clip);
    EnsembleGap g = gap_weights(gaps[i], score.frames > 0 ? &score : nullptr, source, damaged.fps, metres);
    FrameFlags bad = implausible(gaps[i], used, limits);
    for (const auto& flags : bad)
      g.implausible_frames.push_back(static_cast<std::size_t>(std::count(flags.begin(), flags.end(), 1)));
    g.dissenting.assign(used.size(), false);
    if (options_.consensus_factor > 0 && !options_.pick_best && (g.source == "other joints" || g.source == "prior")) {
      std::vector<double> prior;
      for (const EnsembleMember& m : members_)
        prior.push_back(m.prior(static_cast<double>(gaps[i].length) / damaged.fps) / metres);
      g.dissenting = dissenting(g, used, bad, prior, options_.consensus_factor);
      for (std::size_t k = 0; k < used.size(); ++k)
        if (g.dissenting[k]) std::fill(bad[k].begin(), bad[k].end(), std::uint8_t{1});
    }
    g.weights = blend_gap(
        g, used, bad, [&](const std::vector<double>& e) { return weigh(e, metres, g.source); }, out);
    if (!expected.empty()) set_expected(gaps[i], g, damaged.joints(), expected);
    if (report) report->push_back(std::move(g));
  }
  if (options_.constrain_bones) constrain_bones(damaged, expected, out);
  for (double v : out.positions) {
    if (!std::isfinite(v)) throw InternalError("ensemble produced a non-finite value", damaged.source);
  }
  return out;
}

}  // namespace ban
