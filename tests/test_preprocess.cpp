#include <ATen/ATen.h>

#include <catch2/catch.hpp>
#include <cmath>

#include "ban/cmu_skeleton.hpp"
#include "ban/error.hpp"
#include "ban/motion_tensor.hpp"
#include "ban/io/bvh.hpp"
#include "ban/preprocess.hpp"
#include "support/test_data.hpp"

namespace {

constexpr double kPi = 3.14159265358979323846;

// A fixed local pose for the CMU skeleton: frame-defining joints at known places (shoulders
// along local x, so the heading is exactly the rotation applied), the rest pseudo-random.
at::Tensor cmu_local_pose() {
  const ban::Skeleton& s = ban::cmu_skeleton();
  at::Tensor pose = at::empty({31, 3}, at::kDouble);
  for (int64_t j = 0; j < 31; ++j) {
    pose[j][0] = std::sin(1.7 * static_cast<double>(j));
    pose[j][1] = std::cos(0.9 * static_cast<double>(j)) * 2.0;
    pose[j][2] = std::sin(2.3 * static_cast<double>(j) + 0.5) * 0.5;
  }
  auto put = [&](const char* name, double x, double y, double z) {
    const auto j = static_cast<int64_t>(s.index(name));
    pose[j][0] = x;
    pose[j][1] = y;
    pose[j][2] = z;
  };
  put("root", 0, 0, 0);
  put("lclavicle", -0.3, 1.5, 0.1);
  put("rclavicle", 0.3, 1.5, 0.1);
  put("lhipjoint", -0.2, -0.1, 0.05);
  put("rhipjoint", 0.2, -0.1, 0.05);
  return pose;
}

// World positions [F, 31, 3]: local pose rotated by heading(t) about y and moved to root(t).
struct Synthetic {
  at::Tensor world, local, root, heading;
};
// curved: the root on a circle and the heading swinging (interpolation in time is then not exact).
Synthetic make_clip(int64_t frames, double heading0, double heading_rate, bool wiggle = false, bool curved = false) {
  const at::Tensor base = cmu_local_pose();
  Synthetic c;
  c.local = base.unsqueeze(0).repeat({frames, 1, 1}).contiguous();
  if (wiggle) {  // move the non-frame joints a little over time
    const ban::Skeleton& s = ban::cmu_skeleton();
    for (int64_t t = 0; t < frames; ++t)
      for (int64_t j = 0; j < 31; ++j) {
        const std::string& n = s.name(static_cast<std::size_t>(j));
        if (n == "root" || n == "lclavicle" || n == "rclavicle" || n == "lhipjoint" || n == "rhipjoint") continue;
        c.local[t][j][0] += 0.1 * std::sin(0.2 * static_cast<double>(t) + static_cast<double>(j));
        c.local[t][j][1] += 0.1 * std::cos(0.13 * static_cast<double>(t) * static_cast<double>(j));
      }
  }
  c.root = at::empty({frames, 3}, at::kDouble);
  c.heading = at::empty({frames}, at::kDouble);
  c.world = at::empty({frames, 31, 3}, at::kDouble);
  for (int64_t t = 0; t < frames; ++t) {
    const double tt = static_cast<double>(t);
    const double h = heading0 + heading_rate * tt + (curved ? 0.6 * std::sin(0.3 * tt) : 0.0);
    double rx = 10.0 + 0.5 * tt, ry = 3.0 + 0.01 * tt, rz = -4.0 + 0.25 * tt;  // linear root path
    if (curved)
      rx = 10.0 + 2.0 * std::cos(0.35 * tt), ry = 3.0 + 0.3 * std::sin(0.5 * tt), rz = -4.0 + 2.0 * std::sin(0.35 * tt);
    c.root[t][0] = rx;
    c.root[t][1] = ry;
    c.root[t][2] = rz;
    c.heading[t] = h;
    for (int64_t j = 0; j < 31; ++j) {
      const double lx = c.local[t][j][0].item<double>(), ly = c.local[t][j][1].item<double>(),
                   lz = c.local[t][j][2].item<double>();
      c.world[t][j][0] = rx + lx * std::cos(h) - lz * std::sin(h);
      c.world[t][j][1] = ry + ly;
      c.world[t][j][2] = rz + lx * std::sin(h) + lz * std::cos(h);
    }
  }
  return c;
}

int64_t idx(const char* name) { return static_cast<int64_t>(ban::cmu_skeleton().index(name)); }

double max_abs(const at::Tensor& t) { return t.abs().max().item<double>(); }

}  // namespace

