#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "ban/error.hpp"
#include "ban/fill/gap_policy.hpp"
#include "ban/fill/interpolate.hpp"
#include "ban/motion.hpp"

namespace {

// A 3-joint clip at `fps` with frames 0..frames-1; joint j axis a = 100 j + 10 a + frame.
ban::Motion ramp(std::size_t frames, double fps) {
  ban::Motion m = ban::Motion::make(ban::Skeleton({"a", "b", "c"}, {-1, 0, 1}), frames, fps);
  for (std::size_t f = 0; f < frames; ++f)
    for (std::size_t j = 0; j < 3; ++j)
      for (int a = 0; a < 3; ++a) m.at(f, j, a) = 100.0 * static_cast<double>(j) + 10.0 * a + static_cast<double>(f);
  return m;
}

void drop(ban::Motion& m, std::size_t joint, std::size_t first, std::size_t length) {
  for (std::size_t f = first; f < first + length; ++f) {
    m.observed[f * m.joints() + joint] = 0;
    for (int a = 0; a < 3; ++a) m.at(f, joint, a) = std::numeric_limits<double>::quiet_NaN();
  }
}

}  // namespace

TEST_CASE("find_gaps lists maximal missing runs per joint, touching the ends too") {
  ban::Motion m = ramp(20, 10.0);
  REQUIRE(ban::find_gaps(m).empty());
  drop(m, 2, 0, 3);   // at the start
  drop(m, 0, 5, 4);   // inside
  drop(m, 0, 10, 1);  // one frame, separate from the previous gap by frame 9
  drop(m, 1, 17, 3);  // at the end
  const std::vector<ban::Gap> want{{0, 5, 4}, {0, 10, 1}, {1, 17, 3}, {2, 0, 3}};
  REQUIRE(ban::find_gaps(m) == want);
  // Adjacent runs merge into one gap.
  drop(m, 0, 9, 1);
  REQUIRE(ban::find_gaps(m).front() == ban::Gap{0, 5, 6});
  // A joint missing everywhere is one gap of the whole clip.
  drop(m, 1, 0, 20);
  REQUIRE(ban::find_gaps(m)[1] == ban::Gap{1, 0, 20});
}

TEST_CASE("find_gaps refuses a clip whose mask does not match its positions") {
  ban::Motion m = ramp(4, 10.0);
  m.positions.pop_back();
  REQUIRE_THROWS_AS(ban::find_gaps(m), ban::DataError);
}

TEST_CASE("a gap is long when its duration exceeds the limit, at the clip's frame rate") {
  const ban::Gap gap{0, 3, 12};  // 12 frames
  REQUIRE(ban::gap_seconds(gap, 120.0) == Approx(0.1));
  REQUIRE(ban::gap_seconds(gap, 30.0) == Approx(0.4));
  REQUIRE_FALSE(ban::is_long_gap(gap, 120.0, 0.1));  // exactly the limit: filled
  REQUIRE(ban::is_long_gap(gap, 120.0, 0.099));
  REQUIRE(ban::is_long_gap(gap, 30.0, 0.3));
  REQUIRE_FALSE(ban::is_long_gap(gap, 30.0, std::numeric_limits<double>::infinity()));
  REQUIRE(ban::is_long_gap(gap, 30.0, 0.0));
  REQUIRE_THROWS_AS(ban::is_long_gap(gap, 30.0, -1.0), ban::ArgumentError);
  REQUIRE_THROWS_AS(ban::is_long_gap(gap, 30.0, std::nan("")), ban::ArgumentError);
  REQUIRE_THROWS_AS(ban::gap_seconds(gap, 0.0), ban::ArgumentError);
  REQUIRE_THROWS_AS(ban::gap_seconds(gap, std::nan("")), ban::ArgumentError);
  REQUIRE_THROWS_AS(ban::gap_seconds(gap, std::numeric_limits<double>::infinity()), ban::ArgumentError);
}

