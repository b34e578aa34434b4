#include <torch/torch.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <map>

#include "ban/cmu_skeleton.hpp"
#include "ban/dataset.hpp"
#include "ban/error.hpp"
#include "ban/io/manifest.hpp"
#include "ban/motion_tensor.hpp"
#include "support/test_data.hpp"

namespace {

// A moving, turning CMU-skeleton clip with some variety per joint.
ban::Motion synthetic(std::size_t frames, double fps, double size, const std::string& name) {
  ban::Motion m = ban::Motion::make(ban::cmu_skeleton(), frames, fps);
  m.source = name + ".amc";
  for (std::size_t f = 0; f < frames; ++f) {
    const double t = static_cast<double>(f) / fps;
    const double h = 0.5 * t;
    for (std::size_t j = 0; j < 31; ++j) {
      const double jj = static_cast<double>(j);
      const double lx = size * (std::sin(1.3 * jj) + 0.1 * std::sin(3.0 * t + jj));
      const double ly = size * (2.0 * std::cos(0.7 * jj));
      const double lz = size * 0.3 * std::cos(2.1 * jj + t);
      m.at(f, j, 0) = 2.0 * t + lx * std::cos(h) - lz * std::sin(h);
      m.at(f, j, 1) = ly;
      m.at(f, j, 2) = 1.0 * t + lx * std::sin(h) + lz * std::cos(h);
    }
  }
  return m;
}

double max_abs(const at::Tensor& t) { return t.numel() ? t.abs().max().item<double>() : 0.0; }

}  // namespace

TEST_CASE("windows over synthetic clips: count, content, padding and exact inverse") {
  const auto options = ban::DatasetOptions().fps(120.0);
  std::vector<ban::Clip> clips;
  clips.push_back(ban::prepare_clip(synthetic(40, 120.0, 1.0, "a"), options, "a", "run", "train"));
  clips.push_back(ban::prepare_clip(synthetic(45, 120.0, 1.5, "b"), options, "b", "run", "train"));
  clips.push_back(ban::prepare_clip(synthetic(10, 120.0, 0.8, "c"), options, "c", "walk", "val"));
  clips[1].observed[5][0] = false;  // a missing root in one frame
  const ban::Normaliser n = ban::fit_normaliser(clips);

  ban::MotionWindows train(clips, n, ban::WindowOptions().window(16).stride(8), "train");
  // clip a (40): starts 0, 8, 16, 24; clip b (45): 0, 8, 16, 24 and the tail at 29
  REQUIRE(train.size().value() == 9);
  REQUIRE(train.windows()[4].clip == 1);
  REQUIRE(train.windows()[8].start == 29);
  REQUIRE(train.data().sizes() == at::IntArrayRef({9, 16, 93}));
  REQUIRE(max_abs(train.data()) <= 1.0 + 1e-6);  // fitted on these very clips

  const auto ex = train.get(5);  // clip b, frames 8..23
  REQUIRE(ex.data.scalar_type() == at::kFloat);
  REQUIRE(ex.target.scalar_type() == at::kBool);
  const at::Tensor want = n.forward(clips[1].local.narrow(0, 8, 16)).reshape({16, 93}).to(at::kFloat);
  REQUIRE(max_abs(ex.data - want) < 1e-6);
  const auto ex0 = train.get(4);  // frame 5 of clip b: root hidden, zero input
  REQUIRE(!ex0.target[5][0].item<bool>());
  REQUIRE(max_abs(ex0.data[5].narrow(0, 0, 3)) == 0.0);

  // back to the clip's positions from a window
  const ban::Preprocessor pre(ban::cmu_skeleton(), options.preprocess(), n);
  const at::Tensor back =
      pre.inverse(ex.data.to(at::kDouble).reshape({16, 31, 3}), ban::slice_frames(clips[1].transform, 8, 16));
  const at::Tensor truth = ban::positions_tensor(clips[1].motion).narrow(0, 8, 16);
  REQUIRE(max_abs(back - truth) < 1e-4 * max_abs(truth));

  ban::MotionWindows val(clips, n, ban::WindowOptions().window(16).stride(8), "val");
  REQUIRE(val.size().value() == 1);
  REQUIRE(val.windows()[0].frames == 10);
  const auto pad = val.get(0);
  REQUIRE(pad.target.narrow(0, 10, 6).any().item<bool>() == false);
  REQUIRE(max_abs(pad.data.narrow(0, 10, 6)) == 0.0);
  REQUIRE(pad.target.narrow(0, 0, 10).all().item<bool>());
  REQUIRE(ban::MotionWindows(clips, n, ban::WindowOptions().window(16).pad_short(false), "val").size().value() == 0);

  // torch::data plumbing
  auto loader = torch::data::make_data_loader(train.map(torch::data::transforms::Stack<>()),
                                              torch::data::DataLoaderOptions().batch_size(4));
  int64_t seen = 0;
  for (auto& batch : *loader) {
    REQUIRE(batch.data.size(1) == 16);
    REQUIRE(batch.data.size(2) == 93);
    REQUIRE(batch.target.sizes() == at::IntArrayRef({batch.data.size(0), 16, 31}));
    seen += batch.data.size(0);
  }
  REQUIRE(seen == 9);
  REQUIRE_THROWS_AS(train.get(9), ban::ArgumentError);
  REQUIRE_THROWS_AS(ban::MotionWindows(clips, n, ban::WindowOptions().stride(0)), ban::ArgumentError);
}

