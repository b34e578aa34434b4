// Hostile model files that get past the container checksum (re-sealed after tampering, as an
// attacker or a buggy tool would): every mutation of the metadata and the weights must load or
// raise a ban::Error (CheckpointError / SkeletonError), never crash, hang, allocate without
// bound or throw anything else. The typed loader is not fuzzed (it links LibTorch; see
// docs/dev/fuzzing.md); this sweep runs it, and under scripts/test-sanitize.sh with ASan/UBSan.
// (REQUIRE only: <torch/torch.h> brings glog, whose CHECK macro replaces Catch's.)
#include <catch2/catch.hpp>
#include <torch/torch.h>

#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "ban/error.hpp"
#include "ban/train/checkpoint.hpp"
#include "ban/train/checkpoint_file.hpp"
#include "ban/util/atomic_file.hpp"
#include "support/test_data.hpp"

using nlohmann::json;

namespace {

ban::ModelInfo small_info() {
  ban::ModelInfo info;
  info.skeleton = ban::Skeleton({"root", "a", "b"}, {-1, 0, 1});
  info.options = ban::BanModelOptions(9, 8).hidden_size(6).attention_size(5).dropout(0.0);
  info.fps = 30;
  info.normaliser = ban::Normaliser(torch::arange(9, torch::kFloat64).view({3, 3}), 2.5);
  return info;
}

ban::CheckpointSections saved_sections() {
  const std::string dir = ban::test::scratch_dir("checkpoint_hostile");
  torch::manual_seed(3);
  ban::ModelInfo info = small_info();
  ban::BanModel model(info.options);
  ban::TrainingState state;
  state.step = 5;
  state.optimizer = "opaque";
  ban::save_checkpoint(dir + "/m.pt", info, model, &state);
  return ban::read_checkpoint_file(dir + "/m.pt");
}

// Loads re-sealed sections; returns "ok" or the error kind. Anything but a ban::Error fails.
std::string outcome(const ban::CheckpointSections& sections) {
  try {
    ban::load_checkpoint_bytes(ban::serialize_checkpoint(sections), "hostile.pt");
    return "ok";
  } catch (const ban::Error& e) {
    REQUIRE(e.file() == "hostile.pt");
    return ban::to_string(e.kind());
  } catch (const std::exception& e) {
    FAIL("not a ban::Error: " << e.what());
  }
  return "unreachable";
}

ban::CheckpointSections with_meta(ban::CheckpointSections sections, const json& meta) {
  sections.set("meta", meta.dump());
  return sections;
}

}  // namespace

TEST_CASE("Hostile model files: every metadata leaf replaced by a wrong value") {
  const ban::CheckpointSections good = saved_sections();
  REQUIRE(outcome(good) == "ok");
  const json meta = json::parse(good.at("meta"));
  const json flat = meta.flatten();
  const std::vector<json> replacements{
      json(nullptr), json(1e100), json(-1),      json(0),        json(1.5),
      json(true),    json("x"),   json::array(), json::object(), json(std::numeric_limits<std::int64_t>::max()),
      json(-1e308)};
  std::size_t refused = 0, loads = 0;
  for (const auto& [pointer, value] : flat.items()) {
    for (const json& r : replacements) {
      json bad = meta;
      bad[json::json_pointer(pointer)] = r;
      INFO("meta " << pointer << " = " << r.dump());
      const std::string result = outcome(with_meta(good, bad));
      ++loads;
      if (result != "ok") ++refused;
    }
  }
  INFO(refused << " of " << loads << " refused");
  REQUIRE(refused > loads / 2);  // most wrong values are refused; free-form ones ("training") load
}

TEST_CASE("Hostile model files: every metadata key removed") {
  const ban::CheckpointSections good = saved_sections();
  const json meta = json::parse(good.at("meta"));
  for (const char* key : {"format", "version", "library_version", "model", "skeleton", "fps", "window", "preprocess",
                          "normaliser", "training"}) {
    json bad = meta;
    bad.erase(key);
    INFO("without " << key);
    REQUIRE(outcome(with_meta(good, bad)) == std::string("checkpoint error"));
  }
  for (const char* key : {"input_size", "hidden_size", "attention_size", "dropout", "input_feeding"}) {
    json bad = meta;
    bad["model"].erase(key);
    INFO("without model." << key);
    REQUIRE(outcome(with_meta(good, bad)) == std::string("checkpoint error"));
  }
}

