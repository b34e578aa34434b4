// Joint naming conventions (ban/convention.hpp) on the real files in the data folder and on
// hand-made joint lists, and a CMU BVH clip recovered with no map like the AMC of the same take.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>

#include "ban/cmu_skeleton.hpp"
#include "ban/convention.hpp"
#include "ban/error.hpp"
#include "ban/fill/gap_report.hpp"
#include "ban/fill/method.hpp"
#include "ban/io/manifest.hpp"
#include "ban/masking.hpp"
#include "ban/metrics.hpp"

#include "support/test_data.hpp"

namespace {

std::string best(const std::vector<std::string>& names) {
  const auto ranked = ban::rank_conventions(names);
  REQUIRE(!ranked.empty());
  return ranked.front().recognised() ? ranked.front().convention->name : "none";
}

ban::Motion read(const std::string& relative, const std::string& asf = {}) {
  ban::io::LoadOptions o;
  if (!asf.empty()) o.asf = ban::test::cmu_dir() + "/" + asf;
  return ban::io::read_motion(ban::test::cmu_dir() + "/" + relative, o);
}

}  // namespace

TEST_CASE("every shipped convention reads; its rows name CMU-31 joints") {
  const auto& all = ban::shipped_conventions();
  std::vector<std::string> names;
  for (const auto& c : all) names.push_back(c.name);
  CHECK(names ==
        std::vector<std::string>{"bandai-namco", "cmu-asf", "cmu-bvh-3dsmax", "cmu-bvh", "lafan1", "mixamo", "smpl"});
  for (const auto& c : all) {
    INFO(c.name);
    CHECK(!c.description.empty());
    for (const auto& j : c.to_cmu31) CHECK(ban::cmu_skeleton().find(j.cmu31).has_value());
  }
}

TEST_CASE("a convention file's optional joints and alternative rows; malformed rows name the line") {
  const std::string dir = ban::test::scratch_dir("convention");
  const std::string path = dir + "/toy.tsv";
  auto write = [&](const std::string& rows) {
    std::ofstream(path) << "# convention: toy\n# description: a test\n" << rows;
  };
  write("Hips\troot\tsame\nToe_end\tltoes\tsame\toptional\nToe\tltoes\tnear\nToe\tlfoot\tsame\n");
  const ban::NamingConvention c = ban::read_convention(path);
  CHECK(c.joints == std::vector<std::string>{"Hips", "Toe"});
  CHECK(c.optional == std::vector<std::string>{"Toe_end"});
  REQUIRE(c.to_cmu31.size() == 4);
  CHECK(c.to_cmu31[1].joint == "Toe_end");  // file order: the End Site first, the stand-in after it
  // A malformed file: a ParseError at the row's line (two header lines first), saying what is wrong.
  auto refused = [&](const std::string& rows, std::size_t line, const std::string& what) {
    write(rows);
    try {
      ban::read_convention(path);
      FAIL("no error");
    } catch (const ban::ParseError& e) {
      CHECK(e.line() == line);
      CHECK(std::string(e.what()).find(what) != std::string::npos);
    }
  };
  refused("Hips\troot\tsame\nToe\tltoes\tnear\toptionel\n", 4, "'optional'");
  refused("Hips\troot\tsame\nToe\tltoes\tnear\nToe\tltoes\tsame\n", 5, "given twice");
  const std::vector<std::string> ends = ban::convention_end_sites();
  for (const char* tip : {"LeftToeBase_end", "Head_end", "LThumb_end", "LFingers_end", "LeftToe_end"})
    CHECK(std::count(ends.begin(), ends.end(), tip) == 1);
}

