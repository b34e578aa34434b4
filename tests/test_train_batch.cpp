// The trainer's deterministic batches (lib/train/batch_sampler.hpp) on real CMU windows: the
// same seed and step give the same batch, mirroring swaps joints as mirror_permutation says,
// rotation turns about the root, and the masks hide what the training protocol says.
#include <catch2/catch.hpp>
#include <torch/torch.h>

#include <algorithm>
#include <set>

#include "../lib/train/batch_sampler.hpp"
#include "ban/dataset.hpp"
#include "support/test_data.hpp"

namespace {

namespace td = ban::train_detail;
using torch::Tensor;

constexpr int64_t kT = 32;

struct Data {
  std::vector<ban::Clip> clips;
  ban::Normaliser normaliser;
  ban::MotionWindows windows;
};

// Four CMU training clips at 30 fps in centimetres, as the trainer loads them, in windows of 32.
const Data& data() {
  static const Data d = [] {
    auto clips = ban::load_clips(ban::DatasetOptions()
                                     .root(ban::test::cmu_dir())
                                     .split("train")
                                     .fps(30)
                                     .unit(ban::Unit::Centimetre)
                                     .max_clips(4));
    ban::Normaliser n = ban::fit_normaliser(clips);
    ban::MotionWindows w(clips, n, ban::WindowOptions().window(kT).stride(8), "train");
    return Data{std::move(clips), std::move(n), std::move(w)};
  }();
  return d;
}

const ban::Skeleton& skeleton() { return data().clips.front().motion.skeleton; }
int64_t joints() { return static_cast<int64_t>(skeleton().size()); }

ban::ShardSampler one_shard(int64_t batch, std::uint64_t seed) {
  return ban::ShardSampler(std::vector<int64_t>(data().windows.windows().size(), 0), {0}, batch, seed);
}

td::BatchSampler sampler(const td::BatchOptions& o, int64_t batch = 6) {
  return td::BatchSampler(data().windows, skeleton(), data().normaliser, one_shard(batch, o.seed()), o);
}

// Local-frame positions [T, J, 3] of normalised window data [T, 3 J].
Tensor local(const Tensor& x) {
  const Tensor mean = data().normaliser.mean().to(torch::kFloat32).reshape({1, -1});
  return (x * static_cast<float>(data().normaliser.scale()) + mean).view({kT, joints(), 3});
}

bool same(const td::TrainBatch& a, const td::TrainBatch& b) {
  return torch::equal(a.x, b.x) && torch::equal(a.observed, b.observed) && torch::equal(a.keep, b.keep) &&
         torch::equal(a.input_mask, b.input_mask) && torch::equal(a.loss_mask, b.loss_mask);
}

std::size_t index_of(const std::string& name) { return skeleton().index(name); }

}  // namespace

TEST_CASE("the same seed and step give the same batch; another step or seed another") {
  const auto o = td::BatchOptions().seed(5).rotate_probability(0.5).extremity_share(0.5);
  const td::BatchSampler a = sampler(o), b = sampler(o);
  for (int64_t step = 0; step < 4; ++step) REQUIRE(same(a.batch(step), b.batch(step)));
  REQUIRE_FALSE(same(a.batch(0), a.batch(1)));
  REQUIRE_FALSE(same(a.batch(0), sampler(td::BatchOptions(o).seed(6)).batch(0)));
  const td::TrainBatch batch = a.batch(2);
  REQUIRE(batch.x.sizes() == torch::IntArrayRef({6, kT, 3 * joints()}));
  REQUIRE(batch.keep.sizes() == torch::IntArrayRef({6, kT, joints()}));
}

TEST_CASE("mirror_permutation swaps left and right joints and keeps the centre ones") {
  const std::vector<int64_t> m = td::mirror_permutation(skeleton());
  REQUIRE(m.size() == skeleton().size());
  auto partner = [&](const std::string& name) { return static_cast<std::size_t>(m[index_of(name)]); };
  REQUIRE(partner("lfemur") == index_of("rfemur"));
  REQUIRE(partner("rwrist") == index_of("lwrist"));
  REQUIRE(partner("root") == index_of("root"));
  REQUIRE(partner("head") == index_of("head"));
  for (std::size_t j = 0; j < m.size(); ++j) REQUIRE(m[static_cast<std::size_t>(m[j])] == static_cast<int64_t>(j));
}

