#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <vector>

#include "ban/error.hpp"
#include "ban/fill/bone_constraint.hpp"
#include "ban/fill/interpolate.hpp"

#include "support/fill_expect.hpp"

namespace {

using ban::test::chain;
using ban::test::hide;
using ban::test::max_missing_error;
using ban::test::require_contract;

double length(const ban::Motion& m, std::size_t f, std::size_t a, std::size_t b) {
  double d2 = 0;
  for (int k = 0; k < 3; ++k) d2 += (m.at(f, b, k) - m.at(f, a, k)) * (m.at(f, b, k) - m.at(f, a, k));
  return std::sqrt(d2);
}

// A 3-joint arm of bones 30 and 25 swinging: j0 fixed, j1 on a circle, j2 bending.
ban::Motion arm(std::size_t F) {
  ban::Motion m = ban::Motion::make(chain(3), F, 30.0);
  m.unit = ban::Unit::Centimetre;
  for (std::size_t f = 0; f < F; ++f) {
    const double a = 0.05 * static_cast<double>(f), b = 0.5 + 0.4 * std::sin(0.09 * static_cast<double>(f));
    m.at(f, 0, 0) = 0, m.at(f, 0, 1) = 100, m.at(f, 0, 2) = 0;
    m.at(f, 1, 0) = 30 * std::cos(a), m.at(f, 1, 1) = 100 - 30 * std::sin(a), m.at(f, 1, 2) = 0;
    m.at(f, 2, 0) = m.at(f, 1, 0) + 25 * std::cos(a + b), m.at(f, 2, 1) = m.at(f, 1, 1) - 25 * std::sin(a + b);
    m.at(f, 2, 2) = 0;
  }
  return m;
}

}  // namespace

TEST_CASE("the bone constraint gives filled joints the clip's own bone lengths") {
  const ban::Motion truth = arm(200);
  ban::Motion damaged = truth;
  for (std::size_t f = 80; f < 130; ++f) hide(damaged, f, 1);  // the elbow, for 50 frames
  const auto linear = std::make_shared<ban::LinearFiller>();
  const ban::Motion plain = linear->fill(damaged);
  const ban::BoneConstraintFiller constrained(linear);
  const ban::Motion out = constrained.fill(damaged);
  require_contract(damaged, out);
  // Two bones pull on the elbow; enough sweeps meet both lengths (the default 10 come close).
  ban::BoneConstraintOptions many;
  many.iterations = 500;
  const ban::Motion exact = ban::BoneConstraintFiller(linear, many).fill(damaged);
  for (std::size_t f = 80; f < 130; ++f) {
    CHECK(length(exact, f, 0, 1) == Approx(30.0).margin(1e-3));
    CHECK(length(exact, f, 1, 2) == Approx(25.0).margin(1e-3));
    CHECK(length(out, f, 0, 1) == Approx(30.0).margin(1.5));
  }
  // Linear interpolation cuts across the circle; the constraint puts the elbow back near it.
  CHECK(max_missing_error(truth, damaged, out) < 0.5 * max_missing_error(truth, damaged, plain));
  ban::Motion again = plain;
  CHECK(ban::constrain_bone_lengths(damaged, again) == 2 * 50);  // two bones in each of 50 frames
}

TEST_CASE("a bone the clip never shows whole is not constrained") {
  const ban::Motion truth = arm(60);
  ban::Motion damaged = truth;
  for (std::size_t f = 0; f < 60; ++f) hide(damaged, f, 2);  // the hand: bone 1-2 never observed
  for (std::size_t f = 20; f < 30; ++f) hide(damaged, f, 1);
  ban::Motion filled = ban::LinearFiller().fill(damaged);
  const ban::Motion before = filled;
  ban::BoneConstraintOptions o;
  (void)ban::constrain_bone_lengths(damaged, filled, o);
  for (std::size_t f = 0; f < 60; ++f) {
    if (f < 20 || f >= 30) {  // elbow observed: the hand, moved only by bone 1-2, stays put
      for (int k = 0; k < 3; ++k) CHECK(filled.at(f, 2, k) == before.at(f, 2, k));
    } else {
      CHECK(length(filled, f, 0, 1) == Approx(30.0).margin(1e-3));
    }
  }
}

