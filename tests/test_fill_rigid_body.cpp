// Rigid-body and pattern fills (ban/fill/rigid_body.hpp): exact on a rigid cluster, donors found
// from the clip, the linear fill where no donor qualifies, and better than interpolation on a
// real marker file.
#include <catch2/catch.hpp>
#include <cmath>

#include "ban/error.hpp"
#include "ban/fill/interpolate.hpp"
#include "ban/fill/rigid_body.hpp"
#include "ban/io/manifest.hpp"
#include "support/fill_expect.hpp"
#include "support/test_data.hpp"

using ban::test::hide;
using ban::test::max_missing_error;

namespace {

// Markers 0-3 on one rigid body that turns and moves; marker 4 wanders on its own.
ban::Motion rigid_cluster(std::size_t frames) {
  const double body[4][3] = {{0.1, 0.0, 0.0}, {-0.1, 0.05, 0.0}, {0.0, -0.08, 0.1}, {0.02, 0.1, -0.12}};
  ban::Motion m = ban::Motion::make(ban::Skeleton({"a", "b", "c", "d", "e"}, {-1, -1, -1, -1, -1}), frames, 100.0);
  for (std::size_t f = 0; f < frames; ++f) {
    const double t = 0.01 * static_cast<double>(f), yaw = 2.0 * t, pitch = 0.7 * std::sin(3.0 * t);
    const double cy = std::cos(yaw), sy = std::sin(yaw), cp = std::cos(pitch), sp = std::sin(pitch);
    for (std::size_t k = 0; k < 4; ++k) {
      const double x = body[k][0], y = cp * body[k][1] - sp * body[k][2], z = sp * body[k][1] + cp * body[k][2];
      m.at(f, k, 0) = cy * x + sy * z + 0.5 * t;
      m.at(f, k, 1) = y + 1.0;
      m.at(f, k, 2) = -sy * x + cy * z + 0.2 * std::sin(t);
    }
    for (int a = 0; a < 3; ++a) m.at(f, 4, a) = 0.4 * std::sin(1.7 * t * (a + 1)) + 2.0;
  }
  return m;
}

}  // namespace

TEST_CASE("donors are the markers whose distance varies least; a wandering marker is none") {
  const ban::Motion m = rigid_cluster(300);
  const std::vector<std::size_t> donors = ban::rank_donors(m, 0);
  CHECK(donors.size() == 3);  // b, c, d; not e
  for (std::size_t k : donors) CHECK(k < 4);
  CHECK_THROWS_AS(ban::rank_donors(m, 9), ban::ArgumentError);
}

TEST_CASE("rigid-body fill is exact on a rigid cluster; pattern fill on a translating one") {
  const ban::Motion truth = rigid_cluster(300);
  ban::Motion damaged = truth;
  for (std::size_t f = 100; f < 160; ++f) hide(damaged, f, 0);
  for (std::size_t f = 0; f < 20; ++f) hide(damaged, f, 2);  // at the clip's start: one side only
  const ban::Motion rigid = ban::RigidBodyFiller().fill(damaged);
  ban::test::require_contract(damaged, rigid);
  CHECK(max_missing_error(truth, damaged, rigid) < 1e-9);
  CHECK(max_missing_error(truth, damaged, ban::LinearFiller().fill(damaged)) > 0.01);

  // The wandering marker has no donor: its gap gets the linear fill, bit for bit.
  ban::Motion lone = truth;
  for (std::size_t f = 50; f < 70; ++f) hide(lone, f, 4);
  CHECK(ban::RigidBodyFiller().fill(lone).positions == ban::LinearFiller().fill(lone).positions);
  CHECK(ban::PatternFiller().fill(lone).positions == ban::LinearFiller().fill(lone).positions);

  // Pure translation: one donor's motion is the marker's.
  ban::Motion moving = ban::Motion::make(ban::Skeleton({"a", "b"}, {-1, -1}), 200, 100.0);
  for (std::size_t f = 0; f < 200; ++f)
    for (int a = 0; a < 3; ++a) {
      const double p = std::sin(0.05 * static_cast<double>(f) * (a + 1));
      moving.at(f, 0, a) = p;
      moving.at(f, 1, a) = p + 0.3 * (a + 1);
    }
  ban::Motion gap = moving;
  for (std::size_t f = 80; f < 140; ++f) hide(gap, f, 1);
  const ban::Motion pattern = ban::PatternFiller().fill(gap);
  ban::test::require_contract(gap, pattern);
  CHECK(max_missing_error(moving, gap, pattern) < 1e-12);
  CHECK_THROWS_AS(ban::RigidBodyFiller(ban::RigidBodyOptions{{}, 2}), ban::ArgumentError);
}

TEST_CASE("rigid-body fill beats interpolation on a real marker file (CMU 41 markers, C3D)") {
  const ban::Motion truth = ban::io::read_motion(ban::test::data_dir() + "/markers/cmu41/135_02.c3d");
  REQUIRE(truth.observed_count() == truth.frames() * truth.joints());
  ban::Motion damaged = truth;
  const std::size_t head = *truth.skeleton.find("male:LFHD"), shin = *truth.skeleton.find("male:RSHN");
  for (std::size_t f = 1000; f < 1120; ++f) hide(damaged, f, head);  // 1 s
  for (std::size_t f = 3000; f < 3120; ++f) hide(damaged, f, shin);
  const ban::Motion rigid = ban::RigidBodyFiller().fill(damaged);
  ban::test::require_contract(damaged, rigid);
  const double linear = max_missing_error(truth, damaged, ban::LinearFiller().fill(damaged));
  const double rb = max_missing_error(truth, damaged, rigid);
  INFO("largest error (mm): rigid body " << rb << ", linear " << linear);
  CHECK(rb < 0.5 * linear);
}