TEST_CASE("a mirrored window has its joints permuted as mirror_permutation says and x negated") {
  const auto o = td::BatchOptions().seed(5);  // mirroring on, no rotation
  const td::BatchSampler s = sampler(o);
  const ban::ShardSampler plans = one_shard(6, 5);
  const Tensor perm = torch::tensor(td::mirror_permutation(skeleton()), torch::kLong);
  int mirrored = 0, plain = 0;
  for (int64_t step = 0; step < 3; ++step) {
    const td::TrainBatch batch = s.batch(step);
    const ban::BatchPlan plan = plans.plan(step);
    for (std::size_t b = 0; b < plan.windows.size(); ++b) {
      const int64_t w = plan.windows[b];
      const auto& win = data().windows.windows()[static_cast<std::size_t>(w)];
      const td::WindowDraw d = td::draw_window(o, td::window_seed(5, step, plan.slots[b]), win.frames, kT, joints(),
                                               ban::extremity_joints(skeleton()));
      const Tensor x = batch.x[static_cast<int64_t>(b)], x0 = data().windows.data()[w];
      const Tensor obs = batch.observed[static_cast<int64_t>(b)], obs0 = data().windows.observed()[w];
      if (!d.mirrored) {
        ++plain;
        REQUIRE(torch::equal(x, x0));
        REQUIRE(torch::equal(obs, obs0));
        continue;
      }
      ++mirrored;
      Tensor expected = local(x0).index_select(1, perm);
      expected.select(2, 0).neg_();
      REQUIRE(torch::allclose(local(x), expected, 0, 1e-3));  // cm
      REQUIRE(torch::equal(obs, obs0.index_select(1, perm)));
    }
  }
  REQUIRE(mirrored > 0);
  REQUIRE(plain > 0);
  // Without mirroring every window is the data as it is.
  const td::TrainBatch off = sampler(td::BatchOptions(o).mirror(false)).batch(0);
  const Tensor index = torch::tensor(plans.plan(0).windows, torch::kLong);
  REQUIRE(torch::equal(off.x, data().windows.data().index_select(0, index)));
}

TEST_CASE("a rotated window is turned about the root by its draw's rotation") {
  const auto o = td::BatchOptions().seed(9).mirror(false).rotate_probability(1.0);
  const td::TrainBatch batch = sampler(o).batch(0);
  const ban::BatchPlan plan = one_shard(6, 9).plan(0);
  for (std::size_t b = 0; b < plan.windows.size(); ++b) {
    const int64_t w = plan.windows[b];
    const auto& win = data().windows.windows()[static_cast<std::size_t>(w)];
    const td::WindowDraw d = td::draw_window(o, td::window_seed(9, 0, plan.slots[b]), win.frames, kT, joints(), {});
    REQUIRE(d.rotation);
    const Tensor R = torch::tensor(std::vector<float>(d.rotation->begin(), d.rotation->end())).view({3, 3});
    REQUIRE(torch::allclose(R.matmul(R.t()), torch::eye(3), 0, 1e-5));
    REQUIRE(torch::det(R).item<float>() == Approx(1.0).margin(1e-5));
    const Tensor expected = local(data().windows.data()[w]).matmul(R.t());
    REQUIRE(torch::allclose(local(batch.x[static_cast<int64_t>(b)]), expected, 0, 1e-3));
  }
}

