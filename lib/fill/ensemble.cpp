#include "ban/fill/ensemble.hpp"

#include <numeric>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "../util/parallel.hpp"
#include "ban/error.hpp"
#include "ban/fill/gap_policy.hpp"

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
// the best.
std::vector<double> inverse_square_weights(const std::vector<double>& expected, double floor, double keep_within) {
  const double best = *std::min_element(expected.begin(), expected.end());
  std::vector<double> w(expected.size(), 0.0);
  double sum = 0.0;
  for (std::size_t k = 0; k < expected.size(); ++k) {
    if (!(expected[k] <= keep_within * best + floor)) continue;
    w[k] = 1.0 / (expected[k] * expected[k] + floor * floor);
    sum += w[k];
  }
  for (double& v : w) v /= sum;
  return w;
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

// The gap's weights for frame f: `weights` when every weighted member filled it; else
// weights over the members that did (`weigh` of the expected errors with the others at +inf).
template <typename Weigh>
std::vector<double> frame_weights(const EnsembleGap& g, std::size_t f, const std::vector<Motion>& fills, Weigh weigh) {
  std::vector<double> expected = g.expected_rmse;
  bool all = true;
  for (std::size_t k = 0; k < fills.size(); ++k) {
    if (fills[k].is_observed(f, g.joint)) continue;
    expected[k] = std::numeric_limits<double>::infinity();
    all = all && !(g.weights[k] > 0.0);
  }
  return all ? g.weights : weigh(expected);
}

// The gap's samples in `out`: the members' fills weighted (per frame, over the members that
// filled it), marked observed.
template <typename Weigh>
void blend_gap(const EnsembleGap& gap, const std::vector<Motion>& fills, Weigh weigh, Motion& out) {
  for (std::size_t f = gap.first; f < gap.first + gap.frames; ++f) {
    const std::vector<double> weights = frame_weights(gap, f, fills, weigh);
    for (int a = 0; a < 3; ++a) {
      double v = 0.0;
      for (std::size_t k = 0; k < fills.size(); ++k) {
        if (weights[k] > 0.0) v += weights[k] * fills[k].at(f, gap.joint, a);
      }
      out.at(f, gap.joint, a) = v;
    }
    out.observed[f * out.joints() + gap.joint] = 1;
  }
}

}  // namespace ensemble_detail

using namespace ensemble_detail;

EnsembleFiller::EnsembleFiller(std::vector<EnsembleMember> members, EnsembleOptions options, std::string name)
    : members_(std::move(members)), options_(options), name_(std::move(name)) {
  if (members_.empty()) throw ArgumentError("ensemble: at least one member is needed");
  for (const auto& m : members_) {
    if (!m.filler) throw ArgumentError("ensemble: a member has no filler");
    if (!(m.prior_metres > 0.0 && std::isfinite(m.prior_metres) && m.prior_metres_per_second >= 0.0 &&
          std::isfinite(m.prior_metres_per_second))) {
      throw ArgumentError(
          "ensemble: member priors must be finite, positive at 0 s and not falling with the gap's length");
    }
  }
  if (std::all_of(members_.begin(), members_.end(), [](const EnsembleMember& m) { return m.partial; }))
    throw ArgumentError("ensemble: at least one member must fill every sample (not partial)");
  for (auto& m : members_)
    if (m.name.empty()) m.name = m.filler->name();
  const auto& o = options_;
  if (!(o.guard_fraction >= 0 && o.min_guard_seconds >= 0 && o.floor_metres >= 0 && o.keep_within >= 1 &&
        o.min_probe_share >= 0 && o.min_probe_share <= 1 && o.prior_seconds >= 0)) {
    throw ArgumentError("ensemble: guard, floor and probe share must be >= 0, keep_within >= 1");
  }
}

Motion EnsembleFiller::fill(const Motion& damaged) const { return fill(damaged, nullptr); }

