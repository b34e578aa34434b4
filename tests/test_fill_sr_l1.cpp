#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "ban/error.hpp"
#include "ban/fill/sr_l1.hpp"
#include "ban/util/atomic_file.hpp"

#include "support/fill_expect.hpp"
#include "support/test_data.hpp"

namespace {

using ban::test::chain;
using ban::test::hide;
using ban::test::max_missing_error;
using ban::test::require_contract;

}  // namespace

TEST_CASE("SR-L1 recovers frames that are sparse combinations of dictionary poses") {
  const std::size_t J = 20, N = 60, F = 12;
  std::mt19937_64 rng(21);
  std::normal_distribution<double> n01(0.0, 1.0);
  // Random root-relative poses (joint 0 at the origin).
  std::vector<double> dict(N * 3 * J);
  for (std::size_t i = 0; i < N; ++i)
    for (std::size_t c = 3; c < 3 * J; ++c) dict[i * 3 * J + c] = 10.0 * n01(rng);
  // Each frame: 2 or 3 atoms with coefficients of either sign, plus a translation.
  ban::Motion truth = ban::Motion::make(chain(J), F, 120.0);
  std::uniform_int_distribution<std::size_t> atom(0, N - 1);
  for (std::size_t f = 0; f < F; ++f) {
    const std::size_t k = 2 + f % 2;
    const double t[3] = {100 * n01(rng), 100 * n01(rng), 100 * n01(rng)};
    for (std::size_t c = 0; c < 3 * J; ++c) truth.positions[f * 3 * J + c] = t[c % 3];
    for (std::size_t s = 0; s < k; ++s) {
      const std::size_t i = atom(rng);
      const double w = (s % 2 ? -1.0 : 1.0) * (0.5 + std::abs(n01(rng)));
      for (std::size_t c = 0; c < 3 * J; ++c) truth.positions[f * 3 * J + c] += w * dict[i * 3 * J + c];
    }
  }
  // Hide 5 of 20 joints per frame (the root among them in some frames): 45 observed
  // coordinates for 60 atoms, so only sparsity pins the code down.
  ban::Motion damaged = truth;
  for (std::size_t f = 0; f < F; ++f)
    for (std::size_t s = 0; s < 5; ++s) hide(damaged, f, (f + 4 * s) % J);

  ban::SrL1Options o;
  o.lambda = 1e-3;
  o.max_iterations = 20000;
  o.tolerance = 1e-10;
  o.debias = true;
  // The exact path, and FISTA run long enough to converge: both find the combination.
  for (const ban::SrL1Solver solver : {ban::SrL1Solver::path, ban::SrL1Solver::fista}) {
    o.solver = solver;
    const ban::SrL1Filler filler(dict, J, o);
    REQUIRE(filler.atoms() == N);
    const ban::Motion out = filler.fill(damaged);
    require_contract(damaged, out);
    CAPTURE(static_cast<int>(solver));
    CHECK(max_missing_error(truth, damaged, out) < 1e-8);
  }

  // Without the least-squares refit the l1 shrinkage leaves a small bias, but the combination
  // is still found.
  o.solver = ban::SrL1Solver::path;
  o.debias = false;
  const ban::Motion biased = ban::SrL1Filler(dict, J, o).fill(damaged);
  require_contract(damaged, biased);
  CHECK(max_missing_error(truth, damaged, biased) < 0.5);
  CHECK(max_missing_error(truth, damaged, biased) > 0.0);
}

TEST_CASE("SR-L1 takes its dictionary from training clips or the clip's complete frames") {
  const std::size_t J = 6, F = 80;
  ban::Motion truth = ban::Motion::make(chain(J), F, 120.0);
  for (std::size_t f = 0; f < F; ++f)
    for (std::size_t j = 0; j < J; ++j)
      for (int a = 0; a < 3; ++a) truth.at(f, j, a) = std::sin(0.07 * f * (a + 1) + j) * (j + 1) + 3.0 * j;
  ban::Motion damaged = truth;
  for (std::size_t f = 20; f < 50; ++f) hide(damaged, f, 3);
  for (std::size_t f = 0; f < F; ++f) hide(damaged, f, 5);   // never observed
  for (std::size_t j = 0; j < J; ++j) hide(damaged, 60, j);  // a frame with nothing observed

  // Own complete frames: the never-observed joint falls back to its parent (LinearFiller).
  const ban::Motion own = ban::SrL1Filler().fill(damaged);
  require_contract(damaged, own);
  for (int a = 0; a < 3; ++a) REQUIRE(own.at(10, 5, a) == own.at(10, 4, a));

  // Training clips: the clip itself, complete, determines every joint exactly enough.
  const ban::SrL1Filler trained(std::vector<ban::Motion>{truth});
  REQUIRE(trained.atoms() == std::min<std::size_t>(F, ban::SrL1Options().max_atoms));
  const ban::Motion out = trained.fill(damaged);
  require_contract(damaged, out);
  double err = 0.0;
  for (int a = 0; a < 3; ++a) err = std::max(err, std::abs(out.at(30, 5, a) - truth.at(30, 5, a)));
  CHECK(err < 0.5);  // vs a joint range of ~6 (the frame itself is an atom)

  // Observed patterns solved on several threads: the same bytes as on one.
  ban::Motion patchy = damaged;
  for (std::size_t f = 0; f < F; f += 3) hide(patchy, f, f % J);
  ban::SrL1Options one, many;
  one.threads = 1;
  many.threads = 4;
  CHECK(ban::SrL1Filler(std::vector<ban::Motion>{truth}, one).fill(patchy).positions ==
        ban::SrL1Filler(std::vector<ban::Motion>{truth}, many).fill(patchy).positions);

  ban::Motion other = ban::Motion::make(chain(J + 1), 3, 120.0);
  for (double& v : other.positions) v = 0.0;
  REQUIRE_THROWS_AS(trained.fill(other), ban::SkeletonError);

  ban::Motion empty = truth;
  for (std::size_t f = 0; f < F; ++f)
    for (std::size_t j = 0; j < J; ++j) hide(empty, f, j);
  REQUIRE_THROWS_AS(ban::SrL1Filler().fill(empty), ban::DataError);
  REQUIRE_THROWS_AS(ban::SrL1Filler(std::vector<ban::Motion>{empty}), ban::DataError);
  REQUIRE_THROWS_AS(ban::SrL1Filler(std::vector<double>(7, 0.0), 2), ban::ArgumentError);
}