TEST_CASE("leave_long_gaps_open restores long gaps as missing and keeps everything else bit for bit") {
  ban::Motion damaged = ramp(40, 10.0);
  drop(damaged, 0, 2, 3);    // 0.3 s: filled
  drop(damaged, 1, 10, 20);  // 2.0 s: left open
  drop(damaged, 2, 30, 5);   // 0.5 s: filled (exactly the limit)
  const ban::Motion full = ban::LinearFiller().fill(damaged);
  ban::Motion filled = full;
  const auto outcome = ban::leave_long_gaps_open(damaged, filled, 0.5);
  REQUIRE(outcome.size() == 3);
  REQUIRE(outcome[0].gap == ban::Gap{0, 2, 3});
  REQUIRE(outcome[0].filled);
  REQUIRE(outcome[1].gap == ban::Gap{1, 10, 20});
  REQUIRE_FALSE(outcome[1].filled);
  REQUIRE(outcome[2].filled);
  for (std::size_t f = 0; f < 40; ++f) {
    for (std::size_t j = 0; j < 3; ++j) {
      const bool open = j == 1 && f >= 10 && f < 30;
      REQUIRE(filled.is_observed(f, j) == !open);
      for (int a = 0; a < 3; ++a) {
        if (open) {
          REQUIRE(std::isnan(filled.at(f, j, a)));
        } else {
          REQUIRE(filled.at(f, j, a) == full.at(f, j, a));  // bit for bit, filled or observed
        }
      }
    }
  }
  // The linear fill of a ramp is the ramp: the filled short gaps hold the truth.
  REQUIRE(filled.at(3, 0, 1) == Approx(13.0));
  // The filled clip has exactly the long gap left.
  REQUIRE(ban::find_gaps(filled) == std::vector<ban::Gap>{{1, 10, 20}});
  // No limit: nothing changes.
  ban::Motion all = full;
  for (const auto& o : ban::leave_long_gaps_open(damaged, all, std::numeric_limits<double>::infinity())) {
    REQUIRE(o.filled);
  }
  REQUIRE(all.observed == full.observed);
}

TEST_CASE("leave_long_gaps_open refuses clips of different shapes and bad limits") {
  ban::Motion damaged = ramp(10, 10.0);
  drop(damaged, 0, 2, 3);
  ban::Motion shorter = ban::LinearFiller().fill(ramp(9, 10.0));
  REQUIRE_THROWS_AS(ban::leave_long_gaps_open(damaged, shorter, 1.0), ban::DataError);
  ban::Motion renamed = ban::LinearFiller().fill(damaged);
  renamed.skeleton = ban::Skeleton({"a", "b", "x"}, {-1, 0, 1});
  REQUIRE_THROWS_AS(ban::leave_long_gaps_open(damaged, renamed, 1.0), ban::DataError);
  ban::Motion filled = ban::LinearFiller().fill(damaged);
  REQUIRE_THROWS_AS(ban::leave_long_gaps_open(damaged, filled, -0.5), ban::ArgumentError);
  damaged.fps = 0.0;
  REQUIRE_THROWS_AS(ban::leave_long_gaps_open(damaged, filled, 1.0), ban::ArgumentError);
}

TEST_CASE("leave_unseen_joints_open leaves a joint the clip never observes missing unless the fill knows it") {
  ban::Motion damaged = ramp(20, 10.0);
  drop(damaged, 0, 2, 3);   // seen elsewhere: filled whatever `knows` says
  drop(damaged, 1, 0, 20);  // never observed
  const ban::Motion full = ban::LinearFiller().fill(damaged);
  ban::Motion filled = full;
  auto outcome = ban::leave_unseen_joints_open(damaged, filled, {});  // nothing known: a classical fill
  REQUIRE(outcome.size() == 2);
  CHECK(outcome[0].filled);
  CHECK(outcome[0].reason == ban::OpenReason::Filled);
  CHECK_FALSE(outcome[1].filled);
  CHECK(outcome[1].reason == ban::OpenReason::NeverObserved);
  CHECK(ban::find_gaps(filled) == std::vector<ban::Gap>{{1, 0, 20}});
  CHECK(std::isnan(filled.at(7, 1, 2)));
  CHECK(filled.at(3, 0, 0) == full.at(3, 0, 0));
  CHECK(std::string(ban::to_string(outcome[1].reason)) ==
        "never observed in the clip, and no model that knows it filled it");
  // A fill that knows joint 1 (a network) keeps its estimate, bit for bit.
  ban::Motion known = full;
  outcome = ban::leave_unseen_joints_open(damaged, known, {false, true, false});
  CHECK(outcome[1].filled);
  CHECK(known.positions == full.positions);
  CHECK(known.observed == full.observed);
  // A flag per joint, or none at all.
  CHECK_THROWS_AS(ban::leave_unseen_joints_open(damaged, known, {true, true}), ban::DataError);
  // Joined with the maximum gap (1 s): the first policy's reason is kept, the other's fills the rest.
  ban::Motion both = full;
  drop(damaged, 2, 5, 15);  // 1.5 s
  both = ban::LinearFiller().fill(damaged);
  const auto joined =
      ban::both_filled(ban::leave_unseen_joints_open(damaged, both, {}), ban::leave_long_gaps_open(damaged, both, 1.0));
  REQUIRE(joined.size() == 3);
  CHECK(joined[0].filled);
  CHECK(joined[1].reason == ban::OpenReason::NeverObserved);  // also longer than 1 s: the first reason
  CHECK(joined[2].reason == ban::OpenReason::TooLong);
}
