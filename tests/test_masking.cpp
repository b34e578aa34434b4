#include <ATen/ATen.h>

#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include "ban/cmu_skeleton.hpp"
#include "ban/error.hpp"
#include "ban/masking.hpp"
#include "ban/masking_tensor.hpp"

// The masks as tensors, to check them with tensor algebra (the core returns ban::Mask).
namespace tensor {
template <typename... Args>
at::Tensor random_joint_mask(Args&&... args) {
  return ban::to_tensor(ban::random_joint_mask(std::forward<Args>(args)...));
}
template <typename... Args>
at::Tensor long_gap_mask(Args&&... args) {
  return ban::to_tensor(ban::long_gap_mask(std::forward<Args>(args)...));
}
template <typename... Args>
at::Tensor make_mask(Args&&... args) {
  return ban::to_tensor(ban::make_mask(std::forward<Args>(args)...));
}
}  // namespace tensor

namespace {

// Lengths of the runs of missing frames of one joint.
std::vector<int64_t> runs(const at::Tensor& mask, int64_t joint) {
  std::vector<int64_t> out;
  int64_t run = 0;
  const at::Tensor col = mask.select(1, joint).contiguous();
  for (int64_t t = 0; t < col.size(0); ++t) {
    if (!col[t].item<bool>()) {
      ++run;
    } else if (run) {
      out.push_back(run);
      run = 0;
    }
  }
  if (run) out.push_back(run);
  return out;
}

int64_t affected_joints(const at::Tensor& mask) { return mask.logical_not().any(0).sum().item<int64_t>(); }

}  // namespace

TEST_CASE("random joint masks follow the protocol") {
  const int64_t frames = 1200, joints = 31;
  for (double ratio : {0.1, 0.2, 0.3, 0.4}) {
    for (uint64_t seed = 0; seed < 20; ++seed) {
      const at::Tensor m = tensor::random_joint_mask(frames, joints, ban::RandomJointMaskOptions().ratio(ratio), seed);
      REQUIRE(m.sizes() == at::IntArrayRef({frames, joints}));
      REQUIRE(m.scalar_type() == at::kBool);
      REQUIRE(affected_joints(m) == std::llround(ratio * joints));
      for (int64_t j = 0; j < joints; ++j) {
        const int64_t missing = frames - m.select(1, j).sum().item<int64_t>();
        if (missing == 0) continue;
        REQUIRE(missing >= 60);
        REQUIRE(missing <= 960);  // 80 % of the clip
        for (int64_t r : runs(m, j)) REQUIRE(r % 60 == 0);
      }
    }
  }
}

TEST_CASE("random joint masks: the per-joint total is concentrated near 40 %") {
  // triangular on [0.05, 0.8] with mode 0.4 (in fractions of 1200 frames): mean 0.4167
  std::vector<int64_t> histogram(17, 0);  // by number of 60-frame gaps
  double sum = 0.0;
  int64_t n = 0;
  for (uint64_t seed = 0; seed < 200; ++seed) {
    const at::Tensor m = tensor::random_joint_mask(1200, 31, ban::RandomJointMaskOptions().ratio(0.4), 1000 + seed);
    const at::Tensor missing = 1200 - m.sum(0);
    for (int64_t j = 0; j < 31; ++j) {
      const int64_t k = missing[j].item<int64_t>();
      if (k == 0) continue;
      histogram[static_cast<std::size_t>(k / 60)]++;
      sum += static_cast<double>(k) / 1200.0;
      ++n;
    }
  }
  REQUIRE(n == 200 * 12);
  REQUIRE(sum / static_cast<double>(n) == Approx(0.4167).margin(0.015));
  const auto peak = std::max_element(histogram.begin(), histogram.end()) - histogram.begin();
  REQUIRE(peak >= 7);  // 0.35 .. 0.45 of the clip
  REQUIRE(peak <= 9);
  REQUIRE(histogram[0] == 0);
  REQUIRE(histogram[1] > 0);   // one gap happens
  REQUIRE(histogram[16] > 0);  // 80 % happens
}