TEST_CASE("CMU BVH files with End Sites give the model every point; zero-offset End Sites are not read") {
  for (const char* take : {"bvh_samples/01_01.bvh", "bvh_samples/131_01.bvh"}) {
    INFO(take);
    const ban::Motion bvh = read(take);
    CHECK(bvh.joints() == 38);  // 31 and the toe, head, finger and thumb tips
    std::string why;
    const auto map = ban::map_onto_model(bvh, ban::cmu_skeleton(), &why);
    INFO(why);
    REQUIRE(map.has_value());
    CHECK(std::count(map->same.begin(), map->same.end(), true) == 31);
    CHECK(bvh.skeleton.name(static_cast<std::size_t>(map->source[*ban::cmu_skeleton().find("ltoes")])).find("_end") !=
          std::string::npos);
    CHECK(map->bones.passed());
  }
  const ban::Motion bvh = read("bvh_samples/02_01.bvh");  // its End Sites all have OFFSET 0 0 0
  CHECK(bvh.joints() == 31);
  const auto map = ban::map_onto_model(bvh, ban::cmu_skeleton());
  REQUIRE(map.has_value());
  CHECK(std::count(map->same.begin(), map->same.end(), true) == 24);
  ban::io::LoadOptions none;
  none.convention_end_sites = false;
  CHECK(ban::io::read_motion(ban::test::cmu_dir() + "/bvh_samples/01_01.bvh", none).joints() == 31);
}

TEST_CASE("conventions recognised on real files") {
  CHECK(best(read("bvh_samples/02_01.bvh").skeleton.names()) == "cmu-bvh");
  CHECK(best(read("bvh_samples/01_01.bvh").skeleton.names()) == "cmu-bvh");
  CHECK(best(read("bvh_samples/131_01.bvh").skeleton.names()) == "cmu-bvh-3dsmax");
  CHECK(best(read("extra_walking/02_01.amc", "asf/02.asf").skeleton.names()) == "cmu-asf");
  const std::string bandai = ban::test::data_dir() + "/bandai_namco/dataset-1_bye_feminine_001.bvh";
  CHECK(best(ban::io::read_motion(bandai, {}).skeleton.names()) == "bandai-namco");
}

TEST_CASE("conventions recognised on hand-made joint lists; prefixes ignored") {
  CHECK(best({"Hips",          "LeftUpLeg", "LeftLeg",      "LeftFoot", "LeftToe",     "RightUpLeg",
              "RightLeg",      "RightFoot", "RightToe",     "Spine",    "Spine1",      "Spine2",
              "Neck",          "Head",      "LeftShoulder", "LeftArm",  "LeftForeArm", "LeftHand",
              "RightShoulder", "RightArm",  "RightForeArm", "RightHand"}) == "lafan1");
  std::vector<std::string> mixamo;
  for (const char* n :
       {"Hips",         "LeftUpLeg",   "LeftLeg",        "LeftFoot",       "LeftToeBase",   "LeftToe_End",
        "RightUpLeg",   "RightLeg",    "RightFoot",      "RightToeBase",   "RightToe_End",  "Spine",
        "Spine1",       "Spine2",      "Neck",           "Head",           "HeadTop_End",   "LeftShoulder",
        "LeftArm",      "LeftForeArm", "LeftHand",       "LeftHandIndex1", "RightShoulder", "RightArm",
        "RightForeArm", "RightHand",   "RightHandIndex1"})
    mixamo.push_back(std::string("mixamorig:") + n);
  CHECK(best(mixamo) == "mixamo");
  CHECK(best({"pelvis",     "left_hip",    "right_hip",    "spine1",      "left_knee",     "right_knee",
              "spine2",     "left_ankle",  "right_ankle",  "spine3",      "left_foot",     "right_foot",
              "neck",       "left_collar", "right_collar", "head",        "left_shoulder", "right_shoulder",
              "left_elbow", "right_elbow", "left_wrist",   "right_wrist", "left_hand",     "right_hand"}) == "smpl");
  // A skeleton that matches nothing: the message names the closest convention and the gaps.
  const std::vector<std::string> odd = {"Hips", "LeftUpLeg", "LeftLeg", "Tail1", "Tail2", "Wing_L"};
  const auto ranked = ban::rank_conventions(odd);
  REQUIRE_FALSE(ranked.front().recognised());
  const std::string why = ban::describe(ranked.front());
  CHECK(why.find("no known naming convention: the closest is") != std::string::npos);
  CHECK(why.find("Tail1") != std::string::npos);
}

