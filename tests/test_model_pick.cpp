// The model picked by the clip's skeleton (ban/recover/model_pick.hpp): installed model sets,
// exact name match, the naming-convention map with its bone check, and none with a reason.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ban/cmu_skeleton.hpp"
#include "ban/error.hpp"
#include "ban/io/bvh.hpp"
#include "ban/io/manifest.hpp"
#include "ban/recover/model_pick.hpp"
#include "ban/train/checkpoint_file.hpp"
#include "support/test_data.hpp"

namespace fs = std::filesystem;

namespace {

// A model file with nothing but the meta section pick_model reads (no weights).
void write_meta_only_model(const std::string& path, const ban::Skeleton& skeleton) {
  ban::CheckpointSections sections;
  const nlohmann::json meta{{"format", "ban-model"},
                            {"fps", 30.0},
                            {"skeleton", {{"names", skeleton.names()}, {"parents", skeleton.parents()}}}};
  sections.set("meta", meta.dump());
  ban::write_checkpoint_file(path, sections);
}

}  // namespace

TEST_CASE("installed_models: the shipped CMU-31 set with its LSTM and pose dictionary") {
  const std::vector<ban::InstalledModel> models = ban::installed_models();
  REQUIRE(!models.empty());
  const auto cmu = std::find_if(models.begin(), models.end(), [](const auto& m) { return m.tag == "cmu31"; });
  REQUIRE(cmu != models.end());
  CHECK(cmu->skeleton.names() == ban::cmu_skeleton().names());
  CHECK(cmu->fps == 30.0);
  CHECK(fs::path(cmu->lstm).filename() == "lstm-cmu31.pt");
  CHECK(fs::path(cmu->dictionary).filename() == "sr-l1-cmu31.json");
  // The Bandai Namco set (CC BY-NC), whose card adds the clip's own fills.
  const auto bn = std::find_if(models.begin(), models.end(), [](const auto& m) { return m.tag == "bn22"; });
  REQUIRE(bn != models.end());
  CHECK(bn->skeleton.size() == 22);
  CHECK(fs::path(bn->lstm).filename() == "lstm-bn22.pt");
  CHECK(fs::path(bn->dictionary).filename() == "sr-l1-bn22.json");
  CHECK(bn->card.clip_fills);
  CHECK_FALSE(cmu->card.clip_fills);
  CHECK(ban::model_tag("/a/b/ban-bn22.pt") == "bn22");
  CHECK(ban::model_tag("/a/b/model.pt").empty());
}

TEST_CASE("pick_model: same joints first, then the naming convention, else none with the reason") {
  const std::vector<ban::InstalledModel> shipped = ban::installed_models();
  const ban::Motion amc = ban::io::read_motion(ban::test::cmu_dir() + "/running/09_01.amc");
  ban::ModelPick pick = ban::pick_model(amc, shipped);
  REQUIRE(pick.model);
  CHECK(pick.model->tag == "cmu31");
  CHECK_FALSE(pick.by_convention);

  // The CMU BVH conversion: other names, mapped through the convention.
  const ban::Motion bvh = ban::io::read_bvh(ban::test::cmu_dir() + "/bvh_samples/02_01.bvh");
  pick = ban::pick_model(bvh, shipped);
  REQUIRE(pick.model);
  CHECK(pick.model->tag == "cmu31");
  CHECK(pick.by_convention);

  // A Bandai Namco clip gets the shipped Bandai Namco set, and fits no CMU model: the message
  // names it and what is missing.
  const ban::Motion bn = ban::io::read_bvh(ban::test::data_dir() + "/bandai_namco/dataset-1_kick_normal_001.bvh");
  pick = ban::pick_model(bn, shipped);
  REQUIRE(pick.model);
  CHECK(pick.model->tag == "bn22");
  CHECK_FALSE(pick.by_convention);
  std::vector<ban::InstalledModel> cmu_only;
  for (const auto& m : shipped)
    if (m.tag == "cmu31") cmu_only.push_back(m);
  pick = ban::pick_model(bn, cmu_only);
  CHECK_FALSE(pick.model);
  CHECK_THAT(pick.message, Catch::Contains("cmu31") && Catch::Contains("missing"));
  CHECK_THAT(ban::pick_model(bn, {}).message, Catch::Contains("no model is installed"));

  // ... until a model of its skeleton is installed in another folder; the first folder's sets
  // come first, a tag found twice keeps the first, and a member the set lacks stays empty.
  const std::string dir = ban::test::scratch_dir("model_pick_extra");
  write_meta_only_model(dir + "/ban-bn22.pt", bn.skeleton);
  std::vector<ban::InstalledModel> both = ban::installed_models({dir, ban::test::source_dir() + "/models"});
  REQUIRE(both.size() >= 2);
  CHECK(both.front().tag == "bn22");
  CHECK(both.front().ban == dir + "/ban-bn22.pt");
  CHECK(both.front().lstm.empty());
  CHECK(std::count_if(both.begin(), both.end(), [](const auto& m) { return m.tag == "bn22"; }) == 1);
  pick = ban::pick_model(bn, both);
  REQUIRE(pick.model);
  CHECK(pick.model->tag == "bn22");
  pick = ban::pick_model(amc, both);
  REQUIRE(pick.model);
  CHECK(pick.model->tag == "cmu31");
}