TEST_CASE("random joint masks: gap length follows fps; short clips; determinism") {
  const at::Tensor m30 = tensor::random_joint_mask(300, 31, ban::RandomJointMaskOptions().ratio(0.3).fps(30.0), 5);
  for (int64_t j = 0; j < 31; ++j)
    for (int64_t r : runs(m30, j)) REQUIRE(r % 15 == 0);
  // 50 frames at 120 fps cannot hold a 60-frame gap: one gap of 40 frames (80 %)
  const at::Tensor shortm = tensor::random_joint_mask(50, 10, ban::RandomJointMaskOptions().ratio(0.2), 3);
  REQUIRE(affected_joints(shortm) == 2);
  for (int64_t j = 0; j < 10; ++j) {
    const auto r = runs(shortm, j);
    REQUIRE((r.empty() || (r.size() == 1 && r[0] == 40)));
  }
  const auto opts = ban::RandomJointMaskOptions().ratio(0.4);
  REQUIRE(at::equal(tensor::random_joint_mask(600, 31, opts, 42), tensor::random_joint_mask(600, 31, opts, 42)));
  REQUIRE(!at::equal(tensor::random_joint_mask(600, 31, opts, 42), tensor::random_joint_mask(600, 31, opts, 43)));
  // independent of torch's global generator
  at::manual_seed(1);
  const at::Tensor a = tensor::random_joint_mask(600, 31, opts, 7);
  at::manual_seed(2);
  (void)at::rand({10});
  REQUIRE(at::equal(a, tensor::random_joint_mask(600, 31, opts, 7)));
  REQUIRE_THROWS_AS(tensor::random_joint_mask(0, 31, opts, 1), ban::ArgumentError);
  REQUIRE_THROWS_AS(tensor::random_joint_mask(10, 31, ban::RandomJointMaskOptions().ratio(1.5), 1), ban::ArgumentError);
}

TEST_CASE("long gap masks remove one joint for seconds x fps contiguous frames") {
  for (double seconds : {0.5, 1.0, 1.5, 2.0}) {
    for (uint64_t seed = 0; seed < 10; ++seed) {
      const at::Tensor m = tensor::long_gap_mask(600, 31, ban::LongGapMaskOptions().seconds(seconds), seed);
      REQUIRE(affected_joints(m) == 1);
      const int64_t joint = m.logical_not().any(0).nonzero()[0][0].item<int64_t>();
      const auto r = runs(m, joint);
      REQUIRE(r.size() == 1);
      REQUIRE(r[0] == std::llround(seconds * 120.0));
    }
  }
  const at::Tensor fixed = tensor::long_gap_mask(100, 31, ban::LongGapMaskOptions().seconds(0.5).fps(30).joint(4), 9);
  REQUIRE(fixed.select(1, 4).sum().item<int64_t>() == 100 - 15);
  REQUIRE(fixed.sum().item<int64_t>() == 100 * 31 - 15);
  REQUIRE(at::equal(fixed, tensor::long_gap_mask(100, 31, ban::LongGapMaskOptions().seconds(0.5).fps(30).joint(4), 9)));
  // the start varies with the seed
  bool differs = false;
  for (uint64_t seed = 10; seed < 20 && !differs; ++seed) {
    differs = !at::equal(fixed,
                         tensor::long_gap_mask(100, 31, ban::LongGapMaskOptions().seconds(0.5).fps(30).joint(4), seed));
  }
  REQUIRE(differs);
  REQUIRE_THROWS_AS(tensor::long_gap_mask(200, 31, ban::LongGapMaskOptions().seconds(2.0), 1), ban::DataError);
  REQUIRE_THROWS_AS(tensor::long_gap_mask(600, 31, ban::LongGapMaskOptions().joint(31), 1), ban::ArgumentError);
}

