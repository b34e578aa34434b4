// The Gaussian pose prior (ban/nn/pose_prior.hpp): known answers for the conditional mean, exact
// recovery of frames that lie in a low-dimensional subspace, observed entries bit for bit, the
// fit against the definition, errors; and BanModel with the prior as extra input channels.
#include <torch/torch.h>
#undef CHECK
#include <catch2/catch.hpp>

#include <sstream>

#include "ban/error.hpp"
#include "ban/nn/model.hpp"
#include "ban/nn/pose_prior.hpp"

using ban::nn::PosePrior;

TEST_CASE("pose_prior_fill: the conditional mean of a known Gaussian") {
  // D = 3, mean (1, 2, 3); cov with x0 and x2 correlated 0.8, x1 independent.
  PosePrior p{torch::tensor({1.0, 2.0, 3.0}, torch::kDouble),
              torch::tensor({1.0, 0.0, 0.8, 0.0, 2.0, 0.0, 0.8, 0.0, 1.0}, torch::kDouble).view({3, 3})};
  const double ridge = ban::nn::kPosePriorRidge * (4.0 / 3.0);
  // Frame 0: x0 = 2 observed (one above its mean) -> x2 = 3 + 0.8 / (1 + ridge), x1 = its mean.
  // Frame 1: nothing observed -> the mean. Frame 2: everything observed -> itself.
  auto x = torch::tensor({2.0, 9.0, 9.0, 9.0, 9.0, 9.0, 5.0, 6.0, 7.0}, torch::kDouble).view({3, 3});
  auto m = torch::tensor({1, 0, 0, 0, 0, 0, 1, 1, 1}).view({3, 3});
  auto y = ban::nn::pose_prior_fill(x, m, p);
  REQUIRE(y[0][0].item<double>() == 2.0);
  REQUIRE(y[0][1].item<double>() == Approx(2.0).margin(1e-12));
  REQUIRE(y[0][2].item<double>() == Approx(3.0 + 0.8 / (1.0 + ridge)).epsilon(1e-12));
  REQUIRE(torch::allclose(y[1], p.mean));
  REQUIRE(torch::equal(y[2], x[2]));
}

TEST_CASE("pose_prior_fill recovers frames of a low-rank pose space from their observed entries") {
  // Frames x = A z + c with z in R^4, D = 12: any 8 observed coordinates pin the other 4 (the
  // ridge leaves a small bias: 1e-3 of the variance).
  torch::manual_seed(11);
  const auto A = torch::randn({12, 4}, torch::kDouble), c = torch::randn({12}, torch::kDouble);
  const auto frames = torch::randn({4000, 4}, torch::kDouble).mm(A.t()) + c;
  const PosePrior p = ban::nn::fit_pose_prior(frames);
  const auto test = torch::randn({50, 4}, torch::kDouble).mm(A.t()) + c;
  auto mask = torch::ones({50, 12}, torch::kBool);
  for (int64_t i = 0; i < 50; ++i)
    for (int64_t k = 0; k < 4; ++k) mask[i][(i * 5 + k * 3) % 12] = false;  // many patterns
  const auto y = ban::nn::pose_prior_fill(test.to(torch::kFloat), mask, p);
  REQUIRE(y.scalar_type() == torch::kFloat);
  const double err = (y.to(torch::kDouble) - test).abs().max().item<double>();
  const double spread = test.abs().max().item<double>();
  INFO("max error " << err << " of values up to " << spread);
  REQUIRE(err < 0.02 * spread);
  // The linear relations are not known to a wrong prior: an identity covariance gives the mean.
  const auto y0 =
      ban::nn::pose_prior_fill(test, mask, {torch::zeros({12}, torch::kDouble), torch::eye(12, torch::kDouble)});
  REQUIRE(torch::equal(y0.masked_select(mask.logical_not()), torch::zeros({200}, torch::kDouble)));
}