TEST_CASE("a CMU BVH clip maps onto the CMU-31 model; the bone check catches joints at the wrong points") {
  const ban::Motion bvh = read("bvh_samples/02_01.bvh");
  std::string why;
  const auto map = ban::map_onto_model(bvh, ban::cmu_skeleton(), &why);
  INFO(why);
  REQUIRE(map.has_value());
  CHECK(map->convention->name == "cmu-bvh");
  CHECK(map->bones.passed());
  CHECK(map->unmapped == std::vector<std::string>{"LHipJoint", "RHipJoint", "LowerBack", "LeftShoulder", "LThumb",
                                                  "RightShoulder", "RThumb"});
  const ban::Motion model_order = ban::to_model_order(bvh, ban::cmu_skeleton(), *map);
  CHECK(model_order.skeleton.names() == ban::cmu_skeleton().names());
  CHECK(model_order.file_unit_metres > 0.04);  // the BVH states no unit: about the ASF's 0.056 m
  CHECK(model_order.file_unit_metres < 0.08);

  // The AMC's positions under BVH names given joint by joint in the same order (hip joint named
  // LHipJoint, knee named LeftUpLeg, ...): every joint one point off along its chain.
  ban::Motion wrong = read("extra_walking/02_01.amc", "asf/02.asf");
  wrong.skeleton = ban::Skeleton(bvh.skeleton.names(), wrong.skeleton.parents());
  wrong.unit = ban::Unit::File;
  wrong.file_unit_metres = 0;
  std::string refused;
  CHECK_FALSE(ban::map_onto_model(wrong, ban::cmu_skeleton(), &refused).has_value());
  CHECK(refused.find("do not fit the model's skeleton") != std::string::npos);
}

TEST_CASE("recovering the CMU BVH of a take with no map is like recovering its AMC") {
  const ban::Motion amc = read("extra_walking/02_01.amc", "asf/02.asf");
  const ban::Motion bvh = read("bvh_samples/02_01.bvh");
  REQUIRE(amc.frames() == bvh.frames());
  double amc_sq = 0, bvh_sq = 0;
  // The same 1 s gaps (same seed, same frames) on the same points of the body.
  for (const auto& [a, b] : std::vector<std::pair<std::string, std::string>>{
           {"lfemur", "LeftLeg"}, {"rtibia", "RightFoot"}, {"lhumerus", "LeftForeArm"}}) {
    ban::MaskProtocol p = ban::parse_mask_protocol("long-gap:1");
    p.joint = a;
    const ban::Motion amc_damaged = ban::apply_mask(amc, ban::make_mask(p, amc, 5));
    p.joint = b;
    const ban::Motion bvh_damaged = ban::apply_mask(bvh, ban::make_mask(p, bvh, 5));
    ban::MethodSpec spec;
    // The map is what this checks, so with a model whose fill depends on each point's own
    // trajectory: the base run's BAN (linear input fill, no pose prior). The shipped model's pose
    // prior also reads the BVH conversion's own geometry (02_01's left elbow here: 1.37 ASF units
    // against the AMC's 0.13, session 19); scripts/bvh_vs_amc.py measures it (docs/formats.md).
    spec.method = ban::FillMethod::Ban;
    spec.recover.model_path = ban::test::source_dir() + "/models/training/ban-cmu31-base.pt";
    const ban::MethodFill ra = ban::fill_with(amc_damaged, spec), rb = ban::fill_with(bvh_damaged, spec);
    CHECK(ra.mapping.empty());
    CHECK(rb.mapping.find("recognised as cmu-bvh") != std::string::npos);
    amc_sq += std::pow(ban::score(amc, ra.motion, amc_damaged).rmse, 2);
    bvh_sq += std::pow(ban::score(bvh, rb.motion, bvh_damaged).rmse, 2);
  }
  // The BVH is the AMC scaled by 1/0.9406 (its root positions say so) with the thorax folded.
  const double amc_rmse = std::sqrt(amc_sq / 3), bvh_rmse = 0.9406 * std::sqrt(bvh_sq / 3);
  INFO("AMC " << amc_rmse << ", BVH " << bvh_rmse << " (ASF units)");
  // Measured (session 13, the fine-tuned BAN): AMC 0.623, BVH 0.573; session 19, the base run's
  // BAN: AMC 0.77, BVH 0.74. The issue asks for 5 %; three
  // gaps of one seed are too few to hold that, so the bound is 15 %. scripts/bvh_vs_amc.py measures
  // 80 gaps over two takes (docs/formats.md): within 5 % once the AMC loses the tips the BVH lacks.
  CHECK(bvh_rmse < 1.15 * amc_rmse);
  CHECK(bvh_rmse > 0.85 * amc_rmse);
}

