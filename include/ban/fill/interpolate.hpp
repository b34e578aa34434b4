// Per-joint, per-axis interpolation fillers: what every mocap tool has, and the baselines BAN
// must beat.
//
// Per joint and axis, missing samples between observed ones are interpolated; samples before
// the first / after the last observed one hold that value (no extrapolated motion). A joint
// never observed in the clip follows its nearest observed ancestor (or, without one, the mean
// of the observed joints in that frame) at zero offset; frames with no observed joint at all
// take the nearest frame's filled pose. See docs/formats.md ("Gap filling").
#pragma once

#include "ban/export.hpp"

#include <cstddef>
#include <vector>

#include "ban/fill/gap_filler.hpp"

namespace ban {

class BAN_API LinearFiller : public GapFiller {
 public:
  std::string name() const override { return "linear"; }
  Motion fill(const Motion& damaged) const override;
};

struct BAN_API SplineOptions {
  // Knots used on each side of a gap. Each gap gets its own not-a-knot cubic spline through
  // the observed samples bounding it and `context - 1` more on each side, spaced about half the
  // gap length apart (the nearest observed sample to each such point). The default, 2, is the
  // cubic through two samples on each side. A cubic is reproduced exactly; neither sample noise
  // next to the gap nor motion far from it can make the fill swing.
  // 0 = one global spline through every observed sample of the joint axis (for comparison: it
  // overshoots by metres across long gaps in 120 fps clips).
  std::size_t context = 2;
};

// Cubic spline fill, per joint and axis; fewer than 4 knots fall back to the polynomial
// through them.
class BAN_API SplineFiller : public GapFiller {
 public:
  explicit SplineFiller(const SplineOptions& options = {}) : options_(options) {}
  std::string name() const override { return "spline"; }
  Motion fill(const Motion& damaged) const override;
  const SplineOptions& options() const { return options_; }

 private:
  SplineOptions options_;
};

// 1-D helpers on one series: knots x (strictly increasing) with values y, evaluated at xs.
BAN_API std::vector<double> interpolate_linear(const std::vector<double>& x, const std::vector<double>& y,
                                               const std::vector<double>& xs);
BAN_API std::vector<double> interpolate_spline(const std::vector<double>& x, const std::vector<double>& y,
                                               const std::vector<double>& xs);
// The local spline fill of one series (see SplineOptions::context); xs outside the knots hold
// the end value.
BAN_API std::vector<double> interpolate_spline_local(const std::vector<double>& x, const std::vector<double>& y,
                                                     const std::vector<double>& xs, std::size_t context);

}  // namespace ban