TEST_CASE("average bone length counts only bones with both joints observed") {
  const ban::Skeleton chain({"a", "b", "c"}, {-1, 0, 1});
  at::Tensor p = at::zeros({2, 3, 3}, at::kDouble);
  p[0][1][0] = 1.0;  // |ab| = 1
  p[0][2][0] = 4.0;  // |bc| = 3
  p[1][1][1] = 2.0;  // |ab| = 2
  p[1][2][1] = 2.0;
  p[1][2][2] = 5.0;  // |bc| = 5, but c is missing in frame 1
  at::Tensor o = at::ones({2, 3}, at::kBool);
  o[1][2] = false;
  REQUIRE(ban::average_bone_length(p, o, chain).item<double>() == Approx((1.0 + 3.0 + 2.0) / 3.0));
  // batched: [2 clips, 2 frames, 3, 3]
  at::Tensor batch = at::stack({p, p * 2.0});
  at::Tensor lengths = ban::average_bone_length(batch, at::stack({o, o}), chain);
  REQUIRE(lengths.sizes() == at::IntArrayRef({2}));
  REQUIRE(lengths[1].item<double>() == Approx(4.0));
  REQUIRE_THROWS_AS(ban::average_bone_length(p, at::zeros({2, 3}, at::kBool), chain), ban::DataError);
  REQUIRE_THROWS_AS(ban::average_bone_length(p, at::ones({2, 2}, at::kBool), chain), ban::ArgumentError);
}

TEST_CASE("the local frame puts the root at the origin and the shoulders along x") {
  const Synthetic c = make_clip(40, 0.3, 0.05, true);
  const at::Tensor observed = at::ones({40, 31}, at::kBool);
  const ban::LocalFrame frame = ban::estimate_local_frame(c.world, observed, ban::cmu_skeleton());
  REQUIRE(max_abs(frame.origin - c.root) < 1e-12);
  REQUIRE(max_abs(frame.heading - c.heading) < 1e-12);
  const at::Tensor local = ban::to_local(c.world, frame);
  REQUIRE(max_abs(local - c.local) < 1e-12);
  REQUIRE(max_abs(local.select(1, idx("root"))) < 1e-12);
  // the shoulder line is the local x axis: equal local y and z
  const at::Tensor d = local.select(1, idx("rclavicle")) - local.select(1, idx("lclavicle"));
  REQUIRE(max_abs(d.narrow(1, 1, 2)) < 1e-12);
  REQUIRE(d.select(1, 0).min().item<double>() > 0.0);
  REQUIRE(max_abs(ban::from_local(local, frame) - c.world) < 1e-12);
}

TEST_CASE("a missing root or shoulder is carried by its steadiest partners: exact on a rigid pelvis and torso") {
  // The frame-defining joints (root, hips, clavicles) are rigid in this clip and the others
  // wiggle, so each missing one is carried by the other four; the root moves on a circle and the
  // heading swings, which interpolation in time would not follow.
  const Synthetic c = make_clip(30, 0.2, 0.04, true, true);
  at::Tensor observed = at::ones({30, 31}, at::kBool);
  // root missing in the first 3 frames, frames 8..12 and the last 2; one shoulder missing in
  // each of the frames 14..24 (so that three partners are observed in both frames of each carry)
  for (int64_t t : {0, 1, 2, 8, 9, 10, 11, 12, 28, 29}) observed[t][idx("root")] = false;
  for (int64_t t = 14; t < 25; ++t) observed[t][t % 2 ? idx("lclavicle") : idx("rclavicle")] = false;
  at::Tensor world = c.world.clone();
  world.masked_fill_(observed.logical_not().unsqueeze(-1), std::nan(""));  // the estimate must not read these
  const ban::LocalFrame frame = ban::estimate_local_frame(world, observed, ban::cmu_skeleton());
  REQUIRE(max_abs(frame.origin - c.root) < 1e-9);  // the clip's ends too: carried, not held
  REQUIRE(max_abs(frame.heading - c.heading) < 1e-9);
  // The root, a hip and both clavicles missing together: carried by the other observed joints of
  // this (now wholly rigid) body, the heading too.
  const Synthetic straight = make_clip(20, 0.5, 0.0, false, false);
  at::Tensor few = at::ones({20, 31}, at::kBool);
  for (int64_t t = 8; t < 14; ++t)
    for (const char* n : {"root", "lhipjoint", "lclavicle", "rclavicle"}) few[t][idx(n)] = false;
  const ban::LocalFrame f2 = ban::estimate_local_frame(straight.world, few, ban::cmu_skeleton());
  REQUIRE(max_abs(f2.origin - straight.root) < 1e-9);
  REQUIRE(max_abs(f2.heading - straight.heading) < 1e-9);
}

