#include "ban/fill/interpolate.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <functional>

#include "ban/error.hpp"

namespace ban {

namespace {

// Index i such that x[i] <= v < x[i+1] (clamped to the valid segment range).
std::size_t segment(const std::vector<double>& x, double v) {
  auto it = std::upper_bound(x.begin(), x.end(), v);
  std::size_t i = it == x.begin() ? 0 : static_cast<std::size_t>(it - x.begin()) - 1;
  return std::min(i, x.size() - 2);
}

void check_knots(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.empty() || x.size() != y.size()) throw ArgumentError("interpolation needs matching, non-empty knots");
  for (std::size_t i = 1; i < x.size(); ++i)
    if (!(x[i] > x[i - 1])) throw ArgumentError("interpolation knots must be strictly increasing");
}

// Second derivatives of the not-a-knot cubic spline through (x, y), n >= 4.
std::vector<double> not_a_knot_moments(const std::vector<double>& x, const std::vector<double>& y) {
  const std::size_t n = x.size();
  std::vector<double> h(n - 1), d(n - 1);
  for (std::size_t i = 0; i + 1 < n; ++i) {
    h[i] = x[i + 1] - x[i];
    d[i] = (y[i + 1] - y[i]) / h[i];
  }
  // Unknowns M_1..M_{n-2}; M_0 and M_{n-1} are eliminated with the not-a-knot conditions
  // (third derivative continuous across x_1 and x_{n-2}).
  const std::size_t m = n - 2;
  std::vector<double> lo(m, 0.0), di(m, 0.0), up(m, 0.0), r(m, 0.0);
  for (std::size_t k = 0; k < m; ++k) {
    const std::size_t i = k + 1;
    lo[k] = h[i - 1];
    di[k] = 2.0 * (h[i - 1] + h[i]);
    up[k] = h[i];
    r[k] = 6.0 * (d[i] - d[i - 1]);
  }
  // M_0 = ((h0 + h1) M_1 - h0 M_2) / h1
  di[0] += h[0] * (h[0] + h[1]) / h[1];
  up[0] -= h[0] * h[0] / h[1];
  // M_{n-1} = ((h_{n-2} + h_{n-3}) M_{n-2} - h_{n-2} M_{n-3}) / h_{n-3}
  const double a = h[n - 2], b = h[n - 3];
  di[m - 1] += a * (a + b) / b;
  lo[m - 1] -= a * a / b;
  // Thomas algorithm (the system is diagonally dominant enough for spline knots in practice).
  for (std::size_t k = 1; k < m; ++k) {
    const double w = lo[k] / di[k - 1];
    di[k] -= w * up[k - 1];
    r[k] -= w * r[k - 1];
  }
  std::vector<double> M(n, 0.0);
  M[m] = r[m - 1] / di[m - 1];
  for (std::size_t k = m - 1; k-- > 0;) M[k + 1] = (r[k] - up[k] * M[k + 2]) / di[k];
  M[0] = ((h[0] + h[1]) * M[1] - h[0] * M[2]) / h[1];
  M[n - 1] = ((a + b) * M[n - 2] - a * M[n - 3]) / b;
  return M;
}

}  // namespace

std::vector<double> interpolate_linear(const std::vector<double>& x, const std::vector<double>& y,
                                       const std::vector<double>& xs) {
  check_knots(x, y);
  std::vector<double> out(xs.size());
  for (std::size_t k = 0; k < xs.size(); ++k) {
    const double v = xs[k];
    if (x.size() == 1 || v <= x.front()) {
      out[k] = y.front();
      continue;
    }
    if (v >= x.back()) {
      out[k] = y.back();
      continue;
    }
    const std::size_t i = segment(x, v);
    const double t = (v - x[i]) / (x[i + 1] - x[i]);
    out[k] = y[i] + t * (y[i + 1] - y[i]);
  }
  return out;
}

std::vector<double> interpolate_spline(const std::vector<double>& x, const std::vector<double>& y,
                                       const std::vector<double>& xs) {
  check_knots(x, y);
  const std::size_t n = x.size();
  if (n <= 2) return interpolate_linear(x, y, xs);
  std::vector<double> out(xs.size());
  if (n == 3) {  // the parabola through three points
    for (std::size_t k = 0; k < xs.size(); ++k) {
      const double v = std::clamp(xs[k], x.front(), x.back());
      double s = 0.0;
      for (std::size_t i = 0; i < 3; ++i) {
        double l = 1.0;
        for (std::size_t j = 0; j < 3; ++j)
          if (j != i) l *= (v - x[j]) / (x[i] - x[j]);
        s += l * y[i];
      }
      out[k] = s;
    }
    return out;
  }
  const std::vector<double> M = not_a_knot_moments(x, y);
  for (std::size_t k = 0; k < xs.size(); ++k) {
    const double v = xs[k];
    if (v <= x.front()) {
      out[k] = y.front();
      continue;
    }
    if (v >= x.back()) {
      out[k] = y.back();
      continue;
    }
    const std::size_t i = segment(x, v);
    const double h = x[i + 1] - x[i];
    const double A = x[i + 1] - v, B = v - x[i];
    out[k] = M[i] * A * A * A / (6.0 * h) + M[i + 1] * B * B * B / (6.0 * h) + (y[i] / h - M[i] * h / 6.0) * A +
             (y[i + 1] / h - M[i + 1] * h / 6.0) * B;
  }
  return out;
}