TEST_CASE("Hostile model files: huge model options are refused before anything is allocated") {
  const ban::CheckpointSections good = saved_sections();
  const json meta = json::parse(good.at("meta"));
  for (const char* key : {"hidden_size", "attention_size"}) {
    json bad = meta;
    bad["model"][key] = 1 << 20;
    INFO(key);
    try {
      ban::load_checkpoint_bytes(ban::serialize_checkpoint(with_meta(good, bad)), "huge.pt");
      FAIL("loaded");
    } catch (const ban::CheckpointError& e) {
      REQUIRE_THAT(e.what(), Catch::Contains("too small for the model options"));
    }
  }
  // A skeleton whose parents point forward or out of range.
  json bad = meta;
  bad["skeleton"]["parents"] = {-1, 2, 7};
  REQUIRE(outcome(with_meta(good, bad)) == std::string("checkpoint error"));
  bad["skeleton"]["parents"] = {-1, 0, 1e100};
  REQUIRE(outcome(with_meta(good, bad)) == std::string("checkpoint error"));
}

TEST_CASE("Hostile model files: tampered weights and trainer sections") {
  const ban::CheckpointSections good = saved_sections();
  const std::string weights = good.at("weights");
  std::size_t refused = 0;
  for (std::size_t n = 0; n < weights.size(); n += weights.size() / 40 + 1) {
    ban::CheckpointSections bad = good;
    bad.set("weights", weights.substr(0, n));
    INFO("weights truncated to " << n);
    if (outcome(bad) != "ok") ++refused;
  }
  REQUIRE(refused >= 40);  // a truncated archive never loads
  for (std::size_t i = 0; i < weights.size(); i += weights.size() / 150 + 1) {
    for (unsigned char mask : {0x01, 0x80, 0xff}) {
      ban::CheckpointSections bad = good;
      std::string w = weights;
      w[i] = static_cast<char>(static_cast<unsigned char>(w[i]) ^ mask);
      bad.set("weights", w);
      INFO("weights byte " << i << " ^ " << int(mask));
      outcome(bad);  // a flipped float loads (the container checksum is what catches it); others are refused
    }
  }
  for (const char* trainer : {"", "{", "[]", R"({"step":-1,"seconds":0,"best_step":0,"config":{}})",
                              R"({"step":1e100,"seconds":0,"best_step":0,"config":{}})"}) {
    ban::CheckpointSections bad = good;
    bad.set("trainer", trainer);
    INFO("trainer " << trainer);
    REQUIRE(outcome(bad) == std::string("checkpoint error"));
  }
}

TEST_CASE("Hostile normaliser JSON: floats, huge and negative integers are refused, not cast") {
  // get<int>() on these is an undefined cast (caught by -fsanitize=float-cast-overflow).
  const json good = json::parse(small_info().normaliser.to_json());
  const ban::CheckpointSections sections = saved_sections();
  REQUIRE(ban::Normaliser::from_json(good.dump()).joints() == 3);
  const std::vector<json> bad_integers{json(1e100),
                                       json(-1e308),
                                       json(1.5),
                                       json(1.0),
                                       json(-1),
                                       json(0),
                                       json(std::numeric_limits<std::uint64_t>::max()),
                                       json(std::numeric_limits<std::int64_t>::min()),
                                       json("1"),
                                       json(nullptr),
                                       json(true)};
  for (const char* key : {"version", "joints"}) {
    for (const json& value : bad_integers) {
      json bad = good;
      bad[key] = value;
      INFO(key << " = " << value.dump());
      REQUIRE_THROWS_AS(ban::Normaliser::from_json(bad.dump()), ban::ParseError);
      // ... and inside a model file, a CheckpointError naming the file.
      json meta = json::parse(sections.at("meta"));
      meta["normaliser"] = bad;
      REQUIRE(outcome(with_meta(sections, meta)) == std::string("checkpoint error"));
    }
  }
  json wrong_rows = good;
  wrong_rows["joints"] = 4;  // an integer, but not the number of rows
  REQUIRE_THROWS_AS(ban::Normaliser::from_json(wrong_rows.dump()), ban::ParseError);
  json nan_mean = good;
  nan_mean["mean"][0][0] = std::numeric_limits<double>::quiet_NaN();  // dumped as null: not a number
  REQUIRE_THROWS_AS(ban::Normaliser::from_json(nan_mean.dump()), ban::ParseError);
}