TEST_CASE("pose_prior_fill keeps observed entries bit for bit, in any leading shape") {
  torch::manual_seed(2);
  const PosePrior p = ban::nn::fit_pose_prior(torch::randn({500, 6}));
  const auto x = torch::randn({3, 7, 6});
  const auto m = torch::rand({3, 7, 6}).gt(0.5);
  const auto y = ban::nn::pose_prior_fill(x, m, p);
  REQUIRE(y.sizes() == x.sizes());
  REQUIRE(torch::equal(y.masked_select(m), x.masked_select(m)));
  REQUIRE(torch::isfinite(y).all().item<bool>());
  // Rows with the same pattern get the same map: filling them one by one gives the same values.
  for (int64_t r = 0; r < 7; ++r) {
    const auto one = ban::nn::pose_prior_fill(x[1][r].view({1, 6}), m[1][r].view({1, 6}), p);
    REQUIRE(torch::allclose(one.view({6}), y[1][r], 1e-5, 1e-6));
  }
}

TEST_CASE(
    "decouple_unbounded_joints: a joint that does not move with the body informs nothing and takes the fallback") {
  // Three joints move together (x of joint 1 and 2 follow joint 0's); joint 3 wanders 20x as far.
  torch::manual_seed(9);
  const auto z = torch::randn({3000, 1}, torch::kDouble);
  auto f = torch::randn({3000, 12}, torch::kDouble) * 0.05;
  f.slice(1, 0, 9) += z.expand({3000, 9});
  f.slice(1, 9, 12) += torch::randn({3000, 3}, torch::kDouble) * 20 + z * 5;
  PosePrior p = ban::nn::fit_pose_prior(f);
  REQUIRE(ban::nn::decouple_unbounded_joints(p) == std::vector<int64_t>{3});
  REQUIRE(p.cov.slice(0, 9, 12).slice(1, 0, 9).abs().max().item<double>() == 0.0);
  REQUIRE(p.cov.slice(0, 0, 9).slice(1, 9, 12).abs().max().item<double>() == 0.0);
  REQUIRE(p.cov[9][9].item<double>() > 100);  // its own block is kept
  REQUIRE(p.cov[0][3].item<double>() > 0.5);  // the rest untouched
  // Joint 0 missing: estimated from joints 1 and 2 alone. Joint 3 missing: the fallback.
  auto x = f.slice(0, 0, 4).clone();
  auto m = torch::ones({4, 12}, torch::kBool);
  m.slice(1, 0, 3).fill_(false);
  m.slice(1, 9, 12).fill_(false);
  const auto fallback = torch::full({4, 12}, 7.0, torch::kDouble);
  const auto y = ban::nn::pose_prior_fill(x, m, p, fallback);
  REQUIRE(torch::equal(y.slice(1, 9, 12), fallback.slice(1, 9, 12)));
  REQUIRE((y.slice(1, 0, 3) - x.slice(1, 0, 3)).abs().max().item<double>() < 0.3);
  REQUIRE(torch::equal(y.slice(1, 3, 9), x.slice(1, 3, 9)));
  // Without a fallback the independent joint gets the prior's mean; nothing is decoupled in a
  // prior whose joints all move alike.
  const auto y0 = ban::nn::pose_prior_fill(x, m, p);
  REQUIRE(torch::allclose(y0.slice(1, 9, 12), p.mean.slice(0, 9, 12).expand({4, 3})));
  PosePrior q = ban::nn::fit_pose_prior(f.slice(1, 0, 9));
  REQUIRE(ban::nn::decouple_unbounded_joints(q).empty());
  REQUIRE_THROWS_AS(ban::nn::decouple_unbounded_joints(q, 0.0), ban::ArgumentError);
  REQUIRE_THROWS_AS(ban::nn::pose_prior_fill(x, m, p, torch::zeros({4, 11}, torch::kDouble)), ban::ArgumentError);
}

