#include <catch2/catch.hpp>
#include <torch/torch.h>

#include <fstream>

#include "ban/error.hpp"
#include "ban/train/checkpoint.hpp"
#include "ban/train/checkpoint_file.hpp"
#include "ban/util/atomic_file.hpp"
#include "support/test_data.hpp"

namespace {

ban::ModelInfo small_info() {
  ban::ModelInfo info;
  std::vector<std::string> names{"root", "a", "b"};
  info.skeleton = ban::Skeleton(names, {-1, 0, 1});
  info.options =
      ban::BanModelOptions(9, 8).hidden_size(6).attention_size(5).dropout(0.0).mask_as_input(true).input_fill(
          ban::nn::InputFill::Linear);
  info.fps = 30;
  info.normaliser = ban::Normaliser(torch::arange(9, torch::kFloat64).view({3, 3}), 2.5);
  info.training_json = R"({"steps": 3})";
  return info;
}

}  // namespace

TEST_CASE("save -> load gives the same options, statistics and outputs") {
  const std::string dir = ban::test::scratch_dir("checkpoint");
  torch::manual_seed(1);
  ban::ModelInfo info = small_info();
  ban::BanModel model(info.options);
  model->eval();
  ban::save_checkpoint(dir + "/m.pt", info, model);
  auto loaded = ban::load_checkpoint(dir + "/m.pt");
  REQUIRE(loaded.info.skeleton == info.skeleton);
  REQUIRE(loaded.info.options.hidden_size() == 6);
  REQUIRE(loaded.info.options.attention_size() == 5);
  REQUIRE(loaded.info.options.mask_as_input());
  REQUIRE(loaded.info.options.input_fill() == ban::nn::InputFill::Linear);
  REQUIRE(loaded.info.normaliser.scale() == 2.5);
  REQUIRE(torch::equal(loaded.info.normaliser.mean(), info.normaliser.mean()));
  REQUIRE(!loaded.state);
  auto x = torch::randn({2, 8, 9});
  auto m = torch::rand({2, 8, 9}).gt(0.3).to(torch::kFloat32);
  REQUIRE(torch::equal(model->forward(x, m), loaded.model->forward(x, m)));
}

TEST_CASE("a model file for another skeleton is refused, naming the joints") {
  const std::string dir = ban::test::scratch_dir("checkpoint_skeleton");
  ban::ModelInfo info = small_info();
  ban::BanModel model(info.options);
  ban::save_checkpoint(dir + "/m.pt", info, model);
  ban::Skeleton other({"root", "a", "tail"}, {-1, 0, 1});
  REQUIRE_THROWS_WITH(ban::load_checkpoint(dir + "/m.pt", &other),
                      Catch::Contains("another skeleton") && Catch::Contains("tail"));
  REQUIRE_THROWS_AS(ban::load_checkpoint(dir + "/m.pt", &other), ban::SkeletonError);
}

TEST_CASE("truncated, flipped, foreign and inconsistent model files are refused") {
  const std::string dir = ban::test::scratch_dir("checkpoint_bad");
  ban::ModelInfo info = small_info();
  ban::BanModel model(info.options);
  ban::save_checkpoint(dir + "/m.pt", info, model);
  const std::string bytes = ban::read_file(dir + "/m.pt");
  for (std::size_t n : {std::size_t{0}, std::size_t{7}, bytes.size() / 2, bytes.size() - 1}) {
    REQUIRE_THROWS_AS(ban::load_checkpoint_bytes(bytes.substr(0, n), "cut.pt"), ban::CheckpointError);
  }
  for (std::size_t i = 0; i < bytes.size(); i += bytes.size() / 50 + 1) {
    std::string bad = bytes;
    bad[i] = static_cast<char>(bad[i] ^ 0x01);
    REQUIRE_THROWS_AS(ban::load_checkpoint_bytes(bad, "flip.pt"), ban::CheckpointError);
  }
  // A torch archive of the weights alone (what torch::save writes) is not a libban model file.
  std::ostringstream os;
  torch::serialize::OutputArchive archive;
  model->save(archive);
  archive.save_to(os);
  REQUIRE_THROWS_WITH(ban::load_checkpoint_bytes(os.str(), "torch.pt"), Catch::Contains("not a libban model file"));
  // A well-formed container whose weights do not match its options.
  auto sections = ban::parse_checkpoint(bytes, "m.pt");
  ban::BanModel bigger(ban::BanModelOptions(9, 8).hidden_size(7).attention_size(5).mask_as_input(true));
  torch::serialize::OutputArchive wrong;
  bigger->save(wrong);
  std::ostringstream ws;
  wrong.save_to(ws);
  sections.set("weights", ws.str());
  REQUIRE_THROWS_WITH(ban::load_checkpoint_bytes(ban::serialize_checkpoint(sections), "mismatch.pt"),
                      Catch::Contains("do not match"));
  // Metadata that is not JSON.
  auto broken = ban::parse_checkpoint(bytes, "m.pt");
  broken.set("meta", "{not json");
  REQUIRE_THROWS_AS(ban::load_checkpoint_bytes(ban::serialize_checkpoint(broken), "meta.pt"), ban::CheckpointError);
}
