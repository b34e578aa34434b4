#include "ban/fill/rigid_body.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <optional>

#include "ban/error.hpp"
#include "ban/fill/gap_policy.hpp"
#include "ban/fill/interpolate.hpp"
#include "baseline_support.hpp"
#include "../util/check.hpp"
#include "../util/donor_rank.hpp"
#include "../util/kabsch.hpp"

namespace ban {

namespace {

using Eigen::Vector3d;

Vector3d point(const Motion& m, std::size_t f, std::size_t j) { return {m.at(f, j, 0), m.at(f, j, 1), m.at(f, j, 2)}; }

bool all_observed(const Motion& m, std::size_t f, const std::vector<std::size_t>& joints) {
  return std::all_of(joints.begin(), joints.end(), [&](std::size_t j) { return m.is_observed(f, j); });
}

// The first `count` ranked donors observed in every frame of the gap.
std::vector<std::size_t> gap_donors(const Motion& m, const Gap& g, const std::vector<std::size_t>& ranked,
                                    std::size_t count) {
  std::vector<std::size_t> out;
  for (std::size_t k : ranked) {
    bool seen = true;
    for (std::size_t f = g.first; f < g.first + g.length && seen; ++f) seen = m.is_observed(f, k);
    if (seen) out.push_back(k);
    if (out.size() == count) break;
  }
  return out;
}

// The nearest frame before (dir < 0) or after the gap where the joint and its donors are observed.
std::optional<std::size_t> reference(const Motion& m, const Gap& g, const std::vector<std::size_t>& donors, int dir) {
  std::vector<std::size_t> all = donors;
  all.push_back(g.joint);
  if (dir < 0) {
    for (std::size_t f = g.first; f-- > 0;)
      if (all_observed(m, f, all)) return f;
  } else {
    for (std::size_t f = g.first + g.length; f < m.frames(); ++f)
      if (all_observed(m, f, all)) return f;
  }
  return std::nullopt;
}

using detail::kabsch;

// The gap's frames estimated from reference frame r (nullopt where the transform is undetermined).
using Estimate = std::vector<std::optional<Vector3d>>;

Estimate rigid_from(const Motion& m, const Gap& g, const std::vector<std::size_t>& donors, std::size_t r) {
  std::vector<Vector3d> at_r;
  for (std::size_t k : donors) at_r.push_back(point(m, r, k));
  const Vector3d marker = point(m, r, g.joint);
  Estimate out(g.length);
  for (std::size_t i = 0; i < g.length; ++i) {
    std::vector<Vector3d> at_f;
    for (std::size_t k : donors) at_f.push_back(point(m, g.first + i, k));
    if (const auto T = kabsch(at_r, at_f)) out[i] = T->R * marker + T->t;
  }
  return out;
}

Estimate pattern_from(const Motion& m, const Gap& g, std::size_t donor, std::size_t r) {
  const Vector3d offset = point(m, r, g.joint) - point(m, r, donor);
  Estimate out(g.length);
  for (std::size_t i = 0; i < g.length; ++i) out[i] = point(m, g.first + i, donor) + offset;
  return out;
}

// Writes the blend of the estimates from before (r0) and after (r1) into `out`'s gap frames where
// at least one side is determined, marked observed; other frames keep what `out` has there.
void write_blend(const Gap& g, std::optional<std::size_t> r0, const Estimate& e0, std::optional<std::size_t> r1,
                 const Estimate& e1, Motion& out) {
  for (std::size_t i = 0; i < g.length; ++i) {
    const std::size_t f = g.first + i;
    const bool a = r0 && e0[i], b = r1 && e1[i];
    if (!a && !b) continue;
    double w = b ? 1.0 : 0.0;  // weight of the estimate from after the gap
    if (a && b) w = static_cast<double>(f - *r0) / static_cast<double>(*r1 - *r0);
    const Vector3d p = a && b ? Vector3d((1.0 - w) * *e0[i] + w * *e1[i]) : (a ? *e0[i] : *e1[i]);
    for (int ax = 0; ax < 3; ++ax) out.at(f, g.joint, ax) = p(ax);
    out.observed[f * out.joints() + g.joint] = 1;
  }
}

// Linear fill first (or the clip as it is, without linear_fallback), then the donor estimates.
template <typename EstimateFn>
Motion fill_from_donors(const Motion& damaged, const DonorOptions& options, std::size_t count, bool linear_fallback,
                        EstimateFn estimate) {
  fill_detail::require_fillable(damaged);
  Motion out = linear_fallback ? LinearFiller().fill(damaged) : damaged;
  std::vector<std::vector<std::size_t>> ranked(damaged.joints());
  std::vector<bool> ranked_done(damaged.joints(), false);
  for (const Gap& g : find_gaps(damaged)) {
    if (!ranked_done[g.joint]) ranked[g.joint] = rank_donors(damaged, g.joint, options), ranked_done[g.joint] = true;
    const std::vector<std::size_t> donors = gap_donors(damaged, g, ranked[g.joint], count);
    if (donors.size() < count) continue;  // the linear fill (or the gap) stays
    const auto r0 = reference(damaged, g, donors, -1), r1 = reference(damaged, g, donors, +1);
    const Estimate e0 = r0 ? estimate(damaged, g, donors, *r0) : Estimate(g.length);
    const Estimate e1 = r1 ? estimate(damaged, g, donors, *r1) : Estimate(g.length);
    write_blend(g, r0, e0, r1, e1, out);
  }
  for (std::size_t i = 0; i < out.observed.size(); ++i)
    for (int a = 0; a < 3 && out.observed[i]; ++a)
      if (!std::isfinite(out.positions[3 * i + a]))
        throw InternalError("donor fill produced a non-finite value", damaged.source);
  return out;
}

}  // namespace

std::vector<std::size_t> rank_donors(const Motion& clip, std::size_t joint, const DonorOptions& options) {
  BAN_CHECK_AT(joint < clip.joints(), ArgumentError, clip.source, 0, "rank_donors: no joint {}", joint);
  return detail::rank_by_distance_spread(
      clip.frames(), clip.joints(), joint, [&](std::size_t f, std::size_t j) { return point(clip, f, j); },
      [&](std::size_t f, std::size_t j) { return clip.is_observed(f, j); }, options.min_common_frames,
      options.max_relative_spread);
}

RigidBodyFiller::RigidBodyFiller(const RigidBodyOptions& options) : options_(options) {
  BAN_CHECK(options_.cluster_size >= 3, ArgumentError, "rigid-body fill needs a cluster of at least 3 donors, got {}",
            options_.cluster_size);
}

Motion RigidBodyFiller::fill(const Motion& damaged) const {
  return fill_from_donors(damaged, options_.donors, options_.cluster_size, options_.linear_fallback, rigid_from);
}

Motion PatternFiller::fill(const Motion& damaged) const {
  return fill_from_donors(damaged, options_.donors, 1, options_.linear_fallback,
                          [](const Motion& m, const Gap& g, const std::vector<std::size_t>& donors, std::size_t r) {
                            return pattern_from(m, g, donors.front(), r);
                          });
}

}  // namespace ban