namespace {

// A clip of a 4-joint chain whose frames are mixes of two poses, and those poses as training.
std::pair<ban::Motion, ban::Motion> two_pose_data() {
  ban::Motion train = ban::Motion::make(chain(4), 20, 30.0);
  train.unit = ban::Unit::Centimetre;
  ban::Motion clip = train;
  for (std::size_t f = 0; f < 20; ++f) {
    const double w = static_cast<double>(f) / 19.0;
    for (std::size_t j = 0; j < 4; ++j) {
      const double a[3] = {10.0 * static_cast<double>(j), 5.0 * static_cast<double>(j * j), 1.0};
      const double b[3] = {-4.0 * static_cast<double>(j), 12.0 * static_cast<double>(j), 2.0 * static_cast<double>(j)};
      for (int k = 0; k < 3; ++k) {
        train.at(f, j, k) = (f % 2 ? a[k] : b[k]);
        clip.at(f, j, k) = 100.0 + w * a[k] + (1 - w) * b[k];
      }
    }
  }
  return {train, clip};
}

}  // namespace

TEST_CASE("SR-L1 dictionary files round-trip, and damage to them is a ParseError naming the file") {
  const auto [train, clip] = two_pose_data();
  const ban::SrL1Filler filler(std::vector<ban::Motion>{train});
  const std::string dir = ban::test::scratch_dir("sr_l1_dictionary");
  const std::string path = dir + "/dict.json";
  filler.save_dictionary(path, "cm");
  std::string unit;
  const ban::SrL1Filler back = ban::SrL1Filler::load_dictionary(path, {}, &unit);
  CHECK(unit == "cm");
  CHECK(back.atoms() == filler.atoms());
  CHECK(back.joint_names() == train.skeleton.names());
  ban::Motion damaged = clip;
  for (std::size_t f = 5; f < 9; ++f) hide(damaged, f, 3);
  const ban::Motion a = filler.fill(damaged), b = back.fill(damaged);
  CHECK(a.positions == b.positions);

  std::string text = ban::read_file(path);
  text[text.size() / 2] = '}';
  ban::write_file_atomic(dir + "/bad.json", text);
  try {
    (void)ban::SrL1Filler::load_dictionary(dir + "/bad.json");
    FAIL("no error");
  } catch (const ban::ParseError& e) {
    CHECK_THAT(e.what(), Catch::Contains("bad.json"));
  }
  ban::write_file_atomic(dir + "/other.json", R"({"format":"something","version":1})");
  CHECK_THROWS_AS(ban::SrL1Filler::load_dictionary(dir + "/other.json"), ban::ParseError);
  CHECK_THROWS_AS(ban::SrL1Filler::load_dictionary(dir + "/missing.json"), ban::IoError);
  CHECK_THROWS_AS(ban::SrL1Filler().save_dictionary(dir + "/none.json", "cm"), ban::ArgumentError);
}

TEST_CASE("SR-L1 with match_scale fills a clip in any unit the same") {
  const auto [train, clip] = two_pose_data();
  ban::SrL1Options o;
  o.match_scale = true;
  const ban::SrL1Filler filler(std::vector<ban::Motion>{train}, o);
  ban::Motion damaged = clip;
  for (std::size_t f = 5; f < 12; ++f) hide(damaged, f, 2);
  const ban::Motion cm = filler.fill(damaged);
  const ban::Motion mm = filler.fill(ban::convert_units(damaged, ban::Unit::Millimetre));
  require_contract(damaged, cm);
  for (std::size_t i = 0; i < cm.positions.size(); ++i)
    CHECK(mm.positions[i] == Approx(10.0 * cm.positions[i]).margin(1e-6));
}
