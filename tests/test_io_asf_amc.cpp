#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <sstream>

#include "ban/error.hpp"
#include "ban/io/asf_amc.hpp"
#include "support/io_expect.hpp"
#include "support/test_data.hpp"

using ban::io::Asf;
using ban::test::io_data;
using ban::test::malformed;
using ban::test::require_at;
using ban::test::require_error;

namespace {

// Worked by hand in the comments of tests/data/io/tiny.asf|amc:
// frame 1 is the rest pose with the root at (1,2,3); in frame 2 the root rotates RX 90 then
// RY 90 (R = Ry*Rx: (x,y,z) -> (y,-z,-x)), shin rotates rx 90, and spine (axis 0 0 90, so
// C = Rz(90)) rotates rx 90, which C*M*C^-1 turns into a rotation about global Y.
void require_tiny_known_answer(const ban::Motion& m) {
  REQUIRE(m.frames() == 2);
  REQUIRE(m.joints() == 5);
  require_at(m, 0, "root", 1, 2, 3);
  require_at(m, 0, "hip", 2, 2, 3);
  require_at(m, 0, "thigh", 2, 0, 3);
  require_at(m, 0, "shin", 2, -3, 3);
  require_at(m, 0, "spine", 2, 2, 3);
  require_at(m, 1, "root", 1, 2, 3);
  require_at(m, 1, "hip", 1, 2, 2);     // R*(1,0,0) = (0,0,-1)
  require_at(m, 1, "thigh", -1, 2, 2);  // R*(0,-2,0) = (-2,0,0)
  require_at(m, 1, "shin", -1, 5, 2);   // R*Rx(90)*(0,-3,0) = R*(0,0,-3) = (0,3,0)
  require_at(m, 1, "spine", 1, 3, 3);   // R*Ry(90)*(1,0,0) = R*(0,0,-1) = (0,1,0)
}

}  // namespace

TEST_CASE("ASF: the CMU skeleton has 31 joints in depth-first order with its units") {
  const Asf asf = ban::io::read_asf(ban::test::cmu_dir() + "/asf/01.asf");  // CRLF file
  REQUIRE(asf.skeleton.size() == 31);
  REQUIRE(asf.bones.size() == 30);
  const std::vector<std::string> expected = {
      "root",      "lhipjoint", "lfemur",   "ltibia",    "lfoot",     "ltoes",    "rhipjoint", "rfemur",
      "rtibia",    "rfoot",     "rtoes",    "lowerback", "upperback", "thorax",   "lowerneck", "upperneck",
      "head",      "lclavicle", "lhumerus", "lradius",   "lwrist",    "lhand",    "lfingers",  "lthumb",
      "rclavicle", "rhumerus",  "rradius",  "rwrist",    "rhand",     "rfingers", "rthumb"};
  REQUIRE(asf.skeleton.names() == expected);
  CHECK(asf.skeleton.parent(asf.skeleton.index("lfemur")) == static_cast<int>(asf.skeleton.index("lhipjoint")));
  CHECK(asf.skeleton.parent(asf.skeleton.index("lthumb")) == static_cast<int>(asf.skeleton.index("lwrist")));
  CHECK(asf.skeleton.parent(asf.skeleton.index("lclavicle")) == static_cast<int>(asf.skeleton.index("thorax")));
  CHECK(asf.length_unit == 0.45);
  CHECK(asf.degrees);
  CHECK(asf.file_unit_metres() == Approx(0.0254 / 0.45).epsilon(1e-15));
  const auto& lfemur = asf.bones[1];
  CHECK(lfemur.name == "lfemur");
  CHECK(lfemur.length == 7.1578);
  CHECK(lfemur.direction[0] == 0.34202);
  CHECK(lfemur.axis[2] == 20.0);
  CHECK(lfemur.dofs == std::vector<std::string>{"rx", "ry", "rz"});
  CHECK(asf.bones[0].dofs.empty());  // lhipjoint
  CHECK(asf.root_order == std::vector<std::string>{"tx", "ty", "tz", "rx", "ry", "rz"});
}

