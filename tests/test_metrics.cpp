#include <ATen/ATen.h>

#include <catch2/catch.hpp>
#include <cmath>

#include "ban/error.hpp"
#include "ban/metrics.hpp"
#include "ban/metrics_tensor.hpp"

namespace {

// Chain a - b - c; two frames: a (0,0,0), b (1,0,0), c (1,1,0).
const ban::Skeleton& chain() {
  static const ban::Skeleton s({"a", "b", "c"}, {-1, 0, 1});
  return s;
}
at::Tensor truth2() {
  at::Tensor t = at::zeros({2, 3, 3}, at::kDouble);
  for (int64_t f = 0; f < 2; ++f) {
    t[f][1][0] = 1.0;
    t[f][2][0] = 1.0;
    t[f][2][1] = 1.0;
  }
  return t;
}

}  // namespace

TEST_CASE("one missing joint: RMSE, position error and bone-length errors by hand") {
  const at::Tensor truth = truth2();
  at::Tensor rec = truth.clone();
  rec[0][2][2] = 2.0;  // c off by 2 along z in frame 0 (where it is missing)
  rec[1][1][0] = 7.0;  // a kept entry: must not count
  at::Tensor mask = at::ones({2, 3}, at::kBool);
  mask[0][2] = false;
  const ban::Scores s = ban::score(chain(), truth, rec, mask);
  REQUIRE(s.entries == 1);
  REQUIRE(s.rmse == Approx(std::sqrt(4.0 / 3.0)));  // per coordinate
  REQUIRE(s.mean_position_error == Approx(2.0));
  REQUIRE(s.frames == 1);
  // frame 0: truth bones 1 + 1, recovered 1 + sqrt(1 + 4)
  REQUIRE(s.bone_length_error == Approx(std::sqrt(5.0) - 1.0));
  REQUIRE(s.bones == 1);  // only bone b-c touches the missing joint
  REQUIRE(s.bone_error == Approx(std::sqrt(5.0) - 1.0));
}

TEST_CASE("several entries, labels, joints and unobserved truth") {
  const at::Tensor truth = truth2();
  at::Tensor rec = truth.clone();
  rec[0][1][0] = 4.0;
  rec[0][1][1] = 4.0;  // b: error (3, 4, 0), |e| = 5
  rec[1][2][0] = 2.0;  // c: error (1, 0, 0)
  at::Tensor mask = at::ones({2, 3}, at::kBool);
  mask[0][1] = false;
  mask[1][2] = false;
  mask[1][0] = false;  // a missing in frame 1 but the truth does not have it:
  at::Tensor seen = at::ones({2, 3}, at::kBool);
  seen[1][0] = false;  // not scored, and bone a-b is left out of frame 1's sums
  at::Tensor truth_nan = truth.clone();
  truth_nan[1][0][0] = std::nan("");

  ban::MetricsAccumulator acc(chain());
  ban::add(acc, truth_nan, rec, mask, "run", seen);
  ban::Scores s = acc.total();
  REQUIRE(s.entries == 2);
  REQUIRE(s.rmse == Approx(std::sqrt((25.0 + 1.0) / 6.0)));
  REQUIRE(s.mean_position_error == Approx(3.0));
  REQUIRE(s.frames == 2);
  // frame 0: truth 1 + 1 = 2; recovered |ab| = |(4,4)| = sqrt(32), |bc| = |(1,1)-(4,4)| = sqrt(18)
  // frame 1: only bone b-c: truth 1, recovered |(2,1)-(1,0)| = sqrt(2) → sqrt(2) - 1
  const double ble0 = std::sqrt(32.0) + std::sqrt(18.0) - 2.0, ble1 = std::sqrt(2.0) - 1.0;
  REQUIRE(s.bone_length_error == Approx((ble0 + ble1) / 2.0));
  // per bone: frame 0 ab |1-sqrt32|, bc |1-sqrt18|; frame 1 bc |1-sqrt2| (ab not observed in truth)
  REQUIRE(s.bones == 3);
  REQUIRE(s.bone_error == Approx((std::sqrt(32.0) - 1.0 + std::sqrt(18.0) - 1.0 + std::sqrt(2.0) - 1.0) / 3.0));

  // a second clip under another label: exactly the first example
  at::Tensor rec2 = truth.clone();
  rec2[0][2][2] = 2.0;
  at::Tensor mask2 = at::ones({2, 3}, at::kBool);
  mask2[0][2] = false;
  ban::add(acc, truth, rec2, mask2, "walk");
  const auto labels = acc.by_label();
  REQUIRE(labels.size() == 2);
  REQUIRE(labels.at("run").entries == 2);
  REQUIRE(labels.at("walk").mean_position_error == Approx(2.0));
  s = acc.total();
  REQUIRE(s.entries == 3);
  REQUIRE(s.rmse == Approx(std::sqrt((25.0 + 1.0 + 4.0) / 9.0)));
  REQUIRE(s.mean_position_error == Approx((5.0 + 1.0 + 2.0) / 3.0));
  REQUIRE(s.frames == 3);
  REQUIRE(s.bone_length_error == Approx((ble0 + ble1 + std::sqrt(5.0) - 1.0) / 3.0));

  const auto joints = acc.by_joint();
  REQUIRE(joints.size() == 3);
  REQUIRE(joints[0].entries == 0);
  REQUIRE(std::isnan(joints[0].rmse));
  REQUIRE(joints[1].entries == 1);
  REQUIRE(joints[1].mean_position_error == Approx(5.0));
  REQUIRE(joints[1].bones == 1);  // bone a-b ends at b
  REQUIRE(joints[1].bone_error == Approx(std::sqrt(32.0) - 1.0));
  REQUIRE(joints[2].entries == 2);
  REQUIRE(joints[2].rmse == Approx(std::sqrt((1.0 + 4.0) / 6.0)));
  REQUIRE(joints[2].bones == 3);
}

