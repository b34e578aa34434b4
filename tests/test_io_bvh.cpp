#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>

#include "ban/error.hpp"
#include "ban/io/asf_amc.hpp"
#include "ban/io/bvh.hpp"
#include "support/io_expect.hpp"
#include "support/test_data.hpp"

using ban::test::io_data;
using ban::test::malformed;
using ban::test::require_at;
using ban::test::require_error;

namespace {

double max_abs_diff(const ban::Motion& a, std::size_t ja, std::size_t frame_a, const ban::Motion& b, std::size_t jb,
                    std::size_t frame_b) {
  double e = 0.0;
  for (int k = 0; k < 3; ++k) e = std::max(e, std::fabs(a.at(frame_a, ja, k) - b.at(frame_b, jb, k)));
  return e;
}

}  // namespace

// tests/data/io/tiny.bvh, worked by hand: root channels X/Y/Z position then X, Y, Z rotation;
// frame 2 rotates the root Xrotation 90 then Yrotation 90, R = Rx(90)*Ry(90): (x,y,z) -> (z,x,y).
// "slider" has 6 channels in a scrambled order; its Zposition replaces the OFFSET's z.
TEST_CASE("BVH: forward kinematics matches hand-computed positions") {
  const ban::Motion m = ban::io::read_bvh(io_data("tiny.bvh"));
  REQUIRE(m.skeleton.names() == std::vector<std::string>{"base", "arm", "slider"});
  REQUIRE(m.skeleton.parents() == std::vector<int>{-1, 0, 0});
  REQUIRE(m.frames() == 2);
  CHECK(m.fps == 30.0);  // Frame Time 0.0333333
  CHECK(m.unit == ban::Unit::File);
  CHECK(m.file_unit_metres == 0.0);
  require_at(m, 0, "base", 1, 2, 3);
  require_at(m, 0, "arm", 2, 2, 3);
  require_at(m, 0, "slider", 1, 2, 4);
  require_at(m, 1, "base", 0, 0, 0);
  require_at(m, 1, "arm", 0, 1, 0);     // R*(1,0,0)
  require_at(m, 1, "slider", 5, 0, 0);  // R*(0,0,5)

  ban::io::BvhOptions with_ends;
  with_ends.include_end_sites = true;
  const ban::Motion e = ban::io::read_bvh(io_data("tiny.bvh"), with_ends);
  REQUIRE(e.skeleton.names() == std::vector<std::string>{"base", "arm", "arm_end", "slider", "slider_end"});
  REQUIRE(e.skeleton.parents() == std::vector<int>{-1, 0, 1, 0, 3});
  require_at(e, 0, "arm_end", 2, 3, 3);
  require_at(e, 0, "slider_end", 1, 2, 6);
  require_at(e, 1, "arm_end", 0, 0, 0);     // arm Zrotation 90: R*Rz(90)*(0,1,0) = R*(-1,0,0) = (0,-1,0)
  require_at(e, 1, "slider_end", 5, 2, 0);  // slider Yrotation 90: R*Ry(90)*(0,0,2) = R*(2,0,0) = (0,2,0)
}