TEST_CASE("mask protocols parse and print") {
  using Kind = ban::MaskProtocol::Kind;
  auto p = ban::parse_mask_protocol("random:0.2");
  REQUIRE(p.kind == Kind::RandomJoints);
  REQUIRE(p.ratio == 0.2);
  REQUIRE(ban::parse_mask_protocol("random").ratio == 0.4);
  p = ban::parse_mask_protocol("long-gap:1.5:lhumerus");
  REQUIRE(p.kind == Kind::LongGap);
  REQUIRE(p.seconds == 1.5);
  REQUIRE(p.joint == "lhumerus");
  REQUIRE(ban::parse_mask_protocol("long-gap").seconds == 1.0);
  REQUIRE(ban::parse_mask_protocol("observed").kind == Kind::Observed);
  for (const char* text : {"random:0.3", "long-gap:2", "long-gap:0.5:root", "observed"}) {
    REQUIRE(ban::to_string(ban::parse_mask_protocol(text)) == text);
  }
  for (const char* bad : {"", "rand", "random:", "random:x", "random:0", "random:1.2", "random:0.1:2", "long-gap:-1",
                          "long-gap:1:", "long-gap:1:a:b", "observed:1"}) {
    INFO(bad);
    REQUIRE_THROWS_AS(ban::parse_mask_protocol(bad), ban::ArgumentError);
  }
}

TEST_CASE("make_mask keeps the motion's own gaps; apply_mask removes cells") {
  ban::Motion m = ban::Motion::make(ban::cmu_skeleton(), 240, 120.0);
  for (double& v : m.positions) v = 1.0;
  m.observed[5 * 31 + 3] = 0;
  m.positions[(5 * 31 + 3) * 3] = std::nan("");
  const at::Tensor own = tensor::make_mask(ban::parse_mask_protocol("observed"), m, 1);
  REQUIRE(own.sum().item<int64_t>() == 240 * 31 - 1);
  const at::Tensor g = tensor::make_mask(ban::parse_mask_protocol("long-gap:0.5:lfemur"), m, 1);
  REQUIRE(!g[5][3].item<bool>());
  REQUIRE(g.select(1, 2).sum().item<int64_t>() == 240 - 60);
  REQUIRE(g.sum().item<int64_t>() == 240 * 31 - 61);
  REQUIRE_THROWS_AS(tensor::make_mask(ban::parse_mask_protocol("long-gap:0.5:nope"), m, 1), ban::SkeletonError);
  const ban::Motion damaged = ban::apply_mask(m, g);
  REQUIRE(damaged.observed_count() == static_cast<std::size_t>(240 * 31 - 61));
  for (std::size_t f = 0; f < 240; ++f) {
    if (!damaged.is_observed(f, 2)) REQUIRE(std::isnan(damaged.at(f, 2, 1)));
  }
  REQUIRE(damaged.at(0, 0, 0) == 1.0);
  REQUIRE_THROWS_AS(ban::apply_mask(m, at::ones({240, 30}, at::kBool)), ban::ArgumentError);
}

