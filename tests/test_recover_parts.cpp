// The torch-free pieces of recovery, each on its own: joint matching, the window schedule and
// the edge blend (ban/recover/*.hpp). The whole recoverer is in test_recover.cpp.
#include <catch2/catch.hpp>
#include <cmath>

#include "ban/error.hpp"
#include "ban/recover/boundary_blend.hpp"
#include "ban/recover/joint_match.hpp"
#include "ban/recover/window_schedule.hpp"

namespace {

using Starts = std::vector<std::size_t>;

}  // namespace

using ban::window_starts;

TEST_CASE("window_starts: hop from the overlap, a last window flush with the end") {
  CHECK(window_starts(300, 128, 0.5) == Starts{0, 64, 128, 172});
  CHECK(window_starts(256, 128, 0.5) == Starts{0, 64, 128});  // 128 + 128 = 256: the last is flush
  CHECK(window_starts(128, 128, 0.5) == Starts{0});
  CHECK(window_starts(10, 128, 0.5) == Starts{0});
  CHECK(window_starts(300, 128, 0.0) == Starts{0, 128, 172});
  CHECK(window_starts(5, 2, 0.9) == Starts{0, 1, 2, 3});  // hop at least one frame
  CHECK_THROWS_AS(window_starts(300, 128, 1.0), ban::ArgumentError);
  CHECK_THROWS_AS(window_starts(300, 128, -0.1), ban::ArgumentError);
  CHECK_THROWS_AS(window_starts(300, 0, 0.5), ban::ArgumentError);
}

TEST_CASE("windows_holding: only the windows over a needed frame") {
  const std::vector<std::size_t> starts = ban::window_starts(300, 128, 0.5);  // 0 64 128 172
  REQUIRE(starts == std::vector<std::size_t>{0, 64, 128, 172});
  std::vector<bool> needed(300, false);
  CHECK(ban::windows_holding(starts, 128, needed).empty());
  needed[10] = true;  // in the first window only
  CHECK(ban::windows_holding(starts, 128, needed) == std::vector<std::size_t>{0});
  needed[130] = true;  // in the second, third (from 128) and not the last (from 172)
  CHECK(ban::windows_holding(starts, 128, needed) == std::vector<std::size_t>{0, 64, 128});
  needed[299] = true;  // the last frame: the third and the last window
  CHECK(ban::windows_holding(starts, 128, needed) == std::vector<std::size_t>{0, 64, 128, 172});
}

TEST_CASE("match_joints: by name after renaming, unknown and absent listed") {
  const ban::Skeleton model({"root", "knee", "foot"}, {-1, 0, 1});
  const ban::Skeleton clip({"Hips", "foot", "tail"}, {-1, 0, 1});
  const ban::JointMatch m = ban::match_joints(clip, model, {{"Hips", "root"}});
  CHECK(m.model_of == std::vector<int>{0, 2, -1});
  CHECK(m.clip_of == std::vector<int>{0, -1, 1});
  CHECK(m.unknown == std::vector<std::string>{"tail"});
  CHECK(m.absent == std::vector<std::string>{"knee"});
  CHECK_FALSE(m.exact());
  const std::string why = ban::mismatch_message(m);
  CHECK(why.find("unknown to the model: tail") != std::string::npos);
  CHECK(why.find("missing from the clip: knee") != std::string::npos);
  CHECK(ban::match_joints(model, model, {}).exact());
  CHECK_THROWS_AS(ban::match_joints(clip, model, {{"Hips", "foot"}}, "clip.csv"), ban::SkeletonError);
}

TEST_CASE("distance_to_observed and boundary_weight: known answers") {
  const ban::Skeleton s({"a", "b"}, {-1, 0});
  ban::Motion m = ban::Motion::make(s, 6, 30.0);
  for (std::size_t f = 0; f < 6; ++f)
    for (std::size_t j = 0; j < 2; ++j)
      for (int a = 0; a < 3; ++a) m.at(f, j, a) = 1.0;
  for (std::size_t f : {1u, 2u, 3u}) m.observed[f * 2 + 0] = 0;   // joint a: gap of 3 frames
  for (std::size_t f = 0; f < 6; ++f) m.observed[f * 2 + 1] = 0;  // joint b: never observed
  const std::vector<std::size_t> d = ban::distance_to_observed(m);
  const std::vector<std::size_t> a = {d[0], d[2], d[4], d[6], d[8], d[10]};
  CHECK(a == std::vector<std::size_t>{0, 1, 2, 1, 0, 0});
  CHECK(d[1] == 7);  // frames + 1: no observed sample
  CHECK(ban::boundary_weight(1, 6, 30.0, 0.05) == Approx(std::exp(-1.0 / 1.5)));
  CHECK(ban::boundary_weight(0, 6, 30.0, 0.05) == 1.0);
  CHECK(ban::boundary_weight(7, 6, 30.0, 0.05) == 0.0);
  CHECK(ban::boundary_weight(1, 6, 30.0, 0.0) == 0.0);
}