TEST_CASE("prepare_clip resamples to the model fps and scales to the reference bone length") {
  const ban::Clip c = ban::prepare_clip(
      synthetic(121, 120.0, 3.0, "x"),
      ban::DatasetOptions().fps(30.0).preprocess(ban::PreprocessOptions().reference_bone_length(0.5)));
  REQUIRE(c.name == "x");
  REQUIRE(c.motion.fps == 30.0);
  REQUIRE(c.local.size(0) == 31);
  REQUIRE(ban::average_bone_length(c.local, c.observed, ban::cmu_skeleton()).item<double>() == Approx(0.5));
  REQUIRE(max_abs(c.local.select(1, 0)) < 1e-9);  // root at the origin
}

TEST_CASE("real CMU running clips: splits, normaliser on train, windows, exact inverse") {
  const std::string root = ban::test::cmu_dir();
  const auto options = ban::DatasetOptions().root(root).activities({"running"}).fps(30.0);
  const std::vector<ban::Clip> clips = ban::load_clips(options);
  const ban::io::Manifest manifest = ban::io::read_manifest(root);
  std::map<std::string, std::string> split_of;
  std::size_t expected = 0;
  for (const auto& e : manifest.entries) {
    if (e.activity != "running" || e.format != "amc") continue;
    split_of[e.clip] = e.split;
    ++expected;
  }
  REQUIRE(clips.size() == expected);
  std::size_t train_clips = 0;
  for (const ban::Clip& c : clips) {
    REQUIRE(c.split == split_of.at(c.name));
    REQUIRE(c.motion.fps == 30.0);
    REQUIRE(c.local.size(1) == 31);
    train_clips += c.split == "train";
  }
  REQUIRE(train_clips == 30);

  const ban::Normaliser n = ban::fit_normaliser(clips);
  REQUIRE(n.joints() == 31);
  ban::MotionWindows train(clips, n, ban::WindowOptions().window(32).stride(16), "train");
  ban::MotionWindows val(clips, n, ban::WindowOptions().window(32).stride(16), "val");
  REQUIRE(train.size().value() >= 30);
  REQUIRE(val.size().value() >= 5);
  REQUIRE(max_abs(train.data()) <= 1.0 + 1e-6);
  REQUIRE(train.data().isfinite().all().item<bool>());
  REQUIRE(val.data().isfinite().all().item<bool>());

  // Round trip of a whole clip, in its own (file) units
  const ban::Preprocessor pre(clips[0].motion.skeleton, options.preprocess(), n);
  const at::Tensor back = pre.inverse(n.forward(clips[0].local), clips[0].transform);
  const at::Tensor truth = ban::positions_tensor(clips[0].motion);
  const double size = max_abs(truth - truth.mean(at::IntArrayRef{0, 1}, true));
  REQUIRE(max_abs(back - truth) < 1e-4 * size);

  REQUIRE_THROWS_AS(ban::load_clips(ban::DatasetOptions().root(root).activities({"basketball"})), ban::DataError);
  REQUIRE_THROWS_AS(ban::load_clips(ban::DatasetOptions().root(root).split("test")), ban::ArgumentError);
}

TEST_CASE("load_clips reads manifest.tsv and manifest-extra.tsv together when asked") {
  const std::string root = ban::test::cmu_dir();
  // manifest.tsv has no basketball take; manifest-extra.tsv has four (subject 06).
  const auto options = ban::DatasetOptions().root(root).activities({"basketball"}).fps(30.0);
  REQUIRE_THROWS_AS(ban::load_clips(options), ban::DataError);
  const std::vector<ban::Clip> clips =
      ban::load_clips(ban::DatasetOptions(options).manifests({"manifest.tsv", "manifest-extra.tsv"}));
  REQUIRE(clips.size() == 4);
  for (const ban::Clip& c : clips) {
    CHECK(c.name.rfind("06_", 0) == 0);
    CHECK(c.local.size(1) == 31);
  }
  CHECK(ban::load_clips(ban::DatasetOptions(options).manifests({"."})).size() == 4);
}