TEST_CASE("extremity and long-random protocols: the damage real occlusion looks like") {
  const ban::Skeleton s = ban::cmu_skeleton();
  const std::vector<std::size_t> ends = ban::extremity_joints(s);
  std::vector<std::string> names;
  for (std::size_t j : ends) names.push_back(s.name(j));
  CHECK(names ==
        std::vector<std::string>{"lfemur", "ltibia", "rfemur", "rtibia", "lhumerus", "lradius", "rhumerus", "rradius"});
  // BVH names (a joint at its bone's start), with a namespace prefix.
  const ban::Skeleton bvh({"mixamorig:Hips", "mixamorig:LeftLeg", "mixamorig:LeftFoot", "Spine"}, {-1, 0, 1, 0});
  CHECK(ban::extremity_joints(bvh) == std::vector<std::size_t>{1, 2});
  // Bandai Namco (LowerLeg_L is the knee, Foot_L the ankle) and SMPL names.
  const ban::Skeleton bn({"Hips", "UpperLeg_L", "LowerLeg_L", "Foot_L", "Toes_L", "Hand_R"}, {-1, 0, 1, 2, 3, 0});
  CHECK(ban::extremity_joints(bn) == std::vector<std::size_t>{2, 3, 5});
  const ban::Skeleton smpl({"pelvis", "left_knee", "left_ankle", "left_foot"}, {-1, 0, 1, 2});
  CHECK(ban::extremity_joints(smpl) == std::vector<std::size_t>{1, 2});

  ban::Motion m = ban::Motion::make(s, 600, 120.0);
  for (double& v : m.positions) v = 1.0;
  std::set<std::size_t> hit;
  for (std::uint64_t seed = 0; seed < 40; ++seed) {
    const at::Tensor mask = tensor::make_mask(ban::parse_mask_protocol("extremity:1"), m, seed);
    const at::Tensor missing_per_joint = mask.logical_not().sum(0);
    std::size_t joints_hit = 0;
    for (std::size_t j = 0; j < s.size(); ++j) {
      const auto n = missing_per_joint[static_cast<int64_t>(j)].item<int64_t>();
      if (n == 0) continue;
      ++joints_hit;
      CHECK(n == 120);
      CHECK(std::find(ends.begin(), ends.end(), j) != ends.end());
      hit.insert(j);
    }
    CHECK(joints_hit == 1);
  }
  CHECK(hit.size() == ends.size());  // every extremity gets picked by some seed
  const ban::Skeleton none({"a", "b"}, {-1, 0});
  CHECK_THROWS_AS(tensor::make_mask(ban::parse_mask_protocol("extremity:1"), ban::Motion::make(none, 600, 120.0), 1),
                  ban::SkeletonError);

  // long-random: each chosen joint loses most of the clip (mode 70 %), random loses less (40 %).
  double long_share = 0, short_share = 0;
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const at::Tensor a = tensor::make_mask(ban::parse_mask_protocol("long-random:0.4"), m, seed).logical_not().sum(0);
    const at::Tensor b = tensor::make_mask(ban::parse_mask_protocol("random:0.4"), m, seed).logical_not().sum(0);
    CHECK(a.gt(0).sum().item<int64_t>() == 12);
    long_share += a.sum().item<double>() / (12.0 * 600 * 20);
    short_share += b.sum().item<double>() / (12.0 * 600 * 20);
  }
  CHECK(long_share > 0.6);
  CHECK(short_share < 0.5);
  for (const char* text : {"extremity:1.5", "long-random:0.2"})
    CHECK(ban::to_string(ban::parse_mask_protocol(text)) == text);
  CHECK_THROWS_AS(ban::parse_mask_protocol("extremity:0"), ban::ArgumentError);
  CHECK_THROWS_AS(ban::parse_mask_protocol("long-random:1.5"), ban::ArgumentError);
  CHECK_THROWS_AS(ban::parse_mask_protocol("extremity:1:lfemur"), ban::ArgumentError);
}

