// The trainer on a few real CMU clips with a tiny model: it learns, logs, keeps the best model,
// and a resumed run continues exactly where the interrupted one stopped.
#include <catch2/catch.hpp>
#include <torch/torch.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "ban/error.hpp"
#include "ban/nn/input_fill.hpp"
#include "ban/nn/pose_prior.hpp"
#include "ban/train/checkpoint.hpp"
#include "ban/train/trainer.hpp"
#include "support/test_data.hpp"

namespace {

ban::TrainerOptions tiny(const std::string& dir, const std::string& name) {
  return ban::TrainerOptions()
      .data_dir(ban::test::cmu_dir())
      .out(dir + "/" + name + ".pt")
      .preset(ban::Preset::Tiny)
      .window(32)
      .stride(16)
      .batch_size(8)
      .max_clips(6)
      .val_every(10)
      .log_every(5)
      .progress(false)
      .val_protocols({"long-gap:0.5", "random:0.4"})
      .seed(5);
}

void require_same_weights(ban::BanModel& a, ban::BanModel& b) {
  auto pa = a->named_parameters(), pb = b->named_parameters();
  REQUIRE(pa.size() == pb.size());
  for (const auto& item : pa) {
    INFO(item.key());
    REQUIRE(torch::allclose(item.value(), pb[item.key()], 1e-6, 1e-7));
  }
}

}  // namespace

TEST_CASE("training writes a best model, a resumable state and a JSONL log") {
  const std::string dir = ban::test::scratch_dir("train_basic");
  auto o = tiny(dir, "m").max_steps(30).log_path(dir + "/log.jsonl");
  const ban::TrainResult r = ban::train(o);
  REQUIRE(r.step == 30);
  REQUIRE(std::filesystem::exists(dir + "/m.pt"));
  REQUIRE(std::filesystem::exists(dir + "/m.pt.train"));
  REQUIRE(r.last_validation.size() == 2);
  REQUIRE(r.best_step > 0);
  REQUIRE(std::isfinite(r.best_score));
  // Log: 6 step lines (every 5 steps), 3 validations, 1 end line, all valid JSON.
  std::ifstream log(dir + "/log.jsonl");
  std::string line;
  int steps = 0, vals = 0, ends = 0;
  while (std::getline(log, line)) {
    const auto j = nlohmann::json::parse(line);
    const std::string type = j.at("type");
    if (type == "step") {
      ++steps;
      REQUIRE(j.contains("loss"));
      REQUIRE(j.contains("lr"));
      REQUIRE(j.contains("seconds"));
    }
    vals += type == "val";
    ends += type == "end";
  }
  REQUIRE(steps == 6);
  REQUIRE(vals == 3);
  REQUIRE(ends == 1);
  // The best model loads for inference and carries no optimizer state; the state file does.
  auto best = ban::load_checkpoint(dir + "/m.pt");
  REQUIRE(!best.state);
  REQUIRE(best.info.skeleton.size() == 31);
  auto st = ban::load_checkpoint(dir + "/m.pt.train");
  REQUIRE(st.state);
  REQUIRE(st.state->step == 30);
  REQUIRE(!st.state->optimizer.empty());
}

TEST_CASE("a resumed run continues from the same step with the same optimizer state") {
  const std::string dir = ban::test::scratch_dir("train_resume");
  // Uninterrupted: 24 steps.
  ban::train(tiny(dir, "straight").max_steps(24));
  // Interrupted at 12, then resumed to 24.
  ban::train(tiny(dir, "split").max_steps(12));
  auto half = ban::load_checkpoint(dir + "/split.pt.train");
  REQUIRE(half.state->step == 12);
  const ban::TrainResult r = ban::train(tiny(dir, "split").max_steps(24).resume(true));
  REQUIRE(r.step == 24);
  auto a = ban::load_checkpoint(dir + "/straight.pt.train");
  auto b = ban::load_checkpoint(dir + "/split.pt.train");
  require_same_weights(a.model, b.model);
  // (Equal weights after 12 further Adam steps also show the moment estimates were restored.)
  // Changing a training option on resume is refused.
  REQUIRE_THROWS_AS(ban::train(tiny(dir, "split").max_steps(30).resume(true).seed(6)), ban::ArgumentError);
  REQUIRE_THROWS_AS(ban::train(tiny(dir, "split").max_steps(30).resume(true).dropout(0.2)), ban::ArgumentError);
  // Resuming without a state file is refused.
  REQUIRE_THROWS_AS(ban::train(tiny(dir, "absent").max_steps(5).resume(true)), ban::ArgumentError);
}

