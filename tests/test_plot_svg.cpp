#include <catch2/catch.hpp>
#include <cmath>

#include "ban/error.hpp"
#include "ban/plot/svg.hpp"

namespace {
ban::Motion stick(std::size_t frames) {
  ban::Motion m = ban::Motion::make(ban::Skeleton({"root", "spine", "head"}, {-1, 0, 1}), frames, 30.0);
  for (std::size_t f = 0; f < frames; ++f)
    for (std::size_t j = 0; j < 3; ++j) {
      m.at(f, j, 0) = 0.1 * f;
      m.at(f, j, 1) = static_cast<double>(j);
      m.at(f, j, 2) = 0;
    }
  return m;
}
std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto p = s.find(what); p != std::string::npos; p = s.find(what, p + 1)) ++n;
  return n;
}
}  // namespace

TEST_CASE("a skeleton strip draws one line per visible bone, recovered ones in green") {
  ban::Motion truth = stick(10);
  ban::Motion damaged = truth;
  damaged.observed[4 * 3 + 2] = 0;  // head missing in frame 4
  damaged.at(4, 2, 0) = std::nan("");
  std::vector<std::uint8_t> hl(30, 0);
  hl[4 * 3 + 2] = 1;
  ban::plot::StripOptions o;
  o.frames = {3, 4};
  const std::string svg =
      ban::plot::skeleton_strip({{"truth", truth, {}}, {"damaged", damaged, {}}, {"BAN", truth, hl}}, o);
  REQUIRE(svg.rfind("<svg", 0) == 0);
  // 3 rows x 2 frames x 2 bones, minus the damaged head bone in frame 4.
  REQUIRE(count(svg, "<line") == 11);
  REQUIRE(count(svg, "#2ca02c") == 2);  // the recovered head: its bone and its dot
  REQUIRE(svg.find(">damaged<") != std::string::npos);
  o.frames = {10};
  REQUIRE_THROWS_AS(ban::plot::skeleton_strip({{"truth", truth, {}}}, o), ban::ArgumentError);
}

TEST_CASE("a line plot has one polyline per series and escapes labels") {
  const std::string svg =
      ban::plot::line_plot({{"BAN", {0.5, 1, 2}, {1, 2, 3}}, {"spline <cubic>", {0.5, 1, 2}, {2, std::nan(""), 6}}},
                           {"RMSE", "missing time (s)", "cm"});
  REQUIRE(count(svg, "<polyline") == 2);
  REQUIRE(count(svg, "<circle") == 5);  // the NaN point is skipped
  REQUIRE(svg.find("spline &lt;cubic&gt;") != std::string::npos);
}