TEST_CASE("AMC: forward kinematics matches hand-computed positions") {
  const Asf asf = ban::io::read_asf(io_data("tiny.asf"));
  REQUIRE(asf.skeleton.names() == std::vector<std::string>{"root", "hip", "thigh", "shin", "spine"});
  const ban::Motion m = ban::io::read_amc(io_data("tiny.amc"), asf);
  require_tiny_known_answer(m);
  CHECK(m.unit == ban::Unit::File);
  CHECK(m.file_unit_metres == Approx(0.0254 / 0.5));
  CHECK(m.fps == 120.0);
  CHECK(m.observed_count() == 10);

  SECTION("CRLF and any bone order within a frame give the same result") {
    const ban::Motion c = ban::io::read_amc(io_data("tiny_crlf.amc"), asf);
    require_tiny_known_answer(c);
    CHECK(c.positions == m.positions);
  }
  SECTION("units: cm, m, mm scale by the ASF's 1/0.5 inch") {
    const ban::Motion cm = ban::io::read_amc(io_data("tiny.amc"), asf, ban::Unit::Centimetre, 30.0);
    CHECK(cm.unit == ban::Unit::Centimetre);
    CHECK(cm.fps == 30.0);
    CHECK(cm.at(1, 3, 1) == Approx(5.0 * 2.54 / 0.5));
    const ban::Motion mm = ban::io::read_amc(io_data("tiny.amc"), asf, ban::Unit::Millimetre);
    CHECK(mm.at(1, 3, 1) == Approx(5.0 * 25.4 / 0.5));
    const ban::Motion metres = ban::io::read_amc(io_data("tiny.amc"), asf, ban::Unit::Metre);
    CHECK(metres.at(1, 3, 1) == Approx(5.0 * 0.0254 / 0.5));
  }
  SECTION("radians: :RADIANS in the AMC header") {
    std::string text =
        ":FULLY-SPECIFIED\n:RADIANS\n1\nroot 1 2 3 0 0 0\nthigh 0 0 0\nshin 0\nspine 0\n"
        "2\nroot 1 2 3 1.5707963267948966 1.5707963267948966 0\nthigh 0 0 0\nshin 1.5707963267948966\n"
        "spine 1.5707963267948966\n";
    std::istringstream in(text);
    require_tiny_known_answer(ban::io::parse_amc(in, "rad.amc", asf));
  }
}

TEST_CASE("ASF: angle rad and units on the section line") {
  std::string text =
      ":units length 2 angle rad\n:root\n order TX TY TZ RX RY RZ\n axis XYZ\n position 0 0 0\n orientation 0 0 0\n"
      ":bonedata\n begin\n  name a\n  direction 1 0 0\n  length 1\n  axis 0 0 1.5707963267948966 XYZ\n  dof rx\n end\n"
      ":hierarchy\n begin\n  root a\n end\n";
  std::istringstream in(text);
  const Asf asf = ban::io::parse_asf(in, "rad.asf");
  CHECK_FALSE(asf.degrees);
  CHECK(asf.length_unit == 2.0);
  std::istringstream amc("1\nroot 0 0 0 0 0 0\na 1.5707963267948966\n");
  const ban::Motion m = ban::io::parse_amc(amc, "rad.amc", asf);
  // C = Rz(90): the rx dof turns about global Y, taking (1,0,0) to (0,0,-1).
  CHECK(m.at(0, 1, 0) == Approx(0.0).margin(1e-12));
  CHECK(m.at(0, 1, 2) == Approx(-1.0));
}

TEST_CASE("AMC: real CMU clip keeps every bone length and the root translation") {
  const std::string dir = ban::test::cmu_dir();
  const Asf asf = ban::io::read_asf(dir + "/asf/01.asf");
  const ban::Motion m = ban::io::read_amc(dir + "/extra_jumping/01_01.amc", asf);  // CRLF file
  REQUIRE(m.frames() == 2751);
  REQUIRE(m.joints() == 31);
  // First frame's root line: "root 9.37216 17.8693 -17.3198 ...".
  CHECK(m.at(0, 0, 0) == 9.37216);
  CHECK(m.at(0, 0, 1) == 17.8693);
  CHECK(m.at(0, 0, 2) == -17.3198);
  for (std::size_t b = 0; b < asf.bones.size(); ++b) {
    const std::size_t j = b + 1;
    const std::size_t p = static_cast<std::size_t>(asf.skeleton.parent(j));
    // The ASF's directions are unit vectors only to ~6 digits: the exact bone length is |direction| * length.
    const auto& d = asf.bones[b].direction;
    const double length = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) * asf.bones[b].length;
    double worst = 0.0;
    for (std::size_t f = 0; f < m.frames(); ++f) {
      const double dx = m.at(f, j, 0) - m.at(f, p, 0), dy = m.at(f, j, 1) - m.at(f, p, 1),
                   dz = m.at(f, j, 2) - m.at(f, p, 2);
      worst = std::max(worst, std::fabs(std::sqrt(dx * dx + dy * dy + dz * dz) - length));
    }
    INFO(asf.bones[b].name);
    CHECK(worst < 1e-9 * std::max(1.0, length));
  }
}