TEST_CASE("a resumed run uses the learning rate asked for now (annealing), not the stored one") {
  const std::string dir = ban::test::scratch_dir("train_resume_lr");
  ban::train(tiny(dir, "m").max_steps(6));
  auto before = ban::load_checkpoint(dir + "/m.pt.train");
  // Six more steps at a learning rate of 1e-12 move no weight by more than ~1e-11; at the stored
  // 1e-3 (what Optimizer::load alone would keep) Adam moves every weight by ~1e-3 per step.
  ban::train(tiny(dir, "m").max_steps(12).resume(true).learning_rate(1e-12).log_path(dir + "/log.jsonl"));
  auto after = ban::load_checkpoint(dir + "/m.pt.train");
  REQUIRE(after.state->step == 12);
  auto pa = before.model->named_parameters(), pb = after.model->named_parameters();
  for (const auto& item : pa) {
    INFO(item.key());
    REQUIRE((item.value() - pb[item.key()]).abs().max().item<double>() < 1e-9);
  }
  std::ifstream log(dir + "/log.jsonl");
  std::string line;
  int steps = 0;
  while (std::getline(log, line)) {
    const auto j = nlohmann::json::parse(line);
    if (j.at("type") == "step") {
      ++steps;
      REQUIRE(j.at("lr").get<double>() == 1e-12);
    }
  }
  REQUIRE(steps > 0);
}

TEST_CASE("the dropout option overrides the preset's and is stored in the model file") {
  const std::string dir = ban::test::scratch_dir("train_dropout");
  ban::train(tiny(dir, "d").max_steps(2).dropout(0.25));
  REQUIRE(ban::load_checkpoint(dir + "/d.pt.train").info.options.dropout() == 0.25);
  ban::train(tiny(dir, "p").max_steps(2));
  REQUIRE(ban::load_checkpoint(dir + "/p.pt.train").info.options.dropout() == 0.0);  // the tiny preset's
}

TEST_CASE("a tiny model learns: the training loss falls") {
  // (The model's own tests show a tiny model overfitting one batch by > 90 %; here the data
  // and masks change every step, so the fall over 120 steps is smaller.)
  const std::string dir = ban::test::scratch_dir("train_learns");
  // With the paper's zero input fill the first losses are large (the missing entries' variance).
  const ban::TrainResult r =
      ban::train(tiny(dir, "m").max_steps(120).val_every(0).learning_rate(3e-3).input_fill(ban::nn::InputFill::Zeros));
  INFO("first " << r.first_loss << " last " << r.last_loss);
  REQUIRE(r.last_loss < 0.8 * r.first_loss);
}

TEST_CASE("--init fine-tunes from a model file: its weights and options, a fresh step count") {
  const std::string dir = ban::test::scratch_dir("train_init");
  ban::train(tiny(dir, "base").max_steps(4));
  auto base = ban::load_checkpoint(dir + "/base.pt.train");
  // Four steps at lr 1e-12 from the base model's weights: the weights stay the base's, even
  // with another hidden size asked for (the model's options win), and the step count restarts.
  ban::train(tiny(dir, "ft")
                 .max_steps(4)
                 .init(dir + "/base.pt.train")
                 .learning_rate(1e-12)
                 .hidden_size(24)
                 .rotate_probability(1.0));
  auto ft = ban::load_checkpoint(dir + "/ft.pt.train");
  REQUIRE(ft.state->step == 4);
  REQUIRE(ft.info.options.hidden_size() == base.info.options.hidden_size());
  auto pa = base.model->named_parameters(), pb = ft.model->named_parameters();
  for (const auto& item : pa) {
    INFO(item.key());
    REQUIRE((item.value() - pb[item.key()]).abs().max().item<double>() < 1e-9);
  }
  CHECK_THROWS_AS(
      ban::train(tiny(dir, "bad").max_steps(1).init(dir + "/base.pt.train").architecture(ban::Architecture::Lstm)),
      ban::ArgumentError);
  CHECK_THROWS_AS(ban::train(tiny(dir, "bad2").max_steps(1).init(dir + "/base.pt.train").window(48)),
                  ban::ArgumentError);
}