TEST_CASE("a missing root that no partner carries is interpolated over time and held at the ends") {
  const Synthetic c = make_clip(30, 0.2, 0.04, true);
  at::Tensor observed = at::ones({30, 31}, at::kBool);
  // nothing observed in the first 3 frames, frames 10..14 and the last 2
  for (int64_t t : {0, 1, 2, 10, 11, 12, 13, 14, 28, 29}) observed[t].fill_(false);
  at::Tensor world = c.world.clone();
  world.masked_fill_(observed.logical_not().unsqueeze(-1), std::nan(""));
  const ban::LocalFrame frame = ban::estimate_local_frame(world, observed, ban::cmu_skeleton());
  // root path and heading are linear in time, so interpolation is exact inside...
  REQUIRE(max_abs(frame.origin.narrow(0, 3, 25) - c.root.narrow(0, 3, 25)) < 1e-9);
  REQUIRE(max_abs(frame.heading.narrow(0, 3, 25) - c.heading.narrow(0, 3, 25)) < 1e-9);
  // ...and the ends hold the nearest observed value
  for (int64_t t : {0, 1, 2}) REQUIRE(max_abs(frame.origin[t] - c.root[3]) < 1e-12);
  for (int64_t t : {28, 29}) REQUIRE(max_abs(frame.origin[t] - c.root[27]) < 1e-12);
  REQUIRE(frame.origin.isfinite().all().item<bool>());
}

TEST_CASE("heading interpolation takes the short way round through +-pi") {
  const Synthetic c = make_clip(21, 3.0, 0.03, false);  // 3.0 .. 3.6 rad, crossing pi
  at::Tensor observed = at::ones({21, 31}, at::kBool);
  for (int64_t t = 1; t < 20; ++t) observed[t][idx("lclavicle")] = false;  // only ends usable
  const ban::LocalFrame frame = ban::estimate_local_frame(c.world, observed, ban::cmu_skeleton());
  for (int64_t t = 0; t < 21; ++t) {
    const double want = c.heading[t].item<double>(), got = frame.heading[t].item<double>();
    REQUIRE(std::cos(got) == Approx(std::cos(want)).margin(1e-9));
    REQUIRE(std::sin(got) == Approx(std::sin(want)).margin(1e-9));
  }
}

TEST_CASE("fallbacks when the root or shoulders are never observed") {
  const Synthetic c = make_clip(10, -1.0, 0.02, false);
  const ban::Skeleton& s = ban::cmu_skeleton();
  at::Tensor observed = at::ones({10, 31}, at::kBool);
  observed.select(1, idx("root")).fill_(false);
  observed.select(1, idx("lclavicle")).fill_(false);
  SECTION("hips give the origin (their midpoint) and the heading") {
    const ban::LocalFrame f = ban::estimate_local_frame(c.world, observed, s);
    const at::Tensor mid = 0.5 * (c.world.select(1, idx("lhipjoint")) + c.world.select(1, idx("rhipjoint")));
    REQUIRE(max_abs(f.origin - mid) < 1e-12);
    REQUIRE(max_abs(f.heading - c.heading) < 1e-12);  // hips are along local x too
  }
  SECTION("without hips: centroid of the observed joints and heading 0") {
    observed.select(1, idx("lhipjoint")).fill_(false);
    const ban::LocalFrame f = ban::estimate_local_frame(c.world, observed, s);
    const at::Tensor o = observed.unsqueeze(-1).to(at::kDouble);
    const at::Tensor centroid = (c.world * o).sum(1) / o.sum(1);
    REQUIRE(max_abs(f.origin - centroid) < 1e-12);
    REQUIRE(max_abs(f.heading) == 0.0);
  }
  SECTION("hip fallback can be switched off") {
    const ban::LocalFrame f =
        ban::estimate_local_frame(c.world, observed, s, ban::LocalFrameOptions().left_hip("").right_hip(""));
    REQUIRE(max_abs(f.heading) == 0.0);
  }
  SECTION("nothing observed: origin 0, heading 0") {
    const ban::LocalFrame f = ban::estimate_local_frame(c.world, at::zeros({10, 31}, at::kBool), s);
    REQUIRE(max_abs(f.origin) == 0.0);
    REQUIRE(max_abs(f.heading) == 0.0);
  }
  REQUIRE_THROWS_AS(ban::estimate_local_frame(c.world, observed, s, ban::LocalFrameOptions().root("pelvis")),
                    ban::SkeletonError);
}

