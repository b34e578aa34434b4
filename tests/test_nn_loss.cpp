// Losses of eq. 7-9 against hand-computed values.
#include <torch/torch.h>
// c10's logging defines a CHECK macro that would silently replace Catch's.
#undef CHECK
#include <catch2/catch.hpp>

#include <cmath>

#include "ban/error.hpp"
#include "ban/nn/loss.hpp"

using ban::nn::BoneList;
using ban::nn::LossOptions;
using ban::nn::Normalisation;

TEST_CASE("reconstruction loss counts missing entries only", "[nn][loss]") {
  // 2 x 3 entries; missing: (0,1) error 2, (1,2) error -1; observed entries differ but must not count.
  const auto target = torch::tensor({{1.0, 2.0, 3.0}, {4.0, 5.0, 6.0}});
  const auto composed = torch::tensor({{9.0, 4.0, 3.0}, {-7.0, 5.0, 5.0}});
  const auto mask = torch::tensor({{1.0, 0.0, 1.0}, {1.0, 1.0, 0.0}});
  CHECK(ban::nn::reconstruction_loss(composed, target, mask).item<double>() == Approx((4.0 + 1.0) / 2.0));
  CHECK(ban::nn::reconstruction_loss(composed, target, mask, Normalisation::AllEntries).item<double>() ==
        Approx((4.0 + 1.0) / 6.0));
  // Nothing missing: nothing to recover, loss 0 (not NaN).
  CHECK(ban::nn::reconstruction_loss(composed, target, torch::ones_like(mask)).item<double>() == 0.0);
  // A NaN in an observed target entry (a gap in the source data) does not poison the loss.
  auto nan_target = target.clone();
  nan_target[0][0] = NAN;
  CHECK(ban::nn::reconstruction_loss(composed, nan_target, mask).item<double>() == Approx(2.5));
}

TEST_CASE("reconstruction loss gradient reaches missing entries only", "[nn][loss]") {
  const auto target = torch::zeros({1, 4});
  const auto composed = torch::tensor({{1.0f, 2.0f, 3.0f, 4.0f}}).requires_grad_(true);
  const auto mask = torch::tensor({{0.0f, 1.0f, 0.0f, 1.0f}});
  ban::nn::reconstruction_loss(composed, target, mask).backward();
  // d/dx of (1 + 9) / 2 = x for the missing entries.
  CHECK(torch::allclose(composed.grad(), torch::tensor({{1.0f, 0.0f, 3.0f, 0.0f}})));
}

TEST_CASE("bone lengths and bone length loss", "[nn][loss]") {
  // One frame, three joints: bone 0-1 along a 3-4-5 triangle, bone 1-2 of length 2.
  const auto truth = torch::tensor({0.0, 0.0, 0.0, 3.0, 4.0, 0.0, 3.0, 4.0, 2.0}).view({1, 1, 3, 3});
  const BoneList bones = {{0, 1}, {1, 2}};
  const auto lengths = ban::nn::bone_lengths(truth, bones);
  CHECK(lengths.sizes() == torch::IntArrayRef({1, 1, 2}));
  CHECK(lengths[0][0][0].item<double>() == Approx(5.0));
  CHECK(lengths[0][0][1].item<double>() == Approx(2.0));
  // Recovered: joint 2 at distance 3 from joint 1 -> bone errors (0, 1), mean of squares 0.5.
  auto recovered = truth.clone();
  recovered[0][0][2][2] = 3.0;
  CHECK(ban::nn::bone_length_loss(recovered, truth, bones).item<double>() == Approx(0.5));
  CHECK(ban::nn::bone_length_loss(truth, truth, bones).item<double>() == Approx(0.0).margin(1e-12));
  CHECK(ban::nn::bone_length_loss(recovered, truth, {}).item<double>() == 0.0);
  // A zero-length bone still has a finite gradient.
  auto collapsed = torch::zeros({1, 1, 3, 3}, torch::kDouble).requires_grad_(true);
  ban::nn::bone_length_loss(collapsed, truth, bones).backward();
  CHECK(torch::isfinite(collapsed.grad()).all().item<bool>());
  CHECK_THROWS_AS(ban::nn::bone_lengths(truth, {{0, 3}}), ban::ArgumentError);
  CHECK_THROWS_AS(ban::nn::bone_lengths(truth, {{1, 1}}), ban::ArgumentError);
  CHECK_THROWS_AS(ban::nn::bone_lengths(truth.view({1, 1, 9}), bones), ban::ArgumentError);
  CHECK_THROWS_AS(ban::nn::bone_length_loss(recovered.view({1, 3, 3}), truth, bones), ban::ArgumentError);
}

TEST_CASE("joint loss weights the two terms 0.95 / 0.05 on un-normalised positions", "[nn][loss]") {
  // Model space: 1 batch, 1 frame, 2 joints x 3; positions = 10 x model values (an affine map).
  const auto target = torch::tensor({0.0, 0.0, 0.0, 0.3, 0.4, 0.0}).view({1, 1, 6});
  const auto mask = torch::tensor({1.0, 1.0, 1.0, 1.0, 1.0, 0.0}).view({1, 1, 6});
  auto composed = target.clone();
  composed[0][0][5] = 1.2;  // z of joint 1 wrong: position (3, 4, 12), bone 13 instead of 5
  const ban::nn::Unnormalise unnormalise = [](const torch::Tensor& x) { return (x * 10.0).view({1, 1, 2, 3}); };
  const BoneList bones = {{0, 1}};
  const auto terms = ban::nn::joint_loss(composed, target, mask, bones, unnormalise);
  CHECK(terms.reconstruction.item<double>() == Approx(1.44));
  CHECK(terms.bone.item<double>() == Approx(64.0));
  CHECK(terms.total.item<double>() == Approx(0.95 * 1.44 + 0.05 * 64.0));
  const auto custom = ban::nn::joint_loss(composed, target, mask, bones, unnormalise,
                                          LossOptions().reconstruction_weight(1.0).bone_weight(0.0));
  CHECK(custom.total.item<double>() == Approx(1.44));
  CHECK(custom.bone.item<double>() == 0.0);
  CHECK_THROWS_AS(ban::nn::joint_loss(composed, target, mask, bones, nullptr), ban::ArgumentError);
  CHECK_THROWS_AS(ban::nn::joint_loss(composed, target, mask, bones, unnormalise, LossOptions().bone_weight(-1)),
                  ban::ArgumentError);
  CHECK_THROWS_AS(ban::nn::reconstruction_loss(composed, target.view({6}), mask), ban::ArgumentError);
}