std::vector<double> interpolate_spline_local(const std::vector<double>& x, const std::vector<double>& y,
                                             const std::vector<double>& xs, std::size_t context) {
  if (context == 0) return interpolate_spline(x, y, xs);
  check_knots(x, y);
  const std::size_t n = x.size();
  std::vector<double> out(xs.size());
  std::vector<double> kx, ky, run;
  std::vector<std::size_t> run_at, left;
  // Group the query points by the knot interval (gap) they fall in; one small spline per gap.
  std::size_t k = 0;
  while (k < xs.size()) {
    const double v = xs[k];
    if (n == 1 || v <= x.front() || v >= x.back()) {
      out[k] = n == 1 || v <= x.front() ? y.front() : y.back();
      ++k;
      continue;
    }
    const std::size_t i = segment(x, v);
    run.clear();
    run_at.clear();
    for (; k < xs.size() && xs[k] > x[i] && xs[k] < x[i + 1]; ++k) {
      run.push_back(xs[k]);
      run_at.push_back(k);
    }
    if (run.empty()) {  // xs[k] sits on a knot or xs is not sorted: evaluate it alone
      run.push_back(v);
      run_at.push_back(k++);
    }
    // Knots: the gap's two boundary samples, then samples about half a gap apart outwards.
    // Spacing them with the gap keeps the spline from amplifying sample noise: adjacent samples
    // of a 120 fps clip fix the slope and curvature from noise, and a 60-frame gap multiplies
    // that by the gap length (squared). Measured in docs/baselines.md.
    const double step = std::max(1.0, std::ceil(0.5 * (x[i + 1] - x[i] - 1.0)));
    left.assign(1, i);
    for (std::size_t c = 1; c < context; ++c) {
      const double target = x[left.back()] - step;
      auto it = std::upper_bound(x.begin(), x.begin() + static_cast<std::ptrdiff_t>(left.back()), target);
      if (it == x.begin()) break;
      left.push_back(static_cast<std::size_t>(it - x.begin()) - 1);
    }
    kx.clear();
    ky.clear();
    for (auto it = left.rbegin(); it != left.rend(); ++it) {
      kx.push_back(x[*it]);
      ky.push_back(y[*it]);
    }
    std::size_t r = i + 1;
    for (std::size_t c = 0; c < context && r < n; ++c) {
      kx.push_back(x[r]);
      ky.push_back(y[r]);
      const double target = x[r] + step;
      r = static_cast<std::size_t>(std::lower_bound(x.begin() + static_cast<std::ptrdiff_t>(r) + 1, x.end(), target) -
                                   x.begin());
    }
    const std::vector<double> v_run = interpolate_spline(kx, ky, run);
    for (std::size_t q = 0; q < run.size(); ++q) out[run_at[q]] = v_run[q];
  }
  return out;
}

namespace {

using Interp = std::function<std::vector<double>(const std::vector<double>&, const std::vector<double>&,
                                                 const std::vector<double>&)>;

Motion fill_per_joint(const Motion& damaged, const Interp& interp) {
  damaged.validate();
  const std::size_t F = damaged.frames(), J = damaged.joints();
  if (F == 0) throw DataError("clip has no frames", damaged.source);
  if (damaged.observed_count() == 0)
    throw DataError("nothing to interpolate from: every value is missing", damaged.source);
  Motion out = damaged;
  std::vector<bool> has(J, false);
  std::vector<double> x, y, xs;
  for (std::size_t j = 0; j < J; ++j) {
    x.clear();
    xs.clear();
    for (std::size_t f = 0; f < F; ++f) (damaged.is_observed(f, j) ? x : xs).push_back(static_cast<double>(f));
    if (x.empty()) continue;
    has[j] = true;
    if (xs.empty()) continue;
    for (int a = 0; a < 3; ++a) {
      y.clear();
      for (double f : x) y.push_back(damaged.at(static_cast<std::size_t>(f), j, a));
      const std::vector<double> v = interp(x, y, xs);
      for (std::size_t k = 0; k < xs.size(); ++k) out.at(static_cast<std::size_t>(xs[k]), j, a) = v[k];
    }
  }
  // Joints never observed: follow the nearest observed ancestor, else the observed joints' mean.
  for (std::size_t j = 0; j < J; ++j) {
    if (has[j]) continue;
    int anc = damaged.skeleton.parent(j);
    while (anc >= 0 && !has[static_cast<std::size_t>(anc)])
      anc = damaged.skeleton.parent(static_cast<std::size_t>(anc));
    for (std::size_t f = 0; f < F; ++f) {
      for (int a = 0; a < 3; ++a) {
        double v = 0.0;
        if (anc >= 0) {
          v = out.at(f, static_cast<std::size_t>(anc), a);
        } else {
          std::size_t c = 0;
          for (std::size_t k = 0; k < J; ++k)
            if (has[k]) {
              v += out.at(f, k, a);
              ++c;
            }
          v /= static_cast<double>(c);
        }
        out.at(f, j, a) = v;
      }
    }
  }
  std::fill(out.observed.begin(), out.observed.end(), std::uint8_t{1});
  return out;
}

}  // namespace

Motion LinearFiller::fill(const Motion& damaged) const { return fill_per_joint(damaged, interpolate_linear); }
Motion SplineFiller::fill(const Motion& damaged) const {
  const std::size_t context = options_.context;
  return fill_per_joint(
      damaged, [context](const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& xs) {
        return interpolate_spline_local(x, y, xs, context);
      });
}

}  // namespace ban