TEST_CASE("a pair whose observed length varies is no rigid bone and is not constrained") {
  ban::Motion truth = arm(80);
  for (std::size_t f = 0; f < 80; ++f) {  // the shoulder slides: bone 0-1 stretches by up to 20 %
    const double s = 0.2 * std::sin(0.1 * static_cast<double>(f));
    for (int k = 0; k < 3; ++k) truth.at(f, 0, k) += s * (truth.at(f, 0, k) - truth.at(f, 1, k));
  }
  ban::Motion damaged = truth;
  for (std::size_t f = 30; f < 45; ++f) hide(damaged, f, 1);
  ban::Motion filled = ban::LinearFiller().fill(damaged), strict = filled;
  (void)ban::constrain_bone_lengths(damaged, filled);  // default: only bone 1-2 is rigid
  ban::BoneConstraintOptions any;
  any.max_relative_spread = 1.0;  // every pair counts as a bone
  (void)ban::constrain_bone_lengths(damaged, strict, any);
  for (std::size_t f = 30; f < 45; ++f) {
    CHECK(length(filled, f, 1, 2) == Approx(25.0).margin(1e-3));  // the rigid bone is held
  }
  bool moved_by_stretchy = false;
  for (std::size_t f = 30; f < 45; ++f)
    for (int k = 0; k < 3; ++k) moved_by_stretchy |= filled.at(f, 1, k) != strict.at(f, 1, k);
  CHECK(moved_by_stretchy);  // the stretching pair changed the result only when counted as a bone
}

TEST_CASE("the per-gap rule moves only samples whose expected error exceeds the pair's spread") {
  ban::Motion truth = arm(120);
  for (std::size_t f = 0; f < 120; ++f)  // the hand's bone is nearly rigid: 25 +- 0.5
    for (int k = 0; k < 3; ++k)
      truth.at(f, 2, k) += 0.02 * std::sin(0.7 * static_cast<double>(f)) * (truth.at(f, 2, k) - truth.at(f, 1, k));
  ban::Motion damaged = truth;
  for (std::size_t f = 20; f < 40; ++f) hide(damaged, f, 2);  // a gap expected to be good
  for (std::size_t f = 70; f < 90; ++f) hide(damaged, f, 2);  // a gap expected to be poor
  const ban::Motion plain = ban::LinearFiller().fill(damaged);
  std::vector<double> expected(damaged.observed.size(), std::nan(""));
  for (std::size_t f = 20; f < 40; ++f) expected[f * 3 + 2] = 0.1;
  for (std::size_t f = 70; f < 90; ++f) expected[f * 3 + 2] = 10.0;
  ban::BoneConstraintOptions rule;
  rule.min_error_over_spread = 2.0;  // the bone's spread is about 0.35: moves above 0.7
  ban::Motion out = plain;
  (void)ban::constrain_bone_lengths(damaged, out, rule, &expected);
  for (std::size_t f = 20; f < 40; ++f)
    for (int k = 0; k < 3; ++k) CHECK(out.at(f, 2, k) == plain.at(f, 2, k));
  for (std::size_t f = 70; f < 90; ++f) CHECK(length(out, f, 1, 2) == Approx(25.0).margin(0.5));
  bool moved = false;
  for (std::size_t f = 70; f < 90; ++f) moved |= out.at(f, 2, 0) != plain.at(f, 2, 0);
  CHECK(moved);
  // The rule needs an expected error per sample; a filler has none.
  CHECK_THROWS_AS(ban::constrain_bone_lengths(damaged, out, rule), ban::ArgumentError);
  CHECK_THROWS_AS(ban::BoneConstraintFiller(std::make_shared<ban::LinearFiller>(), rule), ban::ArgumentError);
}

TEST_CASE("the bone constraint refuses bad options and shapes") {
  CHECK_THROWS_AS(ban::BoneConstraintFiller(nullptr), ban::ArgumentError);
  ban::BoneConstraintOptions o;
  o.stiffness = 0.0;
  CHECK_THROWS_AS(ban::BoneConstraintFiller(std::make_shared<ban::LinearFiller>(), o), ban::ArgumentError);
  o.stiffness = 1.5;
  CHECK_THROWS_AS(ban::BoneConstraintFiller(std::make_shared<ban::LinearFiller>(), o), ban::ArgumentError);
  ban::Motion a = arm(10), b = arm(11);
  CHECK_THROWS_AS(ban::constrain_bone_lengths(a, b), ban::ArgumentError);
}
