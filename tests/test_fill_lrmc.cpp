#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "ban/error.hpp"
#include "ban/fill/lrmc.hpp"

#include "support/fill_expect.hpp"

namespace {

using ban::test::chain;
using ban::test::hide;
using ban::test::max_missing_error;
using ban::test::require_contract;

}  // namespace

TEST_CASE("LRMC recovers an exactly low-rank frame matrix") {
  // Rank-2 pose matrix: pose_f = u_f * a + v_f * b, 12 joints x 3 = 36 coordinates.
  const std::size_t F = 120, J = 12;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::vector<double> a(3 * J), b(3 * J);
  for (auto& x : a) x = n01(rng);
  for (auto& x : b) x = n01(rng);
  ban::Motion truth = ban::Motion::make(chain(J), F, 120.0);
  for (std::size_t f = 0; f < F; ++f) {
    const double u = n01(rng), v = n01(rng);
    for (std::size_t c = 0; c < 3 * J; ++c) truth.positions[f * 3 * J + c] = 10.0 * (u * a[c] + v * b[c]);
  }
  ban::Motion damaged = truth;
  std::bernoulli_distribution drop(0.3);
  for (std::size_t f = 0; f < F; ++f)
    for (std::size_t j = 0; j < J; ++j)
      if (drop(rng)) hide(damaged, f, j);

  ban::LrmcOptions o;
  o.representation = ban::LrmcOptions::Representation::Frame;
  o.tolerance = 1e-9;
  o.mu_min_ratio = 1e-8;
  o.max_iterations = 20000;
  const ban::Motion out = ban::LrmcFiller(o).fill(damaged);
  require_contract(damaged, out);
  // Entries are of size ~10-30: recovered to ~1e-6 relative.
  CHECK(max_missing_error(truth, damaged, out) < 1e-4);

  // Cai et al.'s SVT iteration gets there too, more slowly and less tightly.
  o.solver = ban::LrmcOptions::Solver::Svt;
  o.tolerance = 1e-5;
  const ban::Motion svt = ban::LrmcFiller(o).fill(damaged);
  require_contract(damaged, svt);
  CHECK(max_missing_error(truth, damaged, svt) < 0.05 * 10.0);
}

TEST_CASE("LRMC's trajectory representation recovers a sinusoidal clip with long gaps") {
  // Every coordinate is c0 + c1 sin(w f) + c2 cos(w f): the trajectory-segment matrix has rank 3.
  const std::size_t F = 240, J = 10;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n01(0.0, 1.0);
  ban::Motion truth = ban::Motion::make(chain(J), F, 120.0);
  std::vector<double> c0(3 * J), c1(3 * J), c2(3 * J);
  for (std::size_t c = 0; c < 3 * J; ++c) {
    c0[c] = 20 * n01(rng);
    c1[c] = 5 * n01(rng);
    c2[c] = 5 * n01(rng);
  }
  for (std::size_t f = 0; f < F; ++f)
    for (std::size_t c = 0; c < 3 * J; ++c)
      truth.positions[f * 3 * J + c] = c0[c] + c1[c] * std::sin(0.05 * f) + c2[c] * std::cos(0.05 * f);
  ban::Motion damaged = truth;
  for (std::size_t f = 30; f < 90; ++f) hide(damaged, f, 2);    // 60-frame gap
  for (std::size_t f = 100; f < 220; ++f) hide(damaged, f, 7);  // 120-frame gap
  for (std::size_t f = 0; f < 25; ++f) hide(damaged, f, 4);     // gap at the start

  ban::LrmcOptions o;
  o.tolerance = 1e-9;
  o.mu_min_ratio = 1e-8;
  o.max_iterations = 20000;
  for (std::size_t W : {1u, 2u, 4u}) {
    o.segment_frames = W;
    const ban::Motion out = ban::LrmcFiller(o).fill(damaged);
    require_contract(damaged, out);
    INFO("segment_frames " << W);
    CHECK(max_missing_error(truth, damaged, out) < 1e-3);
  }
}

TEST_CASE("LRMC falls back for a joint never observed and rejects an empty clip") {
  const std::size_t F = 50, J = 4;
  ban::Motion truth = ban::Motion::make(chain(J), F, 30.0);
  for (std::size_t f = 0; f < F; ++f)
    for (std::size_t j = 0; j < J; ++j)
      for (int a = 0; a < 3; ++a) truth.at(f, j, a) = std::sin(0.1 * f + j) * (a + 1) + j;
  ban::Motion damaged = truth;
  for (std::size_t f = 0; f < F; ++f) hide(damaged, f, 3);  // never observed
  for (std::size_t f = 10; f < 20; ++f) hide(damaged, f, 1);
  for (std::size_t f = 40; f < 45; ++f)  // frames with nothing observed
    for (std::size_t j = 0; j < J; ++j) hide(damaged, f, j);
  const ban::Motion out = ban::LrmcFiller().fill(damaged);
  require_contract(damaged, out);
  // The never-observed leaf follows its parent (LinearFiller's rule) where the parent is observed.
  for (std::size_t f = 0; f < 40; ++f)
    for (int a = 0; a < 3; ++a) REQUIRE(out.at(f, 3, a) == out.at(f, 2, a));

  ban::Motion empty = truth;
  for (std::size_t f = 0; f < F; ++f)
    for (std::size_t j = 0; j < J; ++j) hide(empty, f, j);
  REQUIRE_THROWS_AS(ban::LrmcFiller().fill(empty), ban::DataError);

  ban::LrmcOptions bad;
  bad.segment_frames = 0;
  REQUIRE_THROWS_AS(ban::LrmcFiller(bad), ban::ArgumentError);
}
