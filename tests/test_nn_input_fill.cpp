#include <catch2/catch.hpp>
#include <torch/torch.h>

#include "ban/nn/input_fill.hpp"

TEST_CASE("linear_fill interpolates between observed frames and holds the ends") {
  // One channel: observed at t = 1 (value 2) and t = 4 (value 8); t = 0 before, t = 5 after.
  auto x = torch::tensor({99.0, 2.0, 99.0, 99.0, 8.0, 99.0}).view({1, 6, 1});
  auto m = torch::tensor({0, 1, 0, 0, 1, 0}).view({1, 6, 1});
  auto y = ban::nn::linear_fill(x, m).view({6});
  std::vector<double> want{2, 2, 4, 6, 8, 8};
  for (int i = 0; i < 6; ++i) REQUIRE(y[i].item<double>() == Approx(want[static_cast<std::size_t>(i)]));
}

TEST_CASE("linear_fill keeps observed entries bit for bit and zeroes empty channels") {
  torch::manual_seed(3);
  auto x = torch::randn({4, 32, 9});
  auto m = torch::rand({4, 32, 9}).gt(0.5);
  m.index_put_({1, torch::indexing::Slice(), 2}, false);  // a channel with nothing observed
  auto y = ban::nn::linear_fill(x, m);
  REQUIRE(torch::equal(y.masked_select(m), x.masked_select(m)));
  REQUIRE(torch::equal(y.index({1, torch::indexing::Slice(), 2}), torch::zeros({32})));
  REQUIRE(torch::isfinite(y).all().item<bool>());
  auto z = ban::nn::fill_input(x, m, ban::nn::InputFill::Zeros);
  REQUIRE(torch::equal(z, x * m));
}
