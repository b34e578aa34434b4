// Up axes: parsing, exact turns to Y-up and back, detection, where the axis comes from, what the
// readers say, and that a Z-up clip recovers as its Y-up self does.
#include "ban/up_axis.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <sstream>

#include "ban/error.hpp"
#include "ban/fill/method.hpp"
#include "ban/io/c3d.hpp"
#include "ban/io/csv.hpp"
#include "ban/io/manifest.hpp"
#include "support/test_data.hpp"

namespace {

// Points of a standing body: 1.7 tall along `up_axis`, 0.4 wide and 0.25 deep, over 10 frames.
ban::Motion body(int up_axis, const std::vector<std::string>& names = {"a", "b", "c", "d", "e"}) {
  ban::Motion m = ban::Motion::make(ban::Skeleton(names, std::vector<int>(names.size(), -1)), 10, 30.0);
  for (std::size_t f = 0; f < 10; ++f) {
    for (std::size_t j = 0; j < names.size(); ++j) {
      const double t = static_cast<double>(j) / static_cast<double>(names.size() - 1);
      double p[3] = {0.4 * std::sin(3.0 * t + 0.1 * static_cast<double>(f)), 0.0, 0.25 * std::cos(5.0 * t)};
      // p[1] is the height: move the axes so that it lands on up_axis.
      p[1] = 1.7 * t;
      double q[3];
      q[up_axis] = p[1];
      q[(up_axis + 1) % 3] = p[0];
      q[(up_axis + 2) % 3] = p[2];
      for (int a = 0; a < 3; ++a) m.at(f, j, a) = q[a];
    }
  }
  return m;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST_CASE("up axes parse and print") {
  using ban::UpAxis;
  for (UpAxis u : {UpAxis::PosX, UpAxis::NegX, UpAxis::PosY, UpAxis::NegY, UpAxis::PosZ, UpAxis::NegZ})
    CHECK(ban::parse_up_axis(ban::to_string(u)) == u);
  CHECK(ban::parse_up_axis("Z") == UpAxis::PosZ);
  CHECK(ban::parse_up_axis("+Y") == UpAxis::PosY);
  CHECK(ban::parse_up_axis("-x") == UpAxis::NegX);
  REQUIRE_THROWS_AS(ban::parse_up_axis("w"), ban::ArgumentError);
  REQUIRE_THROWS_AS(ban::parse_up_axis("+zz"), ban::ArgumentError);
}

TEST_CASE("turning to Y-up is a proper rotation, and turning back restores every bit") {
  using ban::UpAxis;
  ban::Motion m = body(2);
  m.observed[3] = 0;
  for (int a = 0; a < 3; ++a) m.positions[9 + static_cast<std::size_t>(a)] = std::nan("");
  const std::pair<UpAxis, std::array<double, 3>> ups[] = {{UpAxis::PosX, {1, 0, 0}},
                                                          {UpAxis::NegX, {-1, 0, 0}},
                                                          {UpAxis::NegY, {0, -1, 0}},
                                                          {UpAxis::PosZ, {0, 0, 1}},
                                                          {UpAxis::NegZ, {0, 0, -1}}};
  for (const auto& [up, v] : ups) {
    INFO(ban::to_string(up));
    // Three points: the up vector and two others; their images must be +y and a right-handed pair.
    ban::Motion e = ban::Motion::make(ban::Skeleton({"u", "p", "q"}, {-1, -1, -1}), 1, 30.0);
    const double p[3] = {v[1] + v[2], v[2] + v[0], v[0] + v[1]};  // not parallel to v
    for (int a = 0; a < 3; ++a) e.at(0, 0, a) = v[a], e.at(0, 1, a) = p[a];
    // q = v x p, so (v, p, q) is right-handed; a proper rotation keeps q = v' x p'.
    const double q[3] = {v[1] * p[2] - v[2] * p[1], v[2] * p[0] - v[0] * p[2], v[0] * p[1] - v[1] * p[0]};
    for (int a = 0; a < 3; ++a) e.at(0, 2, a) = q[a];
    const ban::Motion t = ban::turn_to_y_up(e, up);
    CHECK(t.up == UpAxis::PosY);
    CHECK(t.at(0, 0, 0) == 0.0);
    CHECK(t.at(0, 0, 1) == 1.0);
    CHECK(t.at(0, 0, 2) == 0.0);
    const double* a = &t.positions[0];
    const double* b = &t.positions[3];
    const double cross[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
    for (int k = 0; k < 3; ++k) CHECK(t.at(0, 2, k) == Approx(cross[k]));
    // And back, bit for bit (NaN of the missing sample stays NaN).
    const ban::Motion back = ban::turn_from_y_up(ban::turn_to_y_up(m, up), up);
    CHECK(back.up == up);
    for (std::size_t i = 0; i < m.positions.size(); ++i)
      if (m.observed[i / 3]) REQUIRE(same_bits(back.positions[i], m.positions[i]));
    CHECK(std::isnan(back.positions[9]));
  }
  const ban::Motion same = ban::turn_to_y_up(m, UpAxis::PosY);
  for (std::size_t i = 0; i < m.positions.size(); ++i)
    if (m.observed[i / 3]) REQUIRE(same_bits(same.positions[i], m.positions[i]));
}

TEST_CASE("detect_up_axis finds the tallest axis of a standing body, and says when it cannot") {
  for (int axis = 0; axis < 3; ++axis) {
    const ban::UpDetection d = ban::detect_up_axis(body(axis));
    CHECK(d.axis == (axis == 0 ? ban::UpAxis::PosX : axis == 1 ? ban::UpAxis::PosY : ban::UpAxis::PosZ));
    CHECK(d.extent[axis] == Approx(1.7));
  }
  // A cube of points: no axis stands out.
  ban::Motion cube = ban::Motion::make(ban::Skeleton({"a", "b", "c", "d"}, {-1, -1, -1, -1}), 3, 30.0);
  for (std::size_t f = 0; f < 3; ++f)
    for (std::size_t j = 0; j < 4; ++j)
      for (int a = 0; a < 3; ++a) cube.at(f, j, a) = static_cast<double>((j >> a) & 1);
  const ban::UpDetection d = ban::detect_up_axis(cube);
  CHECK(d.axis == ban::UpAxis::Unknown);
  CHECK_THAT(d.why, Catch::Contains("no axis"));
  ban::Motion few = ban::Motion::make(ban::Skeleton({"a", "b"}, {-1, -1}), 3, 30.0);
  CHECK(ban::detect_up_axis(few).axis == ban::UpAxis::Unknown);
}

TEST_CASE("resolve_up_axis: given, then stated, then +y for a known skeleton, then detected") {
  ban::Motion markers = body(2);
  std::string why;
  CHECK(ban::resolve_up_axis(markers, ban::UpAxis::NegY, &why) == ban::UpAxis::NegY);
  CHECK_THAT(why, Catch::Contains("given"));
  CHECK(ban::resolve_up_axis(markers, ban::UpAxis::Unknown, &why) == ban::UpAxis::PosZ);
  CHECK_THAT(why, Catch::Contains("detected"));
  markers.up = ban::UpAxis::PosX;
  CHECK(ban::resolve_up_axis(markers, ban::UpAxis::Unknown, &why) == ban::UpAxis::PosX);
  CHECK_THAT(why, Catch::Contains("stated"));
  // CMU joints that look Z-tall (lying along z, say) stay Y-up: the skeleton convention decides.
  ban::io::LoadOptions o;
  ban::Motion cmu = ban::io::read_motion(ban::test::cmu_dir() + "/running/09_01.amc", o);
  CHECK(cmu.up == ban::UpAxis::PosY);
  cmu.up = ban::UpAxis::Unknown;
  ban::Motion lying = ban::turn_from_y_up(cmu, ban::UpAxis::PosZ);  // standing along z now
  lying.up = ban::UpAxis::Unknown;                                  // and not saying so
  CHECK(ban::detect_up_axis(lying).axis == ban::UpAxis::PosZ);
  CHECK(ban::resolve_up_axis(lying, ban::UpAxis::Unknown, &why) == ban::UpAxis::PosY);
  CHECK_THAT(why, Catch::Contains("convention"));
}

TEST_CASE("readers say the up axis: C3D's POINT:Y_SCREEN, BVH's convention, CSV's comment") {
  CHECK(ban::io::read_motion(ban::test::data_dir() + "/markers/cmu41/01_01.c3d").up == ban::UpAxis::PosZ);
  CHECK(ban::io::read_motion(ban::test::data_dir() + "/markers/cmu41/85_02.c3d").up ==
        ban::UpAxis::Unknown);  // no Y_SCREEN
  // CSV round trip, and a bad value names the line.
  ban::Motion m = body(2);
  m.up = ban::UpAxis::PosZ;
  std::ostringstream out;
  ban::io::write_csv(m, out);
  CHECK_THAT(out.str(), Catch::Contains("# up=+z\n"));
  std::istringstream in(out.str());
  CHECK(ban::io::parse_csv(in, "mem.csv").up == ban::UpAxis::PosZ);
  std::istringstream bad("# fps=30\n# up=sideways\nframe,a_x,a_y,a_z\n0,1,2,3\n");
  REQUIRE_THROWS_WITH(ban::io::parse_csv(bad, "bad.csv"),
                      Catch::Contains("bad.csv:2") && Catch::Contains("unknown up axis"));
  // A new C3D carries it in POINT:Y_SCREEN.
  const std::string path = ban::test::scratch_dir("up_axis") + "/z.c3d";
  m.unit = ban::Unit::Metre;
  ban::io::write_motion(m, path);
  CHECK(ban::io::read_motion(path).up == ban::UpAxis::PosZ);
}

TEST_CASE("a Z-up clip that says so recovers as its Y-up self, turned") {
  ban::io::LoadOptions o;
  o.unit = ban::Unit::Centimetre;
  ban::Motion y = ban::io::read_motion(ban::test::cmu_dir() + "/running/09_01.amc", o);
  for (std::size_t f = 40; f < 70; ++f) {
    y.observed[f * y.joints() + 5] = 0;
    for (int a = 0; a < 3; ++a) y.at(f, 5, a) = std::nan("");
  }
  ban::Motion z = ban::turn_from_y_up(y, ban::UpAxis::PosZ);
  REQUIRE(z.up == ban::UpAxis::PosZ);
  ban::MethodSpec spec;
  spec.method = ban::FillMethod::SrL1;  // turns poses about the vertical: depends on the up axis
  const ban::MethodFill from_y = ban::fill_with(y, spec);
  const ban::MethodFill from_z = ban::fill_with(z, spec);
  CHECK_THAT(from_z.up, Catch::Contains("+z (stated by the file)"));
  const ban::Motion back = ban::turn_to_y_up(from_z.motion, ban::UpAxis::PosZ);
  for (std::size_t i = 0; i < back.positions.size(); ++i)
    REQUIRE(back.positions[i] == Approx(from_y.motion.positions[i]).margin(1e-9));
  // Told the wrong axis, the same clip recovers differently (so the axis is really used).
  spec.up = ban::UpAxis::PosY;
  const ban::Motion wrong = ban::turn_to_y_up(ban::fill_with(z, spec).motion, ban::UpAxis::PosZ);
  double most = 0.0;
  for (std::size_t i = 0; i < wrong.positions.size(); ++i)
    most = std::max(most, std::abs(wrong.positions[i] - from_y.motion.positions[i]));
  CHECK(most > 1e-3);
}