TEST_CASE("AMC: malformed files are ParseErrors naming file and line") {
  const Asf asf = ban::io::read_asf(io_data("tiny.asf"));
  auto amc = [&](const std::string& name) { return [&asf, name] { ban::io::read_amc(malformed(name), asf); }; };
  std::string msg;
  msg = require_error<ban::ParseError>(amc("amc_truncated.amc"), malformed("amc_truncated.amc"), 10);
  CHECK_THAT(msg, Catch::Contains("'shin'") && Catch::Contains("truncated"));
  msg = require_error<ban::ParseError>(amc("amc_unknown_bone.amc"), malformed("amc_unknown_bone.amc"), 6);
  CHECK_THAT(msg, Catch::Contains("unknown bone 'elbow'"));
  msg = require_error<ban::ParseError>(amc("amc_wrong_dof_count.amc"), malformed("amc_wrong_dof_count.amc"), 6);
  CHECK_THAT(msg, Catch::Contains("2 values"));
  msg = require_error<ban::ParseError>(amc("amc_not_a_number.amc"), malformed("amc_not_a_number.amc"), 5);
  CHECK_THAT(msg, Catch::Contains("'1.5x'"));
  msg = require_error<ban::ParseError>(amc("amc_missing_bone.amc"), malformed("amc_missing_bone.amc"), 3);
  CHECK_THAT(msg, Catch::Contains("frame 1") && Catch::Contains("'shin'"));
  msg = require_error<ban::ParseError>(amc("amc_duplicate_bone.amc"), malformed("amc_duplicate_bone.amc"), 7);
  CHECK_THAT(msg, Catch::Contains("twice"));
  msg = require_error<ban::ParseError>(amc("amc_frame_gap.amc"), malformed("amc_frame_gap.amc"), 8);
  CHECK_THAT(msg, Catch::Contains("frame number 3"));
  require_error<ban::ParseError>(amc("empty.amc"), malformed("empty.amc"), 1);
  require_error<ban::IoError>(amc("does_not_exist.amc"), malformed("does_not_exist.amc"), 0);
}

TEST_CASE("AMC: in-memory edge cases") {
  const Asf asf = ban::io::read_asf(io_data("tiny.asf"));
  auto parse = [&](const std::string& text) {
    return [&asf, text] {
      std::istringstream in(text);
      ban::io::parse_amc(in, "mem.amc", asf);
    };
  };
  const std::string frame = "root 0 0 0 0 0 0\nthigh 0 0 0\nshin 0\nspine 0\n";
  // Frame numbers may start anywhere (kept as first_frame), then count up by one.
  for (long first : {0L, 1L, 10L, 135L}) {
    const std::string n0 = std::to_string(first), n1 = std::to_string(first + 1);
    std::istringstream in(n0 + "\n" + frame + n1 + "\n" + frame);
    const ban::Motion m = ban::io::parse_amc(in, "mem.amc", asf);
    CHECK(m.frames() == 2);
    CHECK(m.first_frame == first);
  }
  // A gap or a repeat in the numbering is an error at the frame-number line.
  std::string msg = require_error<ban::ParseError>(parse("135\n" + frame + "137\n" + frame), "mem.amc", 6);
  CHECK_THAT(msg, Catch::Contains("frame number 137 where 136 was expected"));
  msg = require_error<ban::ParseError>(parse("10\n" + frame + "11\n" + frame + "11\n" + frame), "mem.amc", 11);
  CHECK_THAT(msg, Catch::Contains("frame number 11 where 12 was expected"));
  require_error<ban::ParseError>(parse("10\n" + frame + "9\n" + frame), "mem.amc", 6);
  // The largest frame number can start a clip of one frame, not of two.
  {
    std::istringstream in("9223372036854775807\n" + frame);
    CHECK(ban::io::parse_amc(in, "mem.amc", asf).first_frame == 9223372036854775807L);
  }
  require_error<ban::ParseError>(parse("9223372036854775807\n" + frame + "0\n" + frame), "mem.amc", 6);
  // Only comments and headers: no frames.
  require_error<ban::ParseError>(parse("# nothing\n:FULLY-SPECIFIED\n"), "mem.amc", 2);
  // A bone line before any frame number.
  require_error<ban::ParseError>(parse(":DEGREES\nroot 0 0 0 0 0 0\n"), "mem.amc", 2);
  // inf and nan are not angles.
  require_error<ban::ParseError>(parse("1\nroot 0 0 0 0 0 inf\nthigh 0 0 0\nshin 0\nspine 0\n"), "mem.amc", 2);
  require_error<ban::ParseError>(parse("1\nroot 0 0 0 0 0 0\nthigh 0 nan 0\nshin 0\nspine 0\n"), "mem.amc", 3);
  // A bone without dofs may be listed with no values, but not with values.
  {
    std::istringstream in("1\n" + frame + "hip\n");
    CHECK(ban::io::parse_amc(in, "mem.amc", asf).frames() == 1);
  }
  require_error<ban::ParseError>(parse("1\n" + frame + "hip 0\n"), "mem.amc", 6);
  // A truncated value line (the file cut mid-line) is a wrong value count.
  require_error<ban::ParseError>(parse("1\nroot 0 0 0 0 0 0\nthigh 0 0"), "mem.amc", 3);
  // Frame numbers with trailing text.
  require_error<ban::ParseError>(parse("1 x\n" + frame), "mem.amc", 1);
  // A non-positive fps is an argument error.
  CHECK_THROWS_AS(ban::io::read_amc(io_data("tiny.amc"), asf, ban::Unit::File, 0.0), ban::ArgumentError);
}

