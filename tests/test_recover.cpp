// The recovery facade, compiled without any LibTorch header (the point of the facade).
#include "ban/recover.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "ban/error.hpp"
#include "ban/fill/interpolate.hpp"
#include "ban/io/manifest.hpp"
#include "support/test_data.hpp"

#if defined(TORCH_CHECK) || defined(AT_ERROR) || defined(C10_MACROS_MACROS_H_)
#error "ban/recover.hpp must not pull in LibTorch headers"
#endif

namespace {

std::string model_path() {
  const char* p = std::getenv("BAN_TEST_MODEL");
  REQUIRE(p != nullptr);
  return p;
}

ban::Motion real_clip() {
  ban::io::LoadOptions o;
  o.unit = ban::Unit::Centimetre;
  return ban::io::read_motion(ban::test::cmu_dir() + "/running/09_01.amc", o);  // 148 frames at 120 fps
}

void hide(ban::Motion& m, std::size_t joint, std::size_t from, std::size_t to) {
  for (std::size_t f = from; f < to && f < m.frames(); ++f) {
    m.observed[f * m.joints() + joint] = 0;
    for (int a = 0; a < 3; ++a) m.at(f, joint, a) = std::nan("");
  }
}

void require_filled(const ban::Motion& damaged, const ban::Motion& out) {
  REQUIRE(out.frames() == damaged.frames());
  REQUIRE(out.joints() == damaged.joints());
  REQUIRE(out.observed_count() == out.frames() * out.joints());
  for (double v : out.positions) REQUIRE(std::isfinite(v));
  for (std::size_t i = 0; i < damaged.observed.size(); ++i) {
    if (!damaged.observed[i]) continue;
    REQUIRE(std::memcmp(&out.positions[i * 3], &damaged.positions[i * 3], 3 * sizeof(double)) == 0);
  }
}

}  // namespace

TEST_CASE("recovers a real clip at another frame rate; observed values pass through bit for bit") {
  ban::RecoverOptions o;
  o.model_path = model_path();
  const ban::Recoverer r(o);
  REQUIRE(r.fps() == 30.0);
  REQUIRE(r.joint_names().size() == 31);
  ban::Motion clip = real_clip();
  ban::Motion damaged = clip;
  hide(damaged, clip.skeleton.index("lhand"), 30, 90);
  hide(damaged, clip.skeleton.index("root"), 10, 40);                          // the root
  hide(damaged, clip.skeleton.index("lclavicle"), 50, 70);                     // a shoulder
  for (std::size_t j = 0; j < clip.joints(); ++j) hide(damaged, j, 100, 104);  // every joint
  hide(damaged, clip.skeleton.index("rtoes"), 0, clip.frames());               // whole clip
  const ban::Recovery rec = r.recover(damaged);
  require_filled(damaged, rec.motion);
  REQUIRE(rec.stats.filled == damaged.frames() * damaged.joints() - damaged.observed_count());
  REQUIRE(rec.stats.filled_per_joint[clip.skeleton.index("rtoes")] == clip.frames());
}

TEST_CASE("the boundary blend mixes in the spline by distance to the gap's edge") {
  ban::RecoverOptions o;
  o.model_path = model_path();
  o.boundary_blend_seconds = 0.0;
  const ban::Recoverer network_alone(o);
  o.boundary_blend_seconds = 0.05;
  const ban::Recoverer blended(o);
  const ban::Motion clip = real_clip();
  ban::Motion damaged = clip;
  const std::size_t hand = clip.skeleton.index("lhand"), toes = clip.skeleton.index("rtoes");
  hide(damaged, hand, 30, 90);            // frames 30..89: the nearest observed are 29 and 90
  hide(damaged, toes, 0, clip.frames());  // never observed: no edge, the network alone
  const ban::Motion net = network_alone.fill(damaged);
  const ban::Motion spline = ban::SplineFiller().fill(damaged);
  const ban::Motion out = blended.fill(damaged);
  require_filled(damaged, out);
  for (std::size_t f = 30; f < 90; ++f) {
    const double d = static_cast<double>(std::min(f - 29, 90 - f));
    const double w = std::exp(-d / (120.0 * 0.05));
    for (int a = 0; a < 3; ++a) {
      REQUIRE(out.at(f, hand, a) == Approx(w * spline.at(f, hand, a) + (1 - w) * net.at(f, hand, a)).margin(1e-9));
    }
  }
  // Next to the edge the spline dominates; in the middle of the gap the network does.
  REQUIRE(std::abs(out.at(30, hand, 0) - spline.at(30, hand, 0)) < std::abs(out.at(30, hand, 0) - net.at(30, hand, 0)));
  REQUIRE(std::abs(out.at(60, hand, 0) - net.at(60, hand, 0)) <=
          0.01 * std::abs(net.at(60, hand, 0) - spline.at(60, hand, 0)) + 1e-12);
  for (std::size_t f = 0; f < clip.frames(); ++f)
    for (int a = 0; a < 3; ++a) REQUIRE(out.at(f, toes, a) == net.at(f, toes, a));
  // A blend time that is not one is refused, not silently treated as "off".
  for (double bad : {-0.05, std::nan(""), HUGE_VAL}) {
    o.boundary_blend_seconds = bad;
    REQUIRE_THROWS_AS(ban::Recoverer(o), ban::ArgumentError);
  }
}

