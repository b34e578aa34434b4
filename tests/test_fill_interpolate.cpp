#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>

#include "ban/error.hpp"
#include "ban/fill/interpolate.hpp"

namespace {
double cubic(double t) { return 0.5 * t * t * t - 2.0 * t * t + 3.0 * t - 7.0; }
}  // namespace

TEST_CASE("linear interpolation is exact on a line and holds the ends") {
  std::vector<double> x{0, 2, 5}, y{1, 5, 11};
  auto v = ban::interpolate_linear(x, y, {-1, 0, 1, 3.5, 5, 9});
  REQUIRE(v == std::vector<double>{1, 1, 3, 8, 11, 11});
}

TEST_CASE("the not-a-knot spline reproduces a cubic on uneven knots") {
  std::vector<double> x{0, 1, 3, 4, 7, 8, 11}, y;
  for (double t : x) y.push_back(cubic(t));
  std::vector<double> xs;
  for (double t = 0; t <= 11; t += 0.25) xs.push_back(t);
  auto v = ban::interpolate_spline(x, y, xs);
  for (std::size_t k = 0; k < xs.size(); ++k) REQUIRE(v[k] == Approx(cubic(xs[k])).margin(1e-9));
  // Four knots determine the cubic too.
  std::vector<double> x4{0, 2, 5, 6}, y4;
  for (double t : x4) y4.push_back(cubic(t));
  REQUIRE(ban::interpolate_spline(x4, y4, {3.3})[0] == Approx(cubic(3.3)).margin(1e-9));
  // Three knots: the parabola through them.
  REQUIRE(ban::interpolate_spline({0, 1, 2}, {0, 1, 4}, {1.5})[0] == Approx(2.25));
}

TEST_CASE("the local spline reproduces a cubic in every gap and only looks at nearby samples") {
  // Observed: every frame except two gaps, 10..19 and 40..41, and one knot at 30 alone.
  std::vector<double> x, y, xs;
  for (int f = 0; f <= 60; ++f) {
    const bool missing = (f >= 10 && f <= 19) || (f >= 40 && f <= 41) || (f >= 25 && f <= 29) || (f >= 31 && f <= 35);
    (missing ? xs : x).push_back(f);
  }
  for (double t : x) y.push_back(cubic(t / 10.0));
  const auto local = ban::interpolate_spline_local(x, y, xs, 3);
  for (std::size_t k = 0; k < xs.size(); ++k) REQUIRE(local[k] == Approx(cubic(xs[k] / 10.0)).margin(1e-9));
  // The gap 10..19 takes its knots from 4, 9 and 20, 30, 36: changing frame 24 leaves
  // its fill alone with the local spline, and moves it with the global one.
  std::vector<double> y2 = y;
  const auto at24 = static_cast<std::size_t>(std::find(x.begin(), x.end(), 24.0) - x.begin());
  y2[at24] += 100.0;
  const auto local2 = ban::interpolate_spline_local(x, y2, xs, 3);
  const auto global = ban::interpolate_spline_local(x, y, xs, 0);
  const auto global2 = ban::interpolate_spline_local(x, y2, xs, 0);
  REQUIRE(xs[5] == 15.0);
  REQUIRE(local2[5] == local[5]);
  REQUIRE(global2[5] != Approx(global[5]).margin(1e-6));
  // Ends hold the first / last knot; a gap with only one knot on a side still fills.
  REQUIRE(ban::interpolate_spline_local({2, 3, 9}, {1, 2, 8}, {0, 5, 12}, 3) ==
          ban::interpolate_spline({2, 3, 9}, {1, 2, 8}, {0, 5, 12}));
  REQUIRE(ban::SplineFiller().options().context == 2);
  // Noise next to a long gap is not amplified: a line with +-0.1 alternating noise, a 60-sample
  // gap. The global spline through every sample swings far; the local fill stays near the line.
  std::vector<double> nx, ny, gap;
  for (int f = 0; f < 200; ++f) {
    if (f >= 70 && f < 130) {
      gap.push_back(f);
      continue;
    }
    nx.push_back(f);
    ny.push_back(0.5 * f + (f % 2 ? 0.1 : -0.1));
  }
  const auto noisy_local = ban::interpolate_spline_local(nx, ny, gap, 3);
  double worst = 0.0;
  for (std::size_t q = 0; q < gap.size(); ++q) worst = std::max(worst, std::abs(noisy_local[q] - 0.5 * gap[q]));
  REQUIRE(worst < 0.5);
  const auto noisy_global = ban::interpolate_spline(nx, ny, gap);
  double worst_global = 0.0;
  for (std::size_t q = 0; q < gap.size(); ++q)
    worst_global = std::max(worst_global, std::abs(noisy_global[q] - 0.5 * gap[q]));
  REQUIRE(worst_global > 10 * worst);
}

TEST_CASE("fillers keep observed values bit for bit and leave no NaN") {
  ban::Skeleton s({"root", "a", "b"}, {-1, 0, 1});
  ban::Motion m = ban::Motion::make(s, 20, 30.0);
  for (std::size_t f = 0; f < 20; ++f)
    for (std::size_t j = 0; j < 3; ++j)
      for (int a = 0; a < 3; ++a) m.at(f, j, a) = std::sin(0.1 * f + j) * (a + 1) + 0.1;
  ban::Motion damaged = m;
  for (std::size_t f = 5; f < 12; ++f) {
    damaged.observed[f * 3 + 1] = 0;
    for (int a = 0; a < 3; ++a) damaged.at(f, 1, a) = std::nan("");
  }
  for (std::size_t f = 0; f < 20; ++f) {  // joint b never observed
    damaged.observed[f * 3 + 2] = 0;
    for (int a = 0; a < 3; ++a) damaged.at(f, 2, a) = std::nan("");
  }
  for (const ban::GapFiller* filler : {static_cast<const ban::GapFiller*>(new ban::LinearFiller),
                                       static_cast<const ban::GapFiller*>(new ban::SplineFiller)}) {
    ban::Motion out = filler->fill(damaged);
    REQUIRE(out.observed_count() == 60);
    for (std::size_t i = 0; i < out.positions.size(); ++i) REQUIRE(std::isfinite(out.positions[i]));
    for (std::size_t f = 0; f < 20; ++f)
      for (std::size_t j = 0; j < 3; ++j)
        if (damaged.is_observed(f, j))
          for (int a = 0; a < 3; ++a) REQUIRE(out.at(f, j, a) == damaged.at(f, j, a));
    // The never-observed joint follows its parent.
    REQUIRE(out.at(3, 2, 1) == out.at(3, 1, 1));
    // Linear: the midpoint of the gap lies on the chord.
    if (filler->name() == "linear") {
      const double mid = damaged.at(4, 1, 0) + (damaged.at(12, 1, 0) - damaged.at(4, 1, 0)) * (8.0 - 4.0) / 8.0;
      REQUIRE(out.at(8, 1, 0) == Approx(mid));
    }
    delete filler;
  }
}

TEST_CASE("a clip with nothing observed is refused") {
  ban::Motion m = ban::Motion::make(ban::Skeleton({"root"}, {-1}), 4, 30.0, false);
  REQUIRE_THROWS_AS(ban::LinearFiller().fill(m), ban::DataError);
}