TEST_CASE("ASF: malformed skeletons are ParseErrors naming file and line") {
  require_error<ban::ParseError>([] { ban::io::read_asf(malformed("empty.asf")); }, malformed("empty.asf"), 1);
  std::string msg = require_error<ban::ParseError>([] { ban::io::read_asf(malformed("asf_unknown_parent.asf")); },
                                                   malformed("asf_unknown_parent.asf"), 19);
  CHECK_THAT(msg, Catch::Contains("'ghost'"));
  auto parse = [](const std::string& text) {
    return [text] {
      std::istringstream in(text);
      ban::io::parse_asf(in, "mem.asf");
    };
  };
  const std::string head =
      ":root\n order TX TY TZ RX RY RZ\n axis XYZ\n position 0 0 0\n orientation 0 0 0\n:bonedata\n";
  const std::string bone_a = " begin\n  name a\n  direction 1 0 0\n  length 1\n  axis 0 0 0 XYZ\n end\n";
  // A bone given two parents.
  require_error<ban::ParseError>(parse(head + bone_a + ":hierarchy\n begin\n  root a\n  root a\n end\n"), "mem.asf",
                                 16);
  // Bone translation dofs are refused rather than ignored.
  require_error<ban::ParseError>(
      parse(head + " begin\n  name a\n  direction 1 0 0\n  length 1\n  axis 0 0 0 XYZ\n  dof tx\n end\n"), "mem.asf",
      12);
  // A bone block without 'end'.
  require_error<ban::ParseError>(parse(head + " begin\n  name a\n:hierarchy\n"), "mem.asf", 9);
  // Bad number in direction.
  require_error<ban::ParseError>(parse(head + " begin\n  name a\n  direction 1 zero 0\n"), "mem.asf", 9);
  // Bone missing from :hierarchy.
  require_error<ban::ParseError>(parse(head + bone_a + ":hierarchy\n begin\n end\n"), "mem.asf", 15);
  // A cycle a -> b -> a not connected to the root.
  const std::string bone_b = " begin\n  name b\n  direction 1 0 0\n  length 1\n  axis 0 0 0 XYZ\n end\n";
  require_error<ban::ParseError>(parse(head + bone_a + bone_b + ":hierarchy\n begin\n  a b\n  b a\n end\n"), "mem.asf",
                                 22);
}

TEST_CASE("ASF: hierarchy deeper than the documented limit is a LimitError") {
  std::string text = ":root\n order TX TY TZ RX RY RZ\n axis XYZ\n position 0 0 0\n orientation 0 0 0\n:bonedata\n";
  const int n = 300;
  for (int i = 0; i < n; ++i) {
    text += " begin\n  name b" + std::to_string(i) + "\n  direction 1 0 0\n  length 1\n  axis 0 0 0 XYZ\n end\n";
  }
  text += ":hierarchy\n begin\n  root b0\n";
  for (int i = 1; i < n; ++i) text += "  b" + std::to_string(i - 1) + " b" + std::to_string(i) + "\n";
  text += " end\n";
  std::istringstream in(text);
  try {
    ban::io::parse_asf(in, "deep.asf");
    FAIL("no LimitError");
  } catch (const ban::LimitError& e) {
    CHECK(e.file() == "deep.asf");
    CHECK(e.line() > 6);
  }
}