TEST_CASE("limb protocol: a whole limb segment over the same frames") {
  const ban::Skeleton s = ban::cmu_skeleton();
  const auto chains = ban::limb_chains(s);
  REQUIRE(chains.size() == 18);
  auto names = [&](const std::vector<std::size_t>& c) {
    std::vector<std::string> n;
    for (std::size_t j : c) n.push_back(s.name(j));
    return n;
  };
  // Known answers: a leg from the knee down, a forearm and hand, the neck and head.
  CHECK(std::find_if(chains.begin(), chains.end(), [&](const auto& c) {
          return names(c) == std::vector<std::string>{"lfemur", "ltibia", "lfoot", "ltoes"};
        }) != chains.end());
  CHECK(std::find_if(chains.begin(), chains.end(), [&](const auto& c) {
          return names(c) == std::vector<std::string>{"rradius", "rwrist", "rhand", "rfingers", "rthumb"};
        }) != chains.end());
  CHECK(std::find_if(chains.begin(), chains.end(), [&](const auto& c) {
          return names(c) == std::vector<std::string>{"lowerneck", "upperneck", "head"};
        }) != chains.end());
  for (const auto& c : chains) {
    CHECK(c.size() >= 2);
    CHECK(c.size() <= 6);
    CHECK(s.parent(c.front()) >= 0);
  }
  CHECK(ban::limb_chains(ban::Skeleton({"a", "b"}, {-1, -1})).empty());  // no bones: no limbs

  ban::Motion m = ban::Motion::make(s, 600, 120.0);
  for (double& v : m.positions) v = 1.0;
  std::set<std::size_t> firsts;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    const at::Tensor mask = tensor::make_mask(ban::parse_mask_protocol("limb:0.5"), m, seed);
    const at::Tensor lost = mask.logical_not();
    const at::Tensor hit = lost.any(0);
    std::vector<std::size_t> joints;
    for (std::size_t j = 0; j < s.size(); ++j)
      if (hit[static_cast<int64_t>(j)].item<bool>()) joints.push_back(j);
    REQUIRE(std::find(chains.begin(), chains.end(), joints) != chains.end());
    for (std::size_t j : joints) {
      CHECK(runs(mask, static_cast<int64_t>(j)) == std::vector<int64_t>{60});
      CHECK(lost.select(1, static_cast<int64_t>(j)).equal(lost.select(1, static_cast<int64_t>(joints[0]))));
    }
    firsts.insert(joints[0]);
  }
  CHECK(firsts.size() == chains.size());  // every limb gets picked by some seed
  CHECK(ban::to_string(ban::parse_mask_protocol("limb:1.5")) == "limb:1.5");
  CHECK(ban::parse_mask_protocol("limb").seconds == 1.0);
  CHECK_THROWS_AS(ban::parse_mask_protocol("limb:0"), ban::ArgumentError);
  CHECK_THROWS_AS(ban::parse_mask_protocol("limb:1:lfemur"), ban::ArgumentError);
  CHECK_THROWS_AS(tensor::make_mask(ban::parse_mask_protocol("limb:1"),
                                    ban::Motion::make(ban::Skeleton({"a", "b"}, {-1, -1}), 600, 120.0), 1),
                  ban::SkeletonError);
  // A clip without a hierarchy (CSV) under the CMU names gets the CMU limbs.
  const ban::Motion flat = ban::Motion::make(ban::Skeleton(s.names(), std::vector<int>(s.size(), -1)), 600, 120.0);
  CHECK(tensor::make_mask(ban::parse_mask_protocol("limb:0.5"), flat, 7)
            .equal(tensor::make_mask(ban::parse_mask_protocol("limb:0.5"), m, 7)));
  CHECK_THROWS_AS(ban::limb_gap_mask(600, 31, {}, 1.0, 120.0, 1), ban::ArgumentError);
  CHECK_THROWS_AS(ban::limb_gap_mask(600, 31, {3, 40}, 1.0, 120.0, 1), ban::ArgumentError);
}

TEST_CASE("Mask and its tensor view agree both ways", "[masking]") {
  const ban::Mask m = ban::random_joint_mask(90, 7, ban::RandomJointMaskOptions().ratio(0.5).fps(30), 11);
  REQUIRE(m.frames == 90);
  REQUIRE(m.joints == 7);
  const at::Tensor t = ban::to_tensor(m);
  REQUIRE(t.sizes() == at::IntArrayRef({90, 7}));
  REQUIRE(static_cast<std::size_t>(t.logical_not().sum().item<int64_t>()) == m.removed());
  REQUIRE(m.removed() > 0);
  const ban::Mask back = ban::mask_from_tensor(t);
  REQUIRE(back.keep == m.keep);
  REQUIRE_THROWS_AS(ban::mask_from_tensor(at::ones({3}, at::kBool)), ban::ArgumentError);
}