TEST_CASE("metrics reject missing recovered values and mismatched shapes") {
  const at::Tensor truth = truth2();
  at::Tensor rec = truth.clone();
  rec[0][2][1] = std::nan("");
  at::Tensor mask = at::ones({2, 3}, at::kBool);
  mask[0][2] = false;
  REQUIRE_THROWS_AS(ban::score(chain(), truth, rec, mask), ban::DataError);
  REQUIRE_THROWS_AS(ban::score(chain(), truth, truth.narrow(0, 0, 1), mask), ban::ArgumentError);
  REQUIRE_THROWS_AS(ban::score(chain(), truth, truth, mask.narrow(1, 0, 2)), ban::ArgumentError);
  const ban::Scores none = ban::score(chain(), truth, truth, at::ones({2, 3}, at::kBool));
  REQUIRE(none.entries == 0);
  REQUIRE(std::isnan(none.rmse));
  REQUIRE(std::isnan(none.bone_length_error));
  // no bones: position errors only
  const ban::Skeleton loose({"a", "b", "c"}, {-1, -1, -1});
  at::Tensor rec2 = truth.clone();
  rec2[1][1][0] = 4.0;
  const ban::Scores nb = ban::score(loose, truth, rec2, at::ones({2, 3}, at::kBool).index_put_({1, 1}, false));
  REQUIRE(nb.entries == 1);
  REQUIRE(nb.frames == 1);
  REQUIRE(nb.mean_position_error == Approx(3.0));
  REQUIRE(std::isnan(nb.bone_length_error));
  REQUIRE(std::isnan(nb.bone_error));
}

TEST_CASE("score on motions uses the damaged file's missing cells") {
  ban::Motion truth = ban::Motion::make(chain(), 2, 30.0);
  const at::Tensor t = truth2().contiguous();
  std::copy(t.data_ptr<double>(), t.data_ptr<double>() + 18, truth.positions.begin());
  ban::Motion rec = truth;
  rec.at(0, 2, 2) = 2.0;
  ban::Motion damaged = truth;
  damaged.observed[0 * 3 + 2] = 0;
  const ban::Scores s = ban::score(truth, rec, damaged);
  REQUIRE(s.entries == 1);
  REQUIRE(s.mean_position_error == Approx(2.0));
  ban::Motion other = ban::Motion::make(ban::Skeleton({"a", "b", "x"}, {-1, 0, 1}), 2, 30.0);
  REQUIRE_THROWS_AS(ban::score(truth, other, damaged), ban::SkeletonError);
}