std::vector<std::vector<Interval>> EnsembleFiller::plan_probes(const Motion& damaged,
                                                               const std::vector<Interval>& gaps) const {
  ProbePlanner planner(damaged);
  std::vector<std::vector<Interval>> probes(gaps.size());
  const double min_guard = options_.min_guard_seconds * damaged.fps;
  for (std::size_t round = 0; round < options_.probes_per_gap; ++round) {
    const int dir = round % 2 == 0 ? -1 : 1;
    for (std::size_t i = 0; i < gaps.size(); ++i) {
      const Interval& gap = gaps[i];
      if (gap.length >= damaged.frames()) continue;
      const auto guard = static_cast<std::size_t>(
          std::ceil(std::max(min_guard, options_.guard_fraction * static_cast<double>(gap.length))));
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
      probes[i].push_back(p);
    }
  }
  return probes;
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
  g.weights = weigh(g.expected_rmse, metres);
  return g;
}

std::vector<double> EnsembleFiller::weigh(const std::vector<double>& expected, double metres) const {
  return options_.pick_best ? pick_best_weights(expected)
                            : inverse_square_weights(expected, options_.floor_metres / metres, options_.keep_within);
}

Motion EnsembleFiller::fill(const Motion& damaged, std::vector<EnsembleGap>* report,
                            std::vector<double>* member_seconds) const {
  damaged.validate();
  if (damaged.frames() == 0) throw DataError("the clip has no frames", damaged.source);
  if (damaged.observed_count() == 0) throw DataError("nothing to recover from: every value is missing", damaged.source);
  const std::size_t J = damaged.joints(), K = members_.size();
  const std::vector<Interval> gaps = find_gaps(damaged);
  const std::vector<std::vector<Interval>> probes = plan_probes(damaged, gaps);
  const Motion probed = hidden(damaged, probes);
  const bool any_probe = probed.observed != damaged.observed;

  // ---- every member fills the probed copy (and the clip itself unless single_pass) ------------
  std::vector<Motion> fills(any_probe && options_.single_pass ? 0 : K), probe_fills(any_probe ? K : 0);
  std::vector<double> seconds(K, 0.0);
  std::vector<std::size_t> order(K);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return members_[a].cost > members_[b].cost; });
  detail::parallel_for(K, options_.threads, [&](std::size_t i) {
    const std::size_t k = order[i];
    const auto started = std::chrono::steady_clock::now();
    if (any_probe) probe_fills[k] = checked_fill(members_[k], probed, damaged);
    if (!fills.empty()) fills[k] = checked_fill(members_[k], damaged, damaged);
    seconds[k] = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  });
  if (member_seconds) *member_seconds = seconds;
  const std::vector<Motion>& used = any_probe && options_.single_pass ? probe_fills : fills;

  // ---- per-gap weights from the probes (pooled per joint, then per clip, when too few) --------
  std::vector<ProbeScore> gap_score(gaps.size()), joint_score(J);
  ProbeScore clip_score;
  for (std::size_t i = 0; i < gaps.size(); ++i) {
    for (const Interval& p : probes[i]) gap_score[i].add(probe_fills, damaged, p);
    joint_score[gaps[i].joint].add(gap_score[i]);
    clip_score.add(gap_score[i]);
  }
  double metres = clip_metres(damaged);
  if (!(metres > 0.0)) metres = 1.0;  // unknown unit: read as metres
  Motion out = damaged;
  for (std::size_t i = 0; i < gaps.size(); ++i) {
    const Interval& gap = gaps[i];
    const bool own = gap_score[i].frames > 0 && static_cast<double>(gap_score[i].frames) >=
                                                    options_.min_probe_share * static_cast<double>(gap.length);
    EnsembleGap g = own ? gap_weights(gap, &gap_score[i], "probes", damaged.fps, metres)
                    : joint_score[gap.joint].frames > 0
                        ? gap_weights(gap, &joint_score[gap.joint], "joint", damaged.fps, metres)
                    : clip_score.frames > 0 ? gap_weights(gap, &clip_score, "clip", damaged.fps, metres)
                                            : gap_weights(gap, nullptr, "prior", damaged.fps, metres);
    blend_gap(
        g, used, [&](const std::vector<double>& e) { return weigh(e, metres); }, out);
    if (report) report->push_back(std::move(g));
  }
  if (options_.constrain_bones) (void)constrain_bone_lengths(damaged, out, options_.bones);
  for (double v : out.positions) {
    if (!std::isfinite(v)) throw InternalError("ensemble produced a non-finite value", damaged.source);
  }
  return out;
}

}  // namespace ban
