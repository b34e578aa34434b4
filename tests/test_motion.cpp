#include <catch2/catch.hpp>
#include <cmath>

#include "ban/error.hpp"
#include "ban/motion.hpp"

namespace {
ban::Motion ramp(std::size_t frames, double fps) {
  ban::Motion m = ban::Motion::make(ban::Skeleton({"a", "b"}, {-1, 0}), frames, fps);
  for (std::size_t f = 0; f < frames; ++f)
    for (std::size_t j = 0; j < 2; ++j)
      for (int a = 0; a < 3; ++a) m.at(f, j, a) = static_cast<double>(f) + 10.0 * static_cast<double>(j) + 100.0 * a;
  return m;
}
}  // namespace

TEST_CASE("resampling a linear ramp is exact and keeps the duration") {
  ban::Motion m = ramp(121, 120.0);  // 1 s
  ban::Motion r = ban::resample(m, 30.0);
  REQUIRE(r.frames() == 31);
  REQUIRE(r.fps == 30.0);
  for (std::size_t f = 0; f < r.frames(); ++f) REQUIRE(r.at(f, 1, 2) == Approx(4.0 * f + 10.0 + 200.0));
  ban::Motion up = ban::resample(r, 120.0);
  REQUIRE(up.frames() == 121);
  for (std::size_t f = 0; f < up.frames(); ++f) REQUIRE(up.at(f, 0, 0) == Approx(static_cast<double>(f)).margin(1e-9));
}

TEST_CASE("a resampled sample is observed only when both neighbours are") {
  ban::Motion m = ramp(5, 4.0);
  m.observed[2 * 2 + 0] = 0;  // frame 2, joint a
  ban::Motion r = ban::resample(m, 8.0);
  REQUIRE(r.frames() == 9);
  REQUIRE(r.is_observed(2, 0));   // = source frame 1
  REQUIRE(!r.is_observed(3, 0));  // between 1 and 2
  REQUIRE(!r.is_observed(4, 0));  // source frame 2
  REQUIRE(!r.is_observed(5, 0));
  REQUIRE(r.is_observed(6, 0));  // source frame 3
  REQUIRE(r.is_observed(4, 1));
}

TEST_CASE("unit conversion scales positions; file units need a known size") {
  ban::Motion m = ramp(2, 10.0);
  m.unit = ban::Unit::Metre;
  ban::Motion cm = ban::convert_units(m, ban::Unit::Centimetre);
  REQUIRE(cm.at(1, 1, 0) == Approx(1100.0));
  ban::Motion f = ramp(2, 10.0);
  REQUIRE_THROWS_AS(ban::convert_units(f, ban::Unit::Metre), ban::ArgumentError);
  f.file_unit_metres = 0.0254 / 0.45;
  REQUIRE(ban::convert_units(f, ban::Unit::Inch).at(1, 0, 0) == Approx(1.0 / 0.45));
  REQUIRE(ban::parse_unit("CM") == ban::Unit::Centimetre);
  REQUIRE_THROWS_AS(ban::parse_unit("furlong"), ban::ArgumentError);
}

TEST_CASE("validate refuses non-finite observed values and bad sizes") {
  ban::Motion m = ramp(3, 10.0);
  m.validate();
  m.at(1, 0, 1) = std::nan("");
  REQUIRE_THROWS_AS(m.validate(), ban::DataError);
  m.observed[1 * 2 + 0] = 0;
  m.validate();
  m.positions.pop_back();
  REQUIRE_THROWS_AS(m.validate(), ban::DataError);
}

TEST_CASE("without_quantities drops the points that hold no positions and says which it kept") {
  ban::Motion m = ban::Motion::make(ban::Skeleton({"a", "angle", "b"}, {-1, -1, -1}), 2, 100.0);
  for (std::size_t i = 0; i < m.positions.size(); ++i) m.positions[i] = static_cast<double>(i);
  m.observed[1 * 3 + 2] = 0;  // frame 1, joint b
  std::vector<std::size_t> kept;
  CHECK(ban::without_quantities(m, &kept).positions == m.positions);  // no quantities: the clip itself
  CHECK(kept == std::vector<std::size_t>{0, 1, 2});
  m.quantities = {"angle"};
  const ban::Motion p = ban::without_quantities(m, &kept);
  CHECK(kept == std::vector<std::size_t>{0, 2});
  CHECK(p.skeleton.names() == std::vector<std::string>{"a", "b"});
  CHECK(p.quantities.empty());
  CHECK(p.fps == m.fps);
  CHECK(p.at(1, 1, 2) == m.at(1, 2, 2));
  CHECK(p.observed == std::vector<std::uint8_t>{1, 1, 1, 0});
}