TEST_CASE("normaliser statistics, range and serialisation") {
  // 2 joints, observed entries only: joint 0 x values 1, 3 (a masked 100 is ignored)
  at::Tensor p = at::zeros({3, 2, 3}, at::kDouble);
  p[0][0][0] = 1.0;
  p[1][0][0] = 3.0;
  p[2][0][0] = 100.0;
  p[0][1][1] = -4.0;
  p[1][1][1] = 2.0;
  p[2][1][1] = 5.0;
  at::Tensor o = at::ones({3, 2}, at::kBool);
  o[2][0] = false;
  const ban::Normaliser n = ban::Normaliser::fit({p}, {o});
  REQUIRE(n.mean()[0][0].item<double>() == Approx(2.0));
  REQUIRE(n.mean()[1][1].item<double>() == Approx(1.0));
  REQUIRE(n.scale() == Approx(5.0));  // |-4 - 1|
  const at::Tensor y = n.forward(p);
  REQUIRE(max_abs(y.masked_fill(o.logical_not().unsqueeze(-1), 0.0)) == Approx(1.0));
  REQUIRE(max_abs(n.inverse(y) - p) < 1e-12);

  const ban::Normaliser j = ban::Normaliser::from_json(n.to_json());
  REQUIRE(at::equal(j.mean(), n.mean()));
  REQUIRE(j.scale() == n.scale());
  const ban::Normaliser t = ban::Normaliser::from_named_tensors(n.named_tensors());
  REQUIRE(at::equal(t.mean(), n.mean()));
  REQUIRE(t.scale() == n.scale());

  REQUIRE_THROWS_AS(ban::Normaliser::from_json("{"), ban::ParseError);
  REQUIRE_THROWS_AS(ban::Normaliser::from_json(R"({"format":"other"})"), ban::ParseError);
  REQUIRE_THROWS_AS(
      ban::Normaliser::from_json(R"({"format":"ban-normaliser","version":1,"joints":1,"mean":[[0,0]],"scale":1})"),
      ban::ParseError);
  REQUIRE_THROWS_AS(
      ban::Normaliser::from_json(R"({"format":"ban-normaliser","version":1,"joints":1,"mean":[[0,0,0]],"scale":0})"),
      ban::ParseError);
  REQUIRE_THROWS_AS(ban::Normaliser::fit({p}, {at::zeros({3, 2}, at::kBool)}), ban::DataError);
  REQUIRE_THROWS_AS(ban::Normaliser().forward(p), ban::ArgumentError);
}

TEST_CASE("preprocess then inverse reproduces the positions, with missing root and shoulders") {
  const Synthetic a = make_clip(50, 0.7, -0.03, true);
  const Synthetic b = make_clip(50, -2.0, 0.08, true);
  at::Tensor world = at::stack({a.world, b.world * 1.3});  // [2 clips, 50, 31, 3], different sizes
  at::Tensor observed = at::ones({2, 50, 31}, at::kBool);
  for (int64_t t = 0; t < 50; t += 3) observed[0][t][idx("root")] = false;
  for (int64_t t = 10; t < 30; ++t) observed[0][t][idx("rclavicle")] = false;
  for (int64_t t = 0; t < 20; ++t) observed[1][t][idx("lclavicle")] = false;
  for (int64_t t = 40; t < 50; ++t) observed[1][t][idx("root")] = false;
  observed[1][7][idx("lhumerus")] = false;

  const ban::Skeleton& s = ban::cmu_skeleton();
  ban::Preprocessor pre(s, ban::PreprocessOptions().reference_bone_length(2.0));
  const ban::Preprocessed local = pre.to_local(world, observed);
  // (a) each clip now has average bone length 2
  const at::Tensor len = ban::average_bone_length(local.data, observed, s);
  REQUIRE(max_abs(len - 2.0) < 1e-9);
  pre.set_normaliser(ban::Normaliser::fit({local.data}, {observed}));

  const ban::Preprocessed out = pre.forward(world, observed);
  REQUIRE(out.data.sizes() == world.sizes());
  REQUIRE(out.transform.scale.sizes() == at::IntArrayRef({2}));
  const at::Tensor seen = observed.unsqueeze(-1);
  REQUIRE(max_abs(out.data.masked_select(seen.expand_as(out.data))) <= 1.0 + 1e-12);
  REQUIRE(max_abs(out.data.masked_select(seen.logical_not().expand_as(out.data))) == 0.0);

  // a "recovered" tensor: normalised values everywhere, including at missing entries
  const at::Tensor full = pre.normaliser().forward(local.data);
  const at::Tensor back = pre.inverse(full, out.transform);
  const double size = max_abs(world - world.mean({1, 2}, true));
  REQUIRE(max_abs(back - world) < 1e-4 * size);
  REQUIRE(max_abs(pre.inverse(out.data, out.transform).masked_select(seen.expand_as(world)) -
                  world.masked_select(seen.expand_as(world))) < 1e-4 * size);

  // a single clip [F, J, 3] works the same as its batch entry
  const ban::Preprocessed one = pre.forward(world[1], observed[1]);
  REQUIRE(max_abs(one.data - out.data[1]) < 1e-12);
  REQUIRE(max_abs(pre.inverse(one.data, one.transform).masked_select(seen[1].expand_as(world[1])) -
                  world[1].masked_select(seen[1].expand_as(world[1]))) < 1e-4 * size);

  REQUIRE_THROWS_AS(ban::Preprocessor(s).forward(world, observed), ban::ArgumentError);
  REQUIRE_THROWS_AS(ban::Preprocessor(ban::Skeleton({"a"}, {-1})), ban::SkeletonError);
}