TEST_CASE("window masks hide what the protocol says") {
  const int64_t J = 31;
  SECTION("a long gap: one joint, round(seconds x fps) contiguous frames, none in the padding") {
    ban::MaskProtocol p;
    p.kind = ban::MaskProtocol::Kind::LongGap;
    p.seconds = 1.0;
    const Tensor m = td::window_mask(p, 40, 48, J, 30.0, 17, 3);
    REQUIRE(m.sizes() == torch::IntArrayRef({48, J}));
    const Tensor hidden = ~m;
    REQUIRE(hidden.sum().item<int64_t>() == 30);
    REQUIRE(hidden.select(1, 3).sum().item<int64_t>() == 30);
    REQUIRE_FALSE(hidden.slice(0, 40).any().item<bool>());
    const Tensor rows = torch::nonzero(hidden.select(1, 3)).view({-1});
    REQUIRE(rows.max().item<int64_t>() - rows.min().item<int64_t>() == 29);
  }
  SECTION("random joints: round(ratio x J) joints lose frames, the others none") {
    ban::MaskProtocol p;
    p.kind = ban::MaskProtocol::Kind::RandomJoints;
    p.ratio = 0.2;
    const Tensor m = td::window_mask(p, 64, 64, J, 30.0, 4);
    REQUIRE((~m).any(0).sum().item<int64_t>() == 6);
  }
  SECTION("the training mix: long gaps of 0.5-2 s that fit, else random joints of 10-40 %") {
    std::set<ban::MaskProtocol::Kind> kinds;
    for (std::uint64_t seed = 0; seed < 200; ++seed) {
      const ban::MaskProtocol p = td::training_protocol(seed, 64, 30.0);
      kinds.insert(p.kind);
      if (p.kind == ban::MaskProtocol::Kind::LongGap) {
        REQUIRE(p.seconds >= 0.5);
        REQUIRE(p.seconds <= 2.0);
        REQUIRE(std::lround(p.seconds * 30.0) < 64);
      } else {
        REQUIRE(p.kind == ban::MaskProtocol::Kind::RandomJoints);
        REQUIRE(p.ratio >= 0.1);
        REQUIRE(p.ratio <= 0.4);
      }
      REQUIRE(td::training_protocol(seed, 10, 30.0).kind == ban::MaskProtocol::Kind::RandomJoints);
    }
    REQUIRE(kinds.size() == 2);
  }
  SECTION("an extremity share of 1 puts every long gap on an extremity joint") {
    const std::vector<std::size_t> ext = ban::extremity_joints(skeleton());
    const auto o = td::BatchOptions().extremity_share(1.0);
    int long_gaps = 0;
    for (std::uint64_t s = 0; s < 100; ++s) {
      if (td::training_protocol(s, kT, 30.0).kind != ban::MaskProtocol::Kind::LongGap) continue;
      ++long_gaps;
      const Tensor hit = (~td::draw_window(o, s, kT, kT, joints(), ext).mask).any(0);
      const Tensor j = torch::nonzero(hit).view({-1});
      REQUIRE(j.size(0) == 1);
      REQUIRE(std::count(ext.begin(), ext.end(), static_cast<std::size_t>(j.item<int64_t>())) == 1);
    }
    REQUIRE(long_gaps > 0);
  }
  SECTION("a limb share of 1 puts every long gap on a whole limb, 0 on one joint") {
    const auto limbs = ban::limb_chains(skeleton());
    REQUIRE(!limbs.empty());
    int long_gaps = 0;
    for (std::uint64_t s = 0; s < 100; ++s) {
      if (td::training_protocol(s, kT, 30.0).kind != ban::MaskProtocol::Kind::LongGap) continue;
      ++long_gaps;
      const Tensor lost = ~td::draw_window(td::BatchOptions().limb_share(1.0), s, kT, kT, joints(), {}, limbs).mask;
      const Tensor j = torch::nonzero(lost.any(0)).view({-1});
      std::vector<std::size_t> hit;
      for (int64_t i = 0; i < j.size(0); ++i) hit.push_back(static_cast<std::size_t>(j[i].item<int64_t>()));
      REQUIRE(std::find(limbs.begin(), limbs.end(), hit) != limbs.end());
      for (std::size_t k : hit)
        REQUIRE(lost.select(1, static_cast<int64_t>(k)).equal(lost.select(1, j[0].item<int64_t>())));
      // Without a limb share the same seed's draw is one joint (the draws of older runs unchanged).
      const Tensor one = ~td::draw_window(td::BatchOptions(), s, kT, kT, joints(), {}, limbs).mask;
      REQUIRE(one.any(0).sum().item<int64_t>() == 1);
    }
    REQUIRE(long_gaps > 0);
  }
}

TEST_CASE("a batch's masks: keep = the draws' masks and observed; the loss scores only what is hidden") {
  const auto o = td::BatchOptions().seed(3);
  const td::TrainBatch batch = sampler(o).batch(1);
  const ban::BatchPlan plan = one_shard(6, 3).plan(1);
  std::vector<Tensor> masks;
  for (std::size_t b = 0; b < plan.windows.size(); ++b) {
    const auto& win = data().windows.windows()[static_cast<std::size_t>(plan.windows[b])];
    masks.push_back(td::draw_window(o, td::window_seed(3, 1, plan.slots[b]), win.frames, kT, joints(),
                                    ban::extremity_joints(skeleton()))
                        .mask);
  }
  REQUIRE(torch::equal(batch.keep, torch::stack(masks) & batch.observed));
  REQUIRE(torch::equal(batch.input_mask, td::expand3(batch.keep, joints()).to(torch::kFloat32)));
  REQUIRE(torch::equal(batch.loss_mask, td::expand3(batch.keep | ~batch.observed, joints()).to(torch::kFloat32)));
  // expand3 repeats each joint's value for x, y and z.
  const Tensor e = td::expand3(torch::tensor({1, 0}, torch::kBool).view({1, 1, 2}), 2);
  REQUIRE(torch::equal(e, torch::tensor({1, 1, 1, 0, 0, 0}, torch::kBool).view({1, 1, 6})));
}
