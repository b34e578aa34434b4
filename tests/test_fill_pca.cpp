#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "ban/error.hpp"
#include "ban/fill/pca.hpp"

#include "support/fill_expect.hpp"

namespace {

using ban::test::chain;
using ban::test::hide;
using ban::test::max_missing_error;
using ban::test::require_contract;

// Poses on a 3-dimensional affine subspace: pose_f = base + sum_i z_fi * dir_i.
ban::Motion subspace_clip(std::size_t F, std::size_t J, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<std::vector<double>> dir(3, std::vector<double>(3 * J));
  std::vector<double> base(3 * J);
  for (auto& x : base) x = 50.0 * n01(rng);
  for (auto& d : dir)
    for (auto& x : d) x = n01(rng);
  ban::Motion m = ban::Motion::make(chain(J), F, 120.0);
  for (std::size_t f = 0; f < F; ++f) {
    const double z[3] = {10 * std::sin(0.03 * f), 8 * std::cos(0.05 * f), 6 * n01(rng)};
    for (std::size_t c = 0; c < 3 * J; ++c)
      m.positions[f * 3 * J + c] = base[c] + z[0] * dir[0][c] + z[1] * dir[1][c] + z[2] * dir[2][c];
  }
  return m;
}

}  // namespace

TEST_CASE("PCA filling recovers poses on a low-dimensional subspace from complete frames") {
  const std::size_t F = 300, J = 8;
  const ban::Motion truth = subspace_clip(F, J, 3);
  ban::Motion damaged = truth;
  for (std::size_t f = 40; f < 160; ++f) hide(damaged, f, 5);   // long gap
  for (std::size_t f = 100; f < 130; ++f) hide(damaged, f, 2);  // overlapping gap
  for (std::size_t f = 250; f < 300; ++f) hide(damaged, f, 0);  // gap at the end
  for (bool weighted : {true, false}) {
    ban::PcaFillerOptions o;
    o.variance_kept = 1.0 - 1e-9;  // exactly 3 components carry the variance
    o.distance_weighting = weighted;
    const ban::Motion out = ban::PcaFiller(o).fill(damaged);
    require_contract(damaged, out);
    INFO("distance weighting " << weighted);
    CHECK(max_missing_error(truth, damaged, out) < 1e-7);
  }
}

TEST_CASE("iterative PCA recovers the subspace when no frame is complete") {
  const std::size_t F = 300, J = 8;
  const ban::Motion truth = subspace_clip(F, J, 5);
  ban::Motion damaged = truth;
  for (std::size_t f = 0; f < F; ++f) hide(damaged, f, (f / 40) % J);  // 40-frame gaps, every frame
  ban::PcaFillerOptions o;
  o.components = 3;
  o.max_iterations = 2000;
  o.tolerance = 1e-12;
  const ban::Motion out = ban::PcaFiller(o).fill(damaged);
  require_contract(damaged, out);
  CHECK(max_missing_error(truth, damaged, out) < 1e-5);
}

TEST_CASE("PCA filling falls back for what it cannot determine and rejects an empty clip") {
  const std::size_t F = 60, J = 5;
  const ban::Motion truth = subspace_clip(F, J, 9);
  ban::Motion damaged = truth;
  for (std::size_t f = 0; f < F; ++f) hide(damaged, f, 4);  // never observed
  for (std::size_t f = 10; f < 30; ++f) hide(damaged, f, 1);
  for (std::size_t f = 50; f < 53; ++f)
    for (std::size_t j = 0; j < J; ++j) hide(damaged, f, j);  // frames with nothing observed
  const ban::Motion out = ban::PcaFiller().fill(damaged);
  require_contract(damaged, out);
  for (std::size_t f = 0; f < 50; ++f)
    for (int a = 0; a < 3; ++a) REQUIRE(out.at(f, 4, a) == out.at(f, 3, a));  // follows its parent

  ban::Motion empty = truth;
  for (std::size_t f = 0; f < F; ++f)
    for (std::size_t j = 0; j < J; ++j) hide(empty, f, j);
  REQUIRE_THROWS_AS(ban::PcaFiller().fill(empty), ban::DataError);
  ban::PcaFillerOptions bad;
  bad.variance_kept = 1.5;
  REQUIRE_THROWS_AS(ban::PcaFiller(bad), ban::ArgumentError);
}