TEST_CASE(
    "the gap report of a CMU BVH clip filled through the map: weights where the model filled, the classical ensemble "
    "elsewhere") {
  const ban::Motion bvh = read("bvh_samples/02_01.bvh");
  const std::size_t knee = *bvh.skeleton.find("LeftLeg"), hip = *bvh.skeleton.find("LHipJoint");
  ban::Motion damaged = bvh;
  for (std::size_t f = 100; f < 160; ++f) damaged.observed[f * bvh.joints() + knee] = 0;  // at a model point
  for (std::size_t f = 40; f < 70; ++f) damaged.observed[f * bvh.joints() + hip] = 0;     // at none
  for (std::size_t i = 0; i < damaged.positions.size(); ++i)
    if (!damaged.observed[i / 3]) damaged.positions[i] = std::nan("");
  const ban::MethodFill fill = ban::fill_with(damaged, ban::MethodSpec{});
  REQUIRE(fill.mapped);
  REQUIRE(fill.gaps.size() == 1);  // the knee's: the model's joints fed from the nearest point have none here
  CHECK(fill.gaps[0].joint == knee);
  CHECK(fill.gaps[0].first == 100);
  const std::vector<ban::GapReportRow> rows = ban::gap_report(damaged, fill);
  REQUIRE(rows.size() == 2);
  const ban::GapReportRow& at_none = rows[0].joint == "LHipJoint" ? rows[0] : rows[1];
  const ban::GapReportRow& at_model = rows[0].joint == "LHipJoint" ? rows[1] : rows[0];
  CHECK(at_model.joint == "LeftLeg");
  CHECK(at_model.method == "ensemble");
  CHECK(std::isfinite(at_model.expected_rmse));
  CHECK(at_model.expected_rmse > 0.0);
  CHECK(ban::weights_text(at_model).find("ban ") != std::string::npos);
  CHECK(at_none.method == "the classical ensemble");
  CHECK(std::isnan(at_none.expected_rmse));
  CHECK(at_none.weights.empty());
}

TEST_CASE("mirrored_pair_named: the first mirrored pair whose name holds a key, keys in order") {
  auto flat = [](std::vector<std::string> names) { return ban::Skeleton(names, std::vector<int>(names.size(), -1)); };
  const ban::Skeleton s = flat({"C7", "Hand_R", "r_shoulder", "L_Shoulder", "Hand_L", "RSHO", "LSHO"});
  const std::vector<std::size_t> mirror = ban::mirror_joints(s);
  const auto sho = ban::mirrored_pair_named(s, mirror, {"shoulder", "sho"});
  REQUIRE(sho);
  CHECK(sho->first == "L_Shoulder");
  CHECK(sho->second == "r_shoulder");
  const auto hand = ban::mirrored_pair_named(s, mirror, {"nothing", "hand"});
  REQUIRE(hand);
  CHECK(hand->first == "Hand_L");
  CHECK(hand->second == "Hand_R");
  CHECK(ban::mirrored_pair_named(s, mirror, {"sho"})->first == "L_Shoulder");
  CHECK_FALSE(ban::mirrored_pair_named(s, mirror, {"c7", "knee"}));
  CHECK_THROWS_AS(ban::mirrored_pair_named(s, {0, 1}, {"sho"}), ban::ArgumentError);
}