TEST_CASE("fit_pose_prior is the sample mean and covariance; bad input is an ArgumentError") {
  torch::manual_seed(4);
  const auto f = torch::randn({200, 5}, torch::kDouble) * torch::tensor({1.0, 2.0, 3.0, 4.0, 5.0}, torch::kDouble);
  const PosePrior p = ban::nn::fit_pose_prior(f);
  REQUIRE(torch::allclose(p.mean, f.mean(0)));
  const auto c = f - f.mean(0);
  REQUIRE(torch::allclose(p.cov, c.t().mm(c) / 199.0));
  REQUIRE(p.cov[4][4].item<double>() > p.cov[0][0].item<double>());
  REQUIRE_THROWS_AS(ban::nn::fit_pose_prior(torch::randn({1, 5})), ban::ArgumentError);
  auto bad = torch::randn({10, 5});
  bad[3][2] = std::numeric_limits<float>::quiet_NaN();
  REQUIRE_THROWS_AS(ban::nn::fit_pose_prior(bad), ban::ArgumentError);
  REQUIRE_THROWS_AS(ban::nn::pose_prior_fill(torch::randn({4, 6}), torch::ones({4, 6}), p), ban::ArgumentError);
  // A covariance that is not positive semi-definite.
  PosePrior neg{torch::zeros({3}, torch::kDouble),
                torch::tensor({1.0, 3.0, 0.0, 3.0, 1.0, 0.0, 0.0, 0.0, 1.0}, torch::kDouble).view({3, 3})};
  REQUIRE_FALSE(ban::nn::pose_prior_positive_definite(neg));
  REQUIRE(ban::nn::pose_prior_positive_definite(p));
  const auto x3 = torch::tensor({{1.0, 2.0, 0.0}}, torch::kDouble);
  REQUIRE_THROWS_AS(ban::nn::pose_prior_fill(x3, torch::tensor({{1, 1, 0}}), neg), ban::ArgumentError);
}

TEST_CASE("BanModel with a pose prior: wider encoder, prior in the buffers, saved and loaded, output depends on it") {
  torch::manual_seed(7);
  const int64_t D = 6;
  auto o = ban::BanModelOptions(D, 16).hidden_size(8).attention_size(8).dropout(0.0).mask_as_input(true).residual(true);
  ban::BanModel plain(o), model(ban::BanModelOptions(o).pose_prior(true));
  REQUIRE(model->encoder->forward_layer->cell->weight_ih.size(1) == 3 * D);
  REQUIRE(plain->encoder->forward_layer->cell->weight_ih.size(1) == 2 * D);
  REQUIRE_THROWS_AS(plain->set_pose_prior(ban::nn::fit_pose_prior(torch::randn({50, D}))), ban::ArgumentError);
  REQUIRE_THROWS_AS(model->set_pose_prior(ban::nn::fit_pose_prior(torch::randn({50, D + 1}))), ban::ArgumentError);
  const PosePrior p = ban::nn::fit_pose_prior(torch::randn({300, D}) * 2 + 1);
  model->set_pose_prior(p);
  model->eval();
  const auto x = torch::randn({2, 16, D});
  auto m = torch::ones({2, 16, D});
  m.index_put_({0, torch::indexing::Slice(4, 12), torch::indexing::Slice(0, 3)}, 0);
  const auto y = model->forward(x, m);
  REQUIRE(torch::equal(y.masked_select(m.to(torch::kBool)), x.masked_select(m.to(torch::kBool))));
  // Saved and loaded: the same prior and the same output.
  std::stringstream buf;
  {
    torch::serialize::OutputArchive out;
    model->save(out);
    out.save_to(buf);
  }
  ban::BanModel back(ban::BanModelOptions(o).pose_prior(true));
  torch::serialize::InputArchive in;
  in.load_from(buf);
  back->load(in);
  back->eval();
  REQUIRE(torch::equal(back->pose_prior().cov, p.cov));
  REQUIRE(torch::equal(back->forward(x, m), y));
  // Another prior changes the missing entries' output only.
  back->set_pose_prior(ban::nn::fit_pose_prior(torch::randn({300, D}) * 5 - 3));
  const auto y2 = back->forward(x, m);
  REQUIRE(torch::equal(y2.masked_select(m.to(torch::kBool)), y.masked_select(m.to(torch::kBool))));
  REQUIRE_FALSE(torch::allclose(y2, y));
}
