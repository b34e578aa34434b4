#include <catch2/catch.hpp>

#include "ban/error.hpp"
#include "ban/skeleton.hpp"

TEST_CASE("skeleton lists bones as (parent, child) and finds joints by name") {
  ban::Skeleton s({"root", "spine", "head", "arm"}, {-1, 0, 1, 1});
  REQUIRE(s.size() == 4);
  REQUIRE(s.bones() == std::vector<std::pair<int, int>>{{0, 1}, {1, 2}, {1, 3}});
  REQUIRE(s.index("head") == 2);
  REQUIRE(!s.find("tail"));
  REQUIRE_THROWS_AS(s.index("tail"), ban::SkeletonError);
}

TEST_CASE("skeleton refuses duplicates, empty names and parents after children") {
  REQUIRE_THROWS_AS(ban::Skeleton({"a", "a"}, {-1, 0}), ban::ArgumentError);
  REQUIRE_THROWS_AS(ban::Skeleton({"a", ""}, {-1, 0}), ban::ArgumentError);
  REQUIRE_THROWS_AS(ban::Skeleton({"a", "b"}, {1, -1}), ban::ArgumentError);
  REQUIRE_THROWS_AS(ban::Skeleton({"a", "b"}, {-1}), ban::ArgumentError);
}

TEST_CASE("errors carry file and line and say both in what()") {
  ban::ParseError e("bad number 'x'", "clip.amc", 12);
  REQUIRE(e.kind() == ban::ErrorKind::Parse);
  REQUIRE(e.file() == "clip.amc");
  REQUIRE(e.line() == 12);
  REQUIRE(std::string(e.what()) == "clip.amc:12: bad number 'x'");
  REQUIRE(e.message() == "bad number 'x'");
}

TEST_CASE("mirror_joints pairs left and right joints under every shipped naming style") {
  auto mirror_names = [](const ban::Skeleton& s) {
    std::vector<std::string> out;
    for (std::size_t j : ban::mirror_joints(s)) out.push_back(s.name(j));
    return out;
  };
  // CMU ASF: a leading l/r; "lowerback" and "root" have no partner.
  const ban::Skeleton asf({"root", "lfemur", "rfemur", "lowerback"}, {-1, 0, 0, 0});
  CHECK(mirror_names(asf) == std::vector<std::string>{"root", "rfemur", "lfemur", "lowerback"});
  // Bandai Namco suffixes, BVH/Mixamo prefixes with a namespace, SMPL.
  const ban::Skeleton bn({"Hips", "Hand_L", "Hand_R", "Spine"}, {-1, 0, 0, 0});
  CHECK(mirror_names(bn) == std::vector<std::string>{"Hips", "Hand_R", "Hand_L", "Spine"});
  const ban::Skeleton mix({"mixamorig:Hips", "mixamorig:RightArm", "mixamorig:LeftArm"}, {-1, 0, 0});
  CHECK(mirror_names(mix) == std::vector<std::string>{"mixamorig:Hips", "mixamorig:LeftArm", "mixamorig:RightArm"});
  const ban::Skeleton smpl({"pelvis", "left_hip", "right_hip", "left_knee"}, {-1, 0, 0, 1});
  CHECK(mirror_names(smpl) == std::vector<std::string>{"pelvis", "right_hip", "left_hip", "left_knee"});
  // Marker names: upper-case L/R prefixes (Plug-in Gait, CMU), and names that differ in letter
  // case as well as side (OpenCap's "r_knee" and "L_knee"); an unpaired right marker stays.
  const ban::Skeleton pig({"LSHO", "RSHO", "C7"}, {-1, -1, -1});
  CHECK(mirror_names(pig) == std::vector<std::string>{"RSHO", "LSHO", "C7"});
  const ban::Skeleton oc({"r_knee", "L_knee", "r.ASIS", "L.ASIS", "r_thigh5"}, {-1, -1, -1, -1, -1});
  CHECK(mirror_names(oc) == std::vector<std::string>{"L_knee", "r_knee", "L.ASIS", "r.ASIS", "r_thigh5"});
  // The map is an involution.
  const std::vector<std::size_t> m = ban::mirror_joints(bn);
  for (std::size_t j = 0; j < m.size(); ++j) CHECK(m[m[j]] == j);
}