TEST_CASE("clips shorter than the window and long clips work") {
  ban::RecoverOptions o;
  o.model_path = model_path();
  const ban::Recoverer r(o);
  ban::Motion clip = real_clip();
  ban::Motion shorter = clip;  // 20 frames at 120 fps = 5 model frames
  shorter.positions.resize(20 * 31 * 3);
  shorter.observed.resize(20 * 31);
  hide(shorter, 4, 5, 15);
  require_filled(shorter, r.fill(shorter));
  ban::Motion longer = clip;  // the clip 6 times over: many overlapping windows
  for (int k = 0; k < 5; ++k) {
    longer.positions.insert(longer.positions.end(), clip.positions.begin(), clip.positions.end());
    longer.observed.insert(longer.observed.end(), clip.observed.begin(), clip.observed.end());
  }
  hide(longer, 7, 100, 400);
  const ban::Recovery rec = r.recover(longer);
  require_filled(longer, rec.motion);
  REQUIRE(rec.stats.windows > 3);
}

TEST_CASE("a Recoverer on its own runs its batches on several threads with the same result") {
  ban::RecoverOptions o;
  o.model_path = model_path();
  o.batch_size = 1;  // one window per batch: many pieces for the helper thread to take
  ban::Motion longer = real_clip();
  const ban::Motion clip = longer;
  for (int k = 0; k < 3; ++k) {
    longer.positions.insert(longer.positions.end(), clip.positions.begin(), clip.positions.end());
    longer.observed.insert(longer.observed.end(), clip.observed.begin(), clip.observed.end());
  }
  hide(longer, 7, 100, 400);
  hide(longer, 12, 50, 300);
  o.threads = 1;
  const ban::Recovery one = ban::Recoverer(o).recover(longer);
  REQUIRE(one.stats.windows > 3);
  o.threads = 3;
  const ban::Recoverer several(o);
  for (int run = 0; run < 3; ++run) REQUIRE(several.fill(longer).positions == one.motion.positions);
  o.threads = -1;
  REQUIRE_THROWS_AS(ban::Recoverer(o), ban::ArgumentError);
}

TEST_CASE("joints are matched by name: unknown and absent joints are listed, mapped or interpolated") {
  ban::RecoverOptions o;
  o.model_path = model_path();
  ban::Motion clip = real_clip();
  std::vector<std::string> names = clip.skeleton.names();
  names[3] = "LeftFoot";
  std::vector<int> parents = clip.skeleton.parents();
  ban::Motion renamed = clip;
  renamed.skeleton = ban::Skeleton(names, parents);
  hide(renamed, 3, 10, 50);
  hide(renamed, 8, 10, 50);
  {
    const ban::Recoverer r(o);
    REQUIRE_THROWS_AS(r.fill(renamed), ban::SkeletonError);
    REQUIRE_THROWS_WITH(r.fill(renamed), Catch::Contains("LeftFoot") && Catch::Contains(clip.skeleton.name(3)));
  }
  {
    ban::RecoverOptions mapped = o;
    mapped.joint_map = {{"LeftFoot", clip.skeleton.name(3)}};
    require_filled(renamed, ban::Recoverer(mapped).fill(renamed));
  }
  {
    ban::RecoverOptions loose = o;
    loose.allow_unmatched_joints = true;
    const ban::Recovery rec = ban::Recoverer(loose).recover(renamed);
    require_filled(renamed, rec.motion);
    REQUIRE(rec.stats.interpolated_joints == std::vector<std::string>{"LeftFoot"});
  }
}

TEST_CASE("unusable clips get clear errors") {
  ban::RecoverOptions o;
  o.model_path = model_path();
  const ban::Recoverer r(o);
  ban::Motion clip = real_clip();
  ban::Motion none = clip;
  for (std::size_t j = 0; j < clip.joints(); ++j) hide(none, j, 0, clip.frames());
  REQUIRE_THROWS_AS(r.fill(none), ban::DataError);
  ban::Motion no_fps = clip;
  no_fps.fps = 0;
  REQUIRE_THROWS_AS(r.fill(no_fps), ban::DataError);
  ban::RecoverOptions missing;
  missing.model_path = "/nonexistent/m.pt";
  REQUIRE_THROWS_AS(ban::Recoverer(missing), ban::IoError);
}

TEST_CASE("joint map files are read with line numbers in errors") {
  const std::string dir = ban::test::scratch_dir("joint_map");
  {
    std::ofstream f(dir + "/ok.map");
    f << "# clip  model\nLeftFoot lfoot\r\nHips,root\n\n";
  }
  auto m = ban::read_joint_map(dir + "/ok.map");
  REQUIRE(m.size() == 2);
  REQUIRE(m.at("Hips") == "root");
  {
    std::ofstream f(dir + "/bad.map");
    f << "LeftFoot lfoot\nHips\n";
  }
  REQUIRE_THROWS_WITH(ban::read_joint_map(dir + "/bad.map"), Catch::Contains("bad.map:2"));
}