TEST_CASE("--pose-prior: fitted on the training frames, logged, and --init widens a model without changing it") {
  const std::string dir = ban::test::scratch_dir("train_pose_prior");
  ban::train(tiny(dir, "base").max_steps(3));
  auto base = ban::load_checkpoint(dir + "/base.pt.train");
  REQUIRE_FALSE(base.info.options.pose_prior());
  // One step at lr 1e-12 from the base model, widened: the new channels and the output layer
  // start at 0, so the widened model's output is the prior's estimate.
  ban::train(tiny(dir, "wide")
                 .max_steps(1)
                 .init(dir + "/base.pt.train")
                 .learning_rate(1e-12)
                 .pose_prior(true)
                 .log_path(dir + "/wide.jsonl"));
  auto wide = ban::load_checkpoint(dir + "/wide.pt.train");
  REQUIRE(wide.info.options.pose_prior());
  const ban::nn::PosePrior prior = wide.model->pose_prior();
  REQUIRE(prior.cov.size(0) == 93);
  // The root is the local frame's origin (no variance); every other coordinate varies.
  REQUIRE(prior.cov.diagonal().slice(0, 0, 3).abs().max().item<double>() < 1e-12);
  REQUIRE(prior.cov.diagonal().slice(0, 3).gt(0).all().item<bool>());
  REQUIRE_FALSE(torch::allclose(prior.cov, torch::eye(93, torch::kDouble)));  // fitted, not the default
  REQUIRE(ban::nn::pose_prior_positive_definite(prior));
  const auto w_ih = wide.model->encoder->forward_layer->cell->weight_ih;
  REQUIRE(w_ih.size(1) == 3 * 93);
  REQUIRE(w_ih.slice(1, 2 * 93).abs().max().item<double>() < 1e-9);
  base.model->eval();
  wide.model->eval();
  torch::manual_seed(1);
  const auto x = torch::randn({2, 32, 93}) * 0.3;
  auto m = torch::ones({2, 32, 93});
  m.index_put_({torch::indexing::Slice(), torch::indexing::Slice(8, 24), torch::indexing::Slice(30, 36)}, 0);
  const auto y = wide.model->forward(x, m);
  REQUIRE(torch::allclose(y, ban::nn::pose_prior_fill(x, m, prior, ban::nn::linear_fill(x, m)), 1e-5, 1e-6));
  REQUIRE_FALSE(torch::allclose(y, base.model->forward(x, m), 1e-3, 1e-3));
  const auto& hh = wide.model->encoder->forward_layer->cell->weight_hh;
  REQUIRE((hh - base.model->encoder->forward_layer->cell->weight_hh).abs().max().item<double>() < 1e-9);
  // The log has the prior's own validation scores beside the linear fill's.
  std::ifstream log(dir + "/wide.jsonl");
  std::string line;
  int priors = 0;
  while (std::getline(log, line)) {
    const auto j = nlohmann::json::parse(line);
    if (j.value("method", "") == "pose prior (per frame)") {
      ++priors;
      REQUIRE(std::isfinite(j["rmse_cm"]["random:0.4"].get<double>()));
    }
  }
  REQUIRE(priors == 1);
  // A fresh model with the prior trains; a resume cannot drop it.
  const ban::TrainResult r = ban::train(tiny(dir, "fresh").max_steps(4).pose_prior(true));
  REQUIRE(std::isfinite(r.last_loss));
  CHECK_THROWS_AS(ban::train(tiny(dir, "fresh").max_steps(6).resume(true)), ban::ArgumentError);
}

TEST_CASE("rotation and extremity augmentation train, are stored, and cannot change on resume") {
  const std::string dir = ban::test::scratch_dir("train_augment");
  const ban::TrainResult r = ban::train(tiny(dir, "a").max_steps(6).rotate_probability(1.0).extremity_share(1.0));
  CHECK(std::isfinite(r.last_loss));
  const auto state = ban::load_checkpoint(dir + "/a.pt.train");
  const auto config = nlohmann::json::parse(state.state->config_json);
  CHECK(config.at("rotate_probability") == 1.0);
  CHECK(config.at("extremity_share") == 1.0);
  CHECK_THROWS_AS(ban::train(tiny(dir, "a").max_steps(8).resume(true).rotate_probability(0.0).extremity_share(1.0)),
                  ban::ArgumentError);
  // A rotated window is a different batch: the first step's loss differs from the unrotated run's.
  const ban::TrainResult plain = ban::train(tiny(dir, "b").max_steps(1).log_every(1));
  const ban::TrainResult turned = ban::train(tiny(dir, "c").max_steps(1).log_every(1).rotate_probability(1.0));
  CHECK(plain.first_loss != turned.first_loss);
}