TEST_CASE("pick_model: OpenCap trials get the shipped marker model, in either marker order") {
  // Shipped in models/markers/, one of the folders searched by default.
  const std::vector<ban::InstalledModel> shipped = ban::installed_models();
  CHECK(std::count_if(shipped.begin(), shipped.end(), [](const auto& m) { return m.tag == "opencap51"; }) == 1);
  const std::string root = ban::test::data_dir() + "/markers/opencap51/";
  const ban::Motion a = ban::io::read_motion(root + "subjA_AddBio_Expert1/walking1.trc");
  const ban::Motion b = ban::io::read_motion(root + "subjB_nimble_Subject4/walking1.trc");
  REQUIRE(a.skeleton.names() != b.skeleton.names());
  ban::ModelPick pick = ban::pick_model(a, shipped);
  REQUIRE(pick.model);
  CHECK(pick.model->tag == "opencap51");
  CHECK(pick.model->fps == 50.0);
  CHECK(pick.model->dictionary.empty());  // the default then adds SR-L1, PCA and LRMC over the clip
  CHECK_FALSE(pick.by_convention);
  pick = ban::pick_model(b, shipped);
  REQUIRE(pick.model);
  CHECK(pick.model->tag == "opencap51");
  CHECK_THAT(pick.message, Catch::Contains("another order"));
  // The CMU 41-marker set is another marker set: no model.
  const ban::Motion cmu41 = ban::io::read_motion(ban::test::data_dir() + "/markers/cmu41/01_01.c3d");
  CHECK_FALSE(ban::pick_model(cmu41, shipped).model);
}

TEST_CASE("describe_model_file: a damaged model file is a CheckpointError naming it") {
  const std::string dir = ban::test::scratch_dir("model_pick_bad");
  ban::CheckpointSections sections;
  sections.set("meta", "{\"skeleton\": 3}");
  ban::write_checkpoint_file(dir + "/ban-bad.pt", sections);
  try {
    (void)ban::describe_model_file(dir + "/ban-bad.pt");
    FAIL("no error");
  } catch (const ban::CheckpointError& e) {
    CHECK(e.file() == dir + "/ban-bad.pt");
  }
  CHECK_THROWS_AS(ban::installed_models({dir}), ban::CheckpointError);
  CHECK(ban::installed_models({dir + "/no-such-folder"}).empty());
}

TEST_CASE("describe_model_file: the card beside a model says whether the clip's own fills join its set") {
  const std::string dir = ban::test::scratch_dir("model_pick_card");
  write_meta_only_model(dir + "/ban-sk.pt", ban::cmu_skeleton());
  CHECK_FALSE(ban::describe_model_file(dir + "/ban-sk.pt").card.clip_fills);  // no card
  auto card = [&](const std::string& text) {
    std::ofstream(dir + "/ban-sk.card.json") << text;
    return dir + "/ban-sk.pt";
  };
  CHECK(ban::describe_model_file(card(R"({"name": "x", "clip_fills": true})")).card.clip_fills);
  CHECK_FALSE(ban::describe_model_file(card(R"({"name": "x"})")).card.clip_fills);
  CHECK_FALSE(ban::describe_model_file(card(R"({"clip_fills": false})")).card.clip_fills);
  // The BAN member's prior: the card's, else the CMU-31 BAN's before the pose prior.
  const ban::ModelCard none = ban::describe_model_file(card(R"({"name": "x"})")).card;
  CHECK(none.ban_prior_metres == 0.034);
  CHECK(none.ban_prior_metres_per_second == 0.023);
  // A model file of another name has no tag (no members beside it) but still its own card.
  write_meta_only_model(dir + "/mine.pt", ban::cmu_skeleton());
  std::ofstream(dir + "/mine.card.json") << R"({"name": "mine", "clip_fills": true, "ban_prior": [0.03, 0.002]})";
  const ban::InstalledModel mine = ban::describe_model_file(dir + "/mine.pt");
  CHECK(mine.tag.empty());
  CHECK(mine.card.name == "mine");
  CHECK(mine.card.clip_fills);
  CHECK(mine.card.ban_prior_metres == 0.03);
  const ban::ModelCard fitted = ban::describe_model_file(card(R"({"ban_prior": [0.02, 0.001]})")).card;
  CHECK(fitted.ban_prior_metres == 0.02);
  CHECK(fitted.ban_prior_metres_per_second == 0.001);
  for (const char* bad :
       {R"({"clip_fills": "yes"})", R"({"clip_fills": tru})", R"({"ban_prior": [0.02]})", R"({"ban_prior": [0, 0.01]})",
        R"({"ban_prior": [0.02, -1]})", R"({"ban_prior": "0.02"})", R"({"ban_prior": [0.02, "x"]})"}) {
    try {
      (void)ban::describe_model_file(card(bad));
      FAIL("no error for " << bad);
    } catch (const ban::ParseError& e) {
      CHECK(e.file() == dir + "/ban-sk.card.json");
    }
  }
}