TEST_CASE("motion <-> tensors") {
  ban::Motion m = ban::Motion::make(ban::Skeleton({"a", "b"}, {-1, 0}), 3, 30.0);
  for (std::size_t i = 0; i < m.positions.size(); ++i) m.positions[i] = static_cast<double>(i);
  m.observed[3] = 0;
  m.unit = ban::Unit::Centimetre;
  m.source = "x.csv";
  const at::Tensor p = ban::positions_tensor(m);
  const at::Tensor o = ban::observed_tensor(m);
  REQUIRE(p.sizes() == at::IntArrayRef({3, 2, 3}));
  REQUIRE(p.scalar_type() == at::kDouble);
  REQUIRE(p[2][1][2].item<double>() == 17.0);
  REQUIRE(o.scalar_type() == at::kBool);
  REQUIRE(!o[1][1].item<bool>());
  REQUIRE(o.sum().item<int64_t>() == 5);
  const ban::Motion back = ban::motion_from_tensors(m, p.to(at::kFloat), o);
  REQUIRE(back.unit == ban::Unit::Centimetre);
  REQUIRE(back.source == "x.csv");
  REQUIRE(back.observed == m.observed);
  REQUIRE(back.at(2, 1, 2) == 17.0);
  REQUIRE(std::isnan(back.at(1, 1, 0)));  // unobserved entries become NaN
  REQUIRE_THROWS_AS(ban::motion_from_tensors(m, p.narrow(1, 0, 1), o), ban::ArgumentError);
  at::Tensor bad = p.clone();
  bad[0][0][0] = std::nan("");
  REQUIRE_THROWS_AS(ban::motion_from_tensors(m.skeleton, 30.0, bad, o), ban::DataError);
}

TEST_CASE("frame_joints_for: the CMU defaults, else the recognised convention's joints at those points") {
  const ban::LocalFrameOptions cmu = ban::frame_joints_for(ban::cmu_skeleton());
  CHECK(cmu.root() == "root");
  CHECK(cmu.left_shoulder() == "lclavicle");
  const ban::Motion bn = ban::io::read_bvh(ban::test::data_dir() + "/bandai_namco/dataset-1_bow_active_001.bvh");
  const ban::LocalFrameOptions f = ban::frame_joints_for(bn.skeleton);
  CHECK(f.root() == "Hips");
  CHECK(f.left_shoulder() == "UpperArm_L");
  CHECK(f.right_shoulder() == "UpperArm_R");
  CHECK(f.left_hip() == "UpperLeg_L");
  CHECK(f.right_hip() == "UpperLeg_R");
  // The frame it gives puts the shoulders along local x (left to right), as for CMU.
  const ban::Preprocessor pre(bn.skeleton, ban::PreprocessOptions().frame(f));
  const auto local = pre.to_local(ban::positions_tensor(bn), ban::observed_tensor(bn)).data;
  const auto l = *bn.skeleton.find("UpperArm_L"), r = *bn.skeleton.find("UpperArm_R");
  CHECK(local[0][static_cast<int64_t>(r)][0].item<double>() > local[0][static_cast<int64_t>(l)][0].item<double>());
  // Unknown names: an error naming the closest convention.
  const ban::Skeleton odd({"a", "b", "c"}, {-1, 0, 0});
  try {
    ban::frame_joints_for(odd);
    FAIL("no error");
  } catch (const ban::SkeletonError& e) {
    CHECK_THAT(e.what(), Catch::Contains("closest"));
  }
}