TEST_CASE("BVH: named End Sites are joints where their offset is not zero") {
  std::ifstream in(io_data("tiny.bvh"), std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ban::io::BvhOptions named;
  named.end_sites = {"slider_end", "nothing_end"};
  std::istringstream a(text);
  const ban::Motion m = ban::io::parse_bvh(a, "named.bvh", named);
  REQUIRE(m.skeleton.names() == std::vector<std::string>{"base", "arm", "slider", "slider_end"});
  REQUIRE(m.skeleton.parents() == std::vector<int>{-1, 0, 0, 2});
  require_at(m, 1, "slider_end", 5, 2, 0);  // as with every End Site read
  // A zero offset puts the End Site at its parent's point: it carries nothing and is not kept.
  std::string zero = text;
  zero.replace(zero.find("OFFSET 0 0 2"), 12, "OFFSET 0 0 0");
  std::istringstream b(zero);
  CHECK(ban::io::parse_bvh(b, "zero.bvh", named).skeleton.names() == std::vector<std::string>{"base", "arm", "slider"});
  // A kept End Site whose name a joint already has is an error at the End Site's line; one not
  // kept is not.
  std::string clash = text;
  clash.replace(clash.find("JOINT arm"), 9, "JOINT slider_end");
  std::istringstream c(clash);
  CHECK(require_error<ban::ParseError>([&] { ban::io::parse_bvh(c, "clash.bvh", named); }, "clash.bvh", 19)
            .find("duplicate joint name 'slider_end'") != std::string::npos);
  std::istringstream d(clash);
  CHECK(ban::io::parse_bvh(d, "clash.bvh").joints() == 3);
}

TEST_CASE("BVH: CRLF input gives the same result") {
  std::ifstream in(io_data("tiny.bvh"), std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string crlf;
  for (char c : text) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  std::istringstream s(crlf);
  const ban::Motion a = ban::io::parse_bvh(s, "crlf.bvh");
  const ban::Motion b = ban::io::read_bvh(io_data("tiny.bvh"));
  CHECK(a.positions == b.positions);
  CHECK(a.skeleton == b.skeleton);
}

// Known answer on real data: bvh_samples/01_01.bvh (cgspeed "Motionbuilder-friendly" BVH) is
// the AMC take extra_jumping/01_01.amc on asf/01.asf, with a T-pose prepended as frame 1.
//
// Joint correspondence. A BVH joint carries the rotation of the ASF bone of the same role, and
// its OFFSET is the direction*length of the ASF *parent* bone; so a BVH joint's position is the
// START of its ASF bone, i.e. the end point of the ASF parent bone, which is what the ASF/AMC
// reader reports as the parent's joint. BVH frame f+1 is AMC frame f.
//   ASF joint (bone end)  BVH joint (position)
//   root                  Hips (= LHipJoint = RHipJoint = LowerBack, which have zero offsets)
//   lhipjoint             LeftUpLeg          rhipjoint  RightUpLeg
//   lfemur                LeftLeg            rfemur     RightLeg
//   ltibia                LeftFoot           rtibia     RightFoot
//   lfoot                 LeftToeBase        rfoot      RightToeBase
//   ltoes                 LeftToeBase_end    rtoes      RightToeBase_end   (End Sites)
//   lowerback             Spine
//   upperback             Spine1
// Above upperback the conversion changed the skeleton: Spine1's children (Neck, LeftShoulder,
// RightShoulder) have OFFSET 0, i.e. the 2.06-unit thorax bone was dropped, and LeftFingerBase /
// LThumb sit at LeftHand, i.e. lwrist/rwrist (1.74 / 1.72) were dropped. The second test case
// shows that this is the only difference: zeroing those three ASF bone lengths reproduces every
// BVH joint. Units agree (the BVH offsets are the ASF's direction*length in file units), and the
// root translation is the AMC's; the BVH's 4-decimal rounding explains the ~1e-4 residual.
TEST_CASE("BVH and ASF/AMC forward kinematics agree on the legs and lower spine of CMU 01_01") {
  const std::string dir = ban::test::cmu_dir();
  const ban::io::Asf asf = ban::io::read_asf(dir + "/asf/01.asf");
  const ban::Motion amc = ban::io::read_amc(dir + "/extra_jumping/01_01.amc", asf);
  ban::io::BvhOptions opt;
  opt.include_end_sites = true;
  const ban::Motion bvh = ban::io::read_bvh(dir + "/bvh_samples/01_01.bvh", opt);
  REQUIRE(bvh.frames() == amc.frames() + 1);
  REQUIRE(bvh.fps == 120.0);
  const std::vector<std::pair<const char*, const char*>> pairs = {{"root", "Hips"},
                                                                  {"root", "LHipJoint"},
                                                                  {"root", "RHipJoint"},
                                                                  {"root", "LowerBack"},
                                                                  {"lhipjoint", "LeftUpLeg"},
                                                                  {"lfemur", "LeftLeg"},
                                                                  {"ltibia", "LeftFoot"},
                                                                  {"lfoot", "LeftToeBase"},
                                                                  {"ltoes", "LeftToeBase_end"},
                                                                  {"rhipjoint", "RightUpLeg"},
                                                                  {"rfemur", "RightLeg"},
                                                                  {"rtibia", "RightFoot"},
                                                                  {"rfoot", "RightToeBase"},
                                                                  {"rtoes", "RightToeBase_end"},
                                                                  {"lowerback", "Spine"},
                                                                  {"upperback", "Spine1"}};
  for (const auto& [a, b] : pairs) {
    const std::size_t ja = amc.skeleton.index(a), jb = bvh.skeleton.index(b);
    double worst = 0.0;
    for (std::size_t f = 0; f < amc.frames(); ++f) worst = std::max(worst, max_abs_diff(amc, ja, f, bvh, jb, f + 1));
    INFO(a << " vs " << b);
    CHECK(worst < 1e-3);
  }
  // Frame 1 of the BVH is the added T-pose: the legs are not where AMC frame 1 puts them.
  CHECK(max_abs_diff(amc, amc.skeleton.index("ltoes"), 0, bvh, bvh.skeleton.index("LeftToeBase_end"), 0) > 0.1);
}

TEST_CASE("BVH 01_01 equals ASF/AMC everywhere once thorax and wrists have zero length") {
  const std::string dir = ban::test::cmu_dir();
  ban::io::Asf asf = ban::io::read_asf(dir + "/asf/01.asf");
  for (auto& bone : asf.bones) {
    if (bone.name == "thorax" || bone.name == "lwrist" || bone.name == "rwrist") bone.length = 0.0;
  }
  const ban::Motion amc = ban::io::read_amc(dir + "/extra_jumping/01_01.amc", asf);
  ban::io::BvhOptions opt;
  opt.include_end_sites = true;
  const ban::Motion bvh = ban::io::read_bvh(dir + "/bvh_samples/01_01.bvh", opt);
  const std::vector<std::pair<const char*, const char*>> upper = {
      {"thorax", "Neck"},           {"thorax", "LeftShoulder"},   {"thorax", "RightShoulder"},
      {"lowerneck", "Neck1"},       {"upperneck", "Head"},        {"head", "Head_end"},
      {"lclavicle", "LeftArm"},     {"lhumerus", "LeftForeArm"},  {"lradius", "LeftHand"},
      {"lwrist", "LeftFingerBase"}, {"lhand", "LFingers"},        {"lfingers", "LFingers_end"},
      {"lwrist", "LThumb"},         {"lthumb", "LThumb_end"},     {"rclavicle", "RightArm"},
      {"rhumerus", "RightForeArm"}, {"rradius", "RightHand"},     {"rwrist", "RightFingerBase"},
      {"rhand", "RFingers"},        {"rfingers", "RFingers_end"}, {"rwrist", "RThumb"},
      {"rthumb", "RThumb_end"}};
  for (const auto& [a, b] : upper) {
    const std::size_t ja = amc.skeleton.index(a), jb = bvh.skeleton.index(b);
    double worst = 0.0;
    for (std::size_t f = 0; f < amc.frames(); ++f) worst = std::max(worst, max_abs_diff(amc, ja, f, bvh, jb, f + 1));
    INFO(a << " vs " << b);
    CHECK(worst < 1e-3);
  }
}

TEST_CASE("BVH: the cgspeed 3dsMax variant (CRLF, ZXY channels) loads") {
  const ban::Motion m = ban::io::read_bvh(ban::test::cmu_dir() + "/bvh_samples/131_01.bvh");
  CHECK(m.joints() == 31);
  CHECK(m.frames() == 994);
  CHECK(m.fps == 120.0);
  CHECK(m.observed_count() == m.frames() * m.joints());
}

TEST_CASE("BVH: malformed files are ParseErrors naming file and line") {
  auto bvh = [](const std::string& name) { return [name] { ban::io::read_bvh(malformed(name)); }; };
  std::string msg;
  msg = require_error<ban::ParseError>(bvh("bvh_missing_motion.bvh"), malformed("bvh_missing_motion.bvh"), 24);
  CHECK_THAT(msg, Catch::Contains("MOTION"));
  msg = require_error<ban::ParseError>(bvh("bvh_frame_count.bvh"), malformed("bvh_frame_count.bvh"), 29);
  CHECK_THAT(msg, Catch::Contains("2 frame lines") && Catch::Contains("Frames: 3"));
  msg = require_error<ban::ParseError>(bvh("bvh_value_count.bvh"), malformed("bvh_value_count.bvh"), 29);
  CHECK_THAT(msg, Catch::Contains("14 values") && Catch::Contains("15 channels"));
  msg = require_error<ban::ParseError>(bvh("bvh_unknown_channel.bvh"), malformed("bvh_unknown_channel.bvh"), 9);
  CHECK_THAT(msg, Catch::Contains("'Wrotation'"));
  msg = require_error<ban::ParseError>(bvh("bvh_duplicate_joint.bvh"), malformed("bvh_duplicate_joint.bvh"), 15);
  CHECK_THAT(msg, Catch::Contains("duplicate joint name 'arm'"));
  msg = require_error<ban::ParseError>(bvh("bvh_not_a_number.bvh"), malformed("bvh_not_a_number.bvh"), 28);
  CHECK_THAT(msg, Catch::Contains("'three'"));
  msg = require_error<ban::ParseError>(bvh("bvh_unbalanced_extra.bvh"), malformed("bvh_unbalanced_extra.bvh"), 25);
  CHECK_THAT(msg, Catch::Contains("unbalanced"));
  msg = require_error<ban::ParseError>(bvh("bvh_unbalanced_missing.bvh"), malformed("bvh_unbalanced_missing.bvh"), 24);
  CHECK_THAT(msg, Catch::Contains("unbalanced"));
  require_error<ban::ParseError>(bvh("empty.bvh"), malformed("empty.bvh"), 1);
  require_error<ban::IoError>(bvh("does_not_exist.bvh"), malformed("does_not_exist.bvh"), 0);
}

TEST_CASE("BVH: in-memory edge cases") {
  auto parse = [](const std::string& text, ban::io::BvhOptions opt = {}) {
    return [text, opt] {
      std::istringstream in(text);
      ban::io::parse_bvh(in, "mem.bvh", opt);
    };
  };
  const std::string head = "HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n";
  // 7 channels.
  require_error<ban::ParseError>(parse("HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 7 Xposition\n"), "mem.bvh", 5);
  // A channel listed twice.
  require_error<ban::ParseError>(parse("HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 2 Xrotation xrotation\n"),
                                 "mem.bvh", 5);
  // Frames: 0 and a bad frame time.
  require_error<ban::ParseError>(parse(head + "}\nMOTION\nFrames: 0\nFrame Time: 0.1\n"), "mem.bvh", 8);
  require_error<ban::ParseError>(parse(head + "}\nMOTION\nFrames: 1\nFrame Time: -1\n0 0 0\n"), "mem.bvh", 9);
  // More frame lines than declared.
  // More frame lines than declared: an error only with strict_frame_count (tests/test_io_wild.cpp).
  ban::io::BvhOptions strict;
  strict.strict_frame_count = true;
  require_error<ban::ParseError>(parse(head + "}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n1 1 1\n", strict),
                                 "mem.bvh", 11);
  // inf is not a rotation.
  require_error<ban::ParseError>(parse(head + "}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 inf 0\n"), "mem.bvh", 10);
  // Not a BVH at all.
  require_error<ban::ParseError>(parse("frame,a_x\n"), "mem.bvh", 1);
  // An End Site name that collides with a joint when End Sites are joints.
  ban::io::BvhOptions ends;
  ends.include_end_sites = true;
  const std::string clash = head +
                            " JOINT r_end\n {\n  OFFSET 1 0 0\n  CHANNELS 0\n }\n End Site\n {\n  OFFSET 0 1 0\n }\n}\n"
                            "MOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n";
  {
    std::istringstream in(clash);
    CHECK(ban::io::parse_bvh(in, "mem.bvh").joints() == 2);
  }
  require_error<ban::ParseError>(parse(clash, ends), "mem.bvh", 11);
  // A rotation-only root with the ZXY order, checked numerically: Zrotation 90 then Xrotation 90,
  // R = Rz(90)*Rx(90), takes the child offset (0,1,0) to Rz(90)*(0,0,1) = (0,0,1).
  {
    std::istringstream in(
        head + " JOINT c\n {\n  OFFSET 0 1 0\n  CHANNELS 0\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n90 90 0\n");
    const ban::Motion m = ban::io::parse_bvh(in, "mem.bvh");
    CHECK(m.at(0, 1, 0) == Approx(0.0).margin(1e-12));
    CHECK(m.at(0, 1, 1) == Approx(0.0).margin(1e-12));
    CHECK(m.at(0, 1, 2) == Approx(1.0));
  }
}

TEST_CASE("BVH: hierarchies beyond the documented limits are LimitErrors") {
  SECTION("depth") {
    std::string text = "HIERARCHY\nROOT j0\n{\n OFFSET 0 0 0\n CHANNELS 3 Xrotation Yrotation Zrotation\n";
    const int n = 300;
    for (int i = 1; i < n; ++i) text += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\nCHANNELS 0\n";
    std::istringstream in(text);
    try {
      ban::io::parse_bvh(in, "deep.bvh");
      FAIL("no LimitError");
    } catch (const ban::LimitError& e) {
      CHECK(e.file() == "deep.bvh");
      CHECK(e.line() == 5 + 4 * 255 + 1);  // the JOINT line of the 257th level
    }
  }
  SECTION("joint count") {
    std::string text = "HIERARCHY\nROOT j0\n{\n OFFSET 0 0 0\n CHANNELS 0\n";
    for (int i = 1; i < 1100; ++i) text += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\nCHANNELS 0\n}\n";
    std::istringstream in(text);
    try {
      ban::io::parse_bvh(in, "wide.bvh");
      FAIL("no LimitError");
    } catch (const ban::LimitError& e) {
      CHECK(e.file() == "wide.bvh");
      CHECK(e.line() == 5 + 5 * 1023 + 1);  // the 1025th joint
    }
  }
  SECTION("frame count") {
    std::istringstream in(
        "HIERARCHY\nROOT r\n{\n OFFSET 0 0 0\n CHANNELS 0\n}\nMOTION\nFrames: 10000001\nFrame Time: 0.1\n");
    try {
      ban::io::parse_bvh(in, "long.bvh");
      FAIL("no LimitError");
    } catch (const ban::LimitError& e) {
      CHECK(e.line() == 8);
    }
  }
}
