#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <optional>
#include <memory>

#include "ban/error.hpp"
#include "ban/fill/ensemble.hpp"
#include "ban/fill/interpolate.hpp"

#include "support/fill_expect.hpp"

namespace {

using ban::test::chain;
using ban::test::hide;
using ban::test::max_missing_error;
using ban::test::require_contract;

// A smooth clip: joint j moves on its own sine.
ban::Motion sines(std::size_t J, std::size_t F, double fps = 30.0) {
  ban::Motion m = ban::Motion::make(chain(J), F, fps);
  m.unit = ban::Unit::Centimetre;
  for (std::size_t f = 0; f < F; ++f)
    for (std::size_t j = 0; j < J; ++j)
      for (int a = 0; a < 3; ++a)
        m.at(f, j, a) = 10.0 * std::sin(0.07 * static_cast<double>(f) * (1 + a) + static_cast<double>(j));
  return m;
}

// Knows the truth: fills every missing entry with it, plus a fixed offset (0 = an oracle).
class TruthFiller : public ban::GapFiller {
 public:
  TruthFiller(ban::Motion truth, double offset, std::string name)
      : truth_(std::move(truth)), offset_(offset), name_(std::move(name)) {}
  std::string name() const override { return name_; }
  ban::Motion fill(const ban::Motion& damaged) const override {
    ++calls;
    seen.push_back(damaged);
    ban::Motion out = damaged;
    for (std::size_t i = 0; i < out.observed.size(); ++i) {
      if (out.observed[i]) continue;
      out.observed[i] = 1;
      for (std::size_t a = 0; a < 3; ++a) out.positions[3 * i + a] = truth_.positions[3 * i + a] + offset_;
    }
    return out;
  }
  mutable int calls = 0;
  mutable std::vector<ban::Motion> seen;

 private:
  ban::Motion truth_;
  double offset_;
  std::string name_;
};

// Always fails, as a member whose model cannot run would.
class FailingFiller : public ban::GapFiller {
 public:
  std::string name() const override { return "failing"; }
  ban::Motion fill(const ban::Motion& damaged) const override { throw ban::DataError("cannot fill", damaged.source); }
};

// Fills a missing sample of frame f with the truth plus offset(f), or leaves it missing where
// offset(f) is empty (a partial member).
class OffsetFiller : public ban::GapFiller {
 public:
  using Offset = std::function<std::optional<double>(std::size_t)>;
  OffsetFiller(ban::Motion truth, std::string name, Offset offset)
      : truth_(std::move(truth)), name_(std::move(name)), offset_(std::move(offset)) {}
  std::string name() const override { return name_; }
  ban::Motion fill(const ban::Motion& d) const override {
    ban::Motion out = d;
    for (std::size_t f = 0; f < d.frames(); ++f) {
      const std::optional<double> off = offset_(f);
      for (std::size_t j = 0; j < d.joints() && off; ++j) {
        if (d.is_observed(f, j)) continue;
        out.observed[f * d.joints() + j] = 1;
        for (int ax = 0; ax < 3; ++ax) out.at(f, j, ax) = truth_.at(f, j, ax) + *off;
      }
    }
    return out;
  }

 private:
  ban::Motion truth_;
  std::string name_;
  Offset offset_;
};

// A 4-joint sine clip with joint 2 missing in frames 140-169, and two members that fill it with
// the truth plus 0.2 ("better") and 0.3 ("worse").
struct OneGap {
  ban::Motion truth = sines(4, 300);
  ban::Motion damaged = [this] {
    ban::Motion d = truth;
    for (std::size_t f = 140; f < 170; ++f) hide(d, f, 2);
    return d;
  }();
  std::shared_ptr<TruthFiller> better = std::make_shared<TruthFiller>(truth, 0.2, "better");
  std::shared_ptr<TruthFiller> worse = std::make_shared<TruthFiller>(truth, 0.3, "worse");
};

}  // namespace

TEST_CASE("the ensemble gives a gap to the member that was right on its probes") {
  const ban::Motion truth = sines(4, 300);
  ban::Motion damaged = truth;
  for (std::size_t f = 140; f < 170; ++f) hide(damaged, f, 2);
  auto good = std::make_shared<TruthFiller>(truth, 0.01, "good");
  auto bad = std::make_shared<TruthFiller>(truth, 5.0, "bad");
  ban::EnsembleOptions o;
  o.prior_seconds = 0.0;  // probes alone
  o.single_pass = GENERATE(true, false);
  const ban::EnsembleFiller ensemble({{bad}, {good}}, o);
  std::vector<ban::EnsembleGap> report;
  const ban::Motion out = ensemble.fill(damaged, &report);
  require_contract(damaged, out);
  REQUIRE(report.size() == 1);
  const ban::EnsembleGap& g = report[0];
  CHECK(g.joint == 2);
  CHECK(g.first == 140);
  CHECK(g.frames == 30);
  CHECK(g.source == "probes");
  CHECK(g.probe_frames == 60);  // one probe before and one after, each as long as the gap
  CHECK(g.probe_rmse[0] == Approx(5.0));
  CHECK(g.probe_rmse[1] == Approx(0.01));
  CHECK(g.expected_rmse[1] == Approx(0.01));
  CHECK(g.weights[0] == 0.0);  // more than keep_within times the best error: left out
  CHECK(g.weights[1] == 1.0);
  CHECK(max_missing_error(truth, damaged, out) == Approx(0.01));
  // Each member filled the probed copy once, and the clip itself once unless single_pass.
  CHECK(good->calls == (o.single_pass ? 1 : 2));
}

TEST_CASE("probes are separate gaps of the same joint and length, away from every real gap") {
  const ban::Motion truth = sines(3, 400);
  ban::Motion damaged = truth;
  for (std::size_t f = 100; f < 120; ++f) hide(damaged, f, 1);
  for (std::size_t f = 200; f < 260; ++f) hide(damaged, f, 1);
  for (std::size_t f = 0; f < 50; ++f) hide(damaged, f, 0);
  auto probe_seer = std::make_shared<TruthFiller>(truth, 0.0, "oracle");
  ban::EnsembleOptions o;
  o.guard_fraction = 0.5;
  o.min_guard_seconds = 0.0;
  const ban::EnsembleFiller ensemble({{probe_seer}}, o);
  std::vector<ban::EnsembleGap> report;
  (void)ensemble.fill(damaged, &report);
  REQUIRE(probe_seer->seen.size() == 1);  // single pass: only the probed copy
  const ban::Motion& probed = probe_seer->seen[0];
  // Every originally missing entry is still missing; new missing runs are probes.
  for (std::size_t i = 0; i < damaged.observed.size(); ++i)
    if (!damaged.observed[i]) REQUIRE(!probed.observed[i]);
  for (std::size_t j = 0; j < 3; ++j) {
    std::size_t run = 0;
    for (std::size_t f = 0; f <= probed.frames(); ++f) {
      const bool probe = f < probed.frames() && !probed.is_observed(f, j) && damaged.is_observed(f, j);
      if (probe) {
        ++run;
        // guard: at least half the probe's gap length of observed frames on both sides
        continue;
      }
      if (run > 0) {
        const std::size_t first = f - run;
        INFO("joint " << j << " probe at " << first << " of " << run << " frames");
        CHECK((run == 20 || run == 60 || run == 50 || run == 25));
        const std::size_t guard = (run + 1) / 2;
        for (std::size_t k = (first >= guard ? first - guard : 0); k < std::min(probed.frames(), f + guard); ++k) {
          if (k >= first && k < f) continue;
          CHECK(probed.is_observed(k, j));
        }
        run = 0;
      }
    }
  }
  for (const auto& g : report) CHECK(g.source == "probes");
}

TEST_CASE("a gap with no room for probes borrows its joint's probes, then the clip's, then the priors") {
  const ban::Motion truth = sines(3, 100);  // 30 fps, cm
  ban::Motion damaged = truth;
  for (std::size_t f = 0; f < 100; ++f) hide(damaged, f, 0);  // never observed: no probe possible
  auto a = std::make_shared<TruthFiller>(truth, 1.0, "a");
  auto b = std::make_shared<TruthFiller>(truth, 2.0, "b");
  // Priors: a 1 cm + 0 cm/s, b 0.5 cm + 1 cm/s; the gap is 100 frames = 3.33 s.
  const std::vector<ban::EnsembleMember> members{{a, 0.01, 0.0}, {b, 0.005, 0.01}};
  const double pb = 0.5 + 100.0 / 30.0;
  {
    ban::EnsembleOptions o;
    o.keep_within = 10;
    const ban::EnsembleFiller ensemble(members, o);
    std::vector<ban::EnsembleGap> report;
    const ban::Motion out = ensemble.fill(damaged, &report);
    require_contract(damaged, out);
    REQUIRE(report.size() == 1);
    CHECK(report[0].source == "prior");
    CHECK(report[0].expected_rmse[0] == Approx(1.0));
    CHECK(report[0].expected_rmse[1] == Approx(pb));
    const double wa = 1 / (1 + 0.04), wb = 1 / (pb * pb + 0.04);  // floor 0.2 cm
    CHECK(report[0].weights[0] == Approx(wa / (wa + wb)));
    CHECK(std::isnan(report[0].probe_rmse[0]));
    CHECK(out.at(50, 0, 1) == Approx(truth.at(50, 0, 1) + (wa * 1 + wb * 2) / (wa + wb)));
  }
  // A 10-frame gap elsewhere: its probes are no evidence for a gap ten times longer.
  for (std::size_t f = 40; f < 50; ++f) hide(damaged, f, 1);
  ban::EnsembleOptions o;
  o.prior_seconds = 0.5;  // 15 frames at 30 fps
  std::vector<ban::EnsembleGap> report;
  (void)ban::EnsembleFiller(members, o).fill(damaged, &report);
  REQUIRE(report.size() == 2);
  CHECK(report[0].source == "prior");
  CHECK(report[1].source == "probes");
}

TEST_CASE("a gap without probes of its own takes comparable probes of its joint, then of the clip") {
  const ban::Motion truth = sines(3, 60);
  ban::Motion damaged = truth;
  for (std::size_t f = 50; f < 60; ++f) hide(damaged, f, 1);  // 10 frames: room for probes before it
  for (std::size_t f = 24; f < 36; ++f) hide(damaged, f, 2);  // 12 frames in the middle: no room
  auto a = std::make_shared<TruthFiller>(truth, 1.0, "a");
  auto b = std::make_shared<TruthFiller>(truth, 2.0, "b");
  ban::EnsembleOptions o;
  o.guard_fraction = 2.0;  // a probe keeps twice the gap's length away from every gap of its joint
  o.prior_seconds = 0.5;   // 15 frames at 30 fps
  o.probes_per_gap = 1;
  std::vector<ban::EnsembleGap> report;
  (void)ban::EnsembleFiller({{a, 0.01, 0.0}, {b, 0.005, 0.01}}, o).fill(damaged, &report);
  REQUIRE(report.size() == 2);
  const ban::EnsembleGap& own = report[0].joint == 1 ? report[0] : report[1];
  const ban::EnsembleGap& pooled = report[0].joint == 2 ? report[0] : report[1];
  CHECK(own.source == "probes");
  CHECK(pooled.source == "clip");  // joint 1's 10-frame probe: within half of 12 either way
  REQUIRE(pooled.probe_frames == 10);
  // Probe RMSE 1 and 2 cm over 10 frames, shrunk (geometrically) towards the priors with 15
  // frames' weight.
  const double p12 = 0.5 + 12.0 / 30.0;
  CHECK(pooled.expected_rmse[0] == Approx(1.0));
  CHECK(pooled.expected_rmse[1] == Approx(std::exp((10 * std::log(2.0) + 15 * std::log(p12)) / 25)));
}

TEST_CASE("a gap with no room for its own probes borrows probes of its length on other joints") {
  const ban::Motion truth = sines(3, 100);
  ban::Motion damaged = truth;
  for (std::size_t f = 10; f < 90; ++f) hide(damaged, f, 0);  // 80 frames: no room on joint 0
  auto a = std::make_shared<TruthFiller>(truth, 1.0, "a");
  auto b = std::make_shared<TruthFiller>(truth, 2.0, "b");
  ban::EnsembleOptions o;
  o.prior_seconds = 0.0;
  std::vector<ban::EnsembleGap> report;
  (void)ban::EnsembleFiller({{b}, {a}}, o).fill(damaged, &report);
  REQUIRE(report.size() == 1);
  CHECK(report[0].source == "other joints");
  CHECK(report[0].probe_frames == 160);  // joints 1 and 2, 80 frames each
  CHECK(report[0].probe_rmse[0] == Approx(2.0));
  CHECK(report[0].probe_rmse[1] == Approx(1.0));
  CHECK(report[0].weights[1] > report[0].weights[0]);
  // Each member filled the copy with the borrowed probes hidden, and the clip itself (no probe of
  // its own was placed, so there is no probed copy to take the real gap from).
  CHECK(a->calls == 2);
  CHECK(a->seen.front().observed_count() == 300 - 80 - 160);
  o.borrow_probes = false;
  report.clear();
  (void)ban::EnsembleFiller({{b}, {a}}, o).fill(damaged, &report);
  CHECK(report[0].source == "prior");
}

TEST_CASE("a partial member is weighted only where it filled, and scored only on what it filled") {
  const ban::Motion truth = sines(3, 300);
  ban::Motion damaged = truth;
  for (std::size_t f = 140; f < 170; ++f) hide(damaged, f, 1);
  // Leaves every missing sample of frames >= 150 unfilled, with a tiny error elsewhere.
  auto half = std::make_shared<OffsetFiller>(
      truth, "half", [](std::size_t f) { return f < 150 ? std::optional<double>(0.01) : std::nullopt; });
  auto full = std::make_shared<TruthFiller>(truth, 3.0, "full");
  ban::EnsembleOptions o;
  o.prior_seconds = 0.0;
  ban::EnsembleMember partial(half, 0.03, 0.0, "half");
  partial.partial = true;
  std::vector<ban::EnsembleGap> report;
  const ban::Motion out = ban::EnsembleFiller({partial, {full}}, o).fill(damaged, &report);
  require_contract(damaged, out);
  REQUIRE(report.size() == 1);
  // On the 10 frames it filled it was far better: all their weight; the other 20 the full member's.
  CHECK(report[0].weights[0] == Approx(10.0 / 30.0));
  CHECK(report[0].weights[1] == Approx(20.0 / 30.0));
  CHECK(out.at(145, 1, 0) == Approx(truth.at(145, 1, 0) + 0.01));
  CHECK(out.at(160, 1, 0) == Approx(truth.at(160, 1, 0) + 3.0));  // left to the full member
  // Not marked partial, the same member is an error; and an ensemble of partial members only too.
  REQUIRE_THROWS_WITH(ban::EnsembleFiller({{half}, {full}}, o).fill(damaged), Catch::Contains("left samples missing"));
  REQUIRE_THROWS_AS(ban::EnsembleFiller({partial}, o), ban::ArgumentError);
}

TEST_CASE("the ensemble keeps observed values bit for bit and works with real fillers") {
  const ban::Motion truth = sines(5, 240);
  ban::Motion damaged = truth;
  for (std::size_t f = 60; f < 75; ++f) hide(damaged, f, 3);
  for (std::size_t f = 150; f < 190; ++f) hide(damaged, f, 1);
  const ban::EnsembleFiller ensemble(
      {{std::make_shared<ban::LinearFiller>()}, {std::make_shared<ban::SplineFiller>()}});
  std::vector<ban::EnsembleGap> report;
  const ban::Motion out = ensemble.fill(damaged, &report);
  require_contract(damaged, out);
  // A weighted mean of the two fills, each gap leaning towards the member its probes favour.
  const ban::Motion spline = ban::SplineFiller().fill(damaged), linear = ban::LinearFiller().fill(damaged);
  CHECK(max_missing_error(truth, damaged, out) <=
        std::max(max_missing_error(truth, damaged, linear), max_missing_error(truth, damaged, spline)) + 1e-9);
  // Members filled at the same time give the same bytes as one after the other.
  ban::EnsembleOptions serial;
  serial.threads = 1;
  const ban::EnsembleFiller one_thread(
      {{std::make_shared<ban::LinearFiller>()}, {std::make_shared<ban::SplineFiller>()}}, serial);
  CHECK(one_thread.fill(damaged).positions == out.positions);
  REQUIRE(report.size() == 2);
  for (const auto& g : report) {
    CHECK(g.source == "probes");
    CHECK((g.probe_rmse[0] < g.probe_rmse[1]) == (g.weights[0] > g.weights[1]));
    CHECK(g.weights[0] + g.weights[1] == Approx(1.0));
  }
}

TEST_CASE("a member's error reaches the caller whether members fill in parallel or not") {
  ban::Motion damaged = sines(4, 120);
  for (std::size_t f = 30; f < 40; ++f) hide(damaged, f, 2);
  for (std::size_t threads : {std::size_t{1}, std::size_t{3}}) {
    ban::EnsembleOptions o;
    o.threads = threads;
    const ban::EnsembleFiller e({{std::make_shared<ban::LinearFiller>()},
                                 {std::make_shared<FailingFiller>()},
                                 {std::make_shared<ban::SplineFiller>()}},
                                o);
    CHECK_THROWS_AS(e.fill(damaged), ban::DataError);
  }
}

TEST_CASE("the ensemble refuses bad members and options") {
  auto f = std::make_shared<ban::LinearFiller>();
  CHECK_THROWS_AS(ban::EnsembleFiller({}), ban::ArgumentError);
  CHECK_THROWS_AS(ban::EnsembleFiller({{nullptr}}), ban::ArgumentError);
  CHECK_THROWS_AS(ban::EnsembleFiller({{f, 0.0}}), ban::ArgumentError);
  CHECK_THROWS_AS(ban::EnsembleFiller({{f, std::nan("")}}), ban::ArgumentError);
  CHECK_THROWS_AS(ban::EnsembleFiller({{f, 0.01, -1.0}}), ban::ArgumentError);
  ban::EnsembleMember quadratic(f, 0.01, 0.02);
  quadratic.prior_metres_per_second_squared = 0.05;
  CHECK(quadratic.prior(2.0) == Approx(0.01 + 0.04 + 0.2));  // a + b s + c s²
  quadratic.prior_metres_per_second_squared = -0.05;
  CHECK_THROWS_AS(ban::EnsembleFiller({quadratic}), ban::ArgumentError);
  ban::EnsembleOptions o;
  o.keep_within = 0.5;
  CHECK_THROWS_AS(ban::EnsembleFiller({{f}}, o), ban::ArgumentError);
  const ban::EnsembleFiller ok({{f}});
  ban::Motion empty = ban::Motion::make(chain(2), 10, 30.0, false);
  CHECK_THROWS_AS(ok.fill(empty), ban::DataError);
}

TEST_CASE("a member that breaks on a gap without probes is left out when the others agree without it") {
  const ban::Motion truth = sines(3, 300);
  ban::Motion damaged = truth;
  for (std::size_t f = 140; f < 170; ++f) hide(damaged, f, 1);
  // 4 cm off on the real gap: smooth, inside the clip's box, so the plausibility check cannot see it.
  auto breaking = std::make_shared<OffsetFiller>(
      truth, "breaking", [](std::size_t f) { return std::optional<double>(f >= 140 && f < 170 ? 4.0 : 0.0); });
  auto above = std::make_shared<TruthFiller>(truth, 0.3, "above");
  auto below = std::make_shared<TruthFiller>(truth, -0.3, "below");
  const std::vector<ban::EnsembleMember> members{{breaking, 0.01}, {above, 0.01}, {below, 0.01}};  // 1 cm priors
  ban::EnsembleOptions o;
  o.consensus_factor = 3.0;  // as the marker ensembles use it (off by default)
  o.probes_per_gap = 0;      // the priors decide: a third each
  o.borrow_probes = false;
  std::vector<ban::EnsembleGap> report;
  const ban::Motion out = ban::EnsembleFiller(members, o).fill(damaged, &report);
  require_contract(damaged, out);
  REQUIRE(report.size() == 1);
  CHECK(report[0].source == "prior");
  CHECK(report[0].dissenting == std::vector<bool>{true, false, false});  // 4 cm from the median: > 3 x 1 cm
  CHECK(max_missing_error(truth, damaged, out) <= 0.3 + 1e-9);
  // Off, a third of the 4 cm goes through.
  o.consensus_factor = 0.0;
  report.clear();
  CHECK(max_missing_error(truth, damaged, ban::EnsembleFiller(members, o).fill(damaged, &report)) == Approx(4.0 / 3.0));
  CHECK(report[0].dissenting == std::vector<bool>{false, false, false});
  // With one other member there is no majority to dissent from.
  o.consensus_factor = 3.0;
  report.clear();
  (void)ban::EnsembleFiller({members[0], members[1]}, o).fill(damaged, &report);
  CHECK(report[0].dissenting == std::vector<bool>{false, false});
  // A gap whose own probes trusted the member is not second-guessed: they are the better evidence.
  o = ban::EnsembleOptions();
  o.consensus_factor = 3.0;
  o.prior_seconds = 0.0;
  report.clear();
  const ban::Motion probed = ban::EnsembleFiller(members, o).fill(damaged, &report);
  CHECK(report[0].source == "probes");
  CHECK(report[0].weights[0] == Approx(1.0));
  CHECK(report[0].dissenting == std::vector<bool>{false, false, false});
  CHECK(max_missing_error(truth, damaged, probed) == Approx(4.0));
}

TEST_CASE("pick_best gives each gap the fill of its best member alone, not a mean") {
  const OneGap c;
  const auto& [truth, damaged, better, worse] = c;
  // Errors 0.2 and 0.3: both within keep_within of the best, so the mean takes both ...
  ban::EnsembleOptions o;
  o.prior_seconds = 0.0;
  std::vector<ban::EnsembleGap> report;
  const ban::Motion mean = ban::EnsembleFiller({{worse}, {better}}, o).fill(damaged, &report);
  REQUIRE(report.size() == 1);
  CHECK(report[0].weights[0] > 0.2);
  CHECK(max_missing_error(truth, damaged, mean) > 0.2 + 1e-6);
  // ... and pick_best takes the better one only: its fill exactly.
  o.pick_best = true;
  report.clear();
  const ban::Motion picked = ban::EnsembleFiller({{worse}, {better}}, o).fill(damaged, &report);
  require_contract(damaged, picked);
  REQUIRE(report.size() == 1);
  CHECK(report[0].weights[0] == 0.0);
  CHECK(report[0].weights[1] == 1.0);
  CHECK(max_missing_error(truth, damaged, picked) == Approx(0.2));
}

TEST_CASE("own_probe_power sharpens the weights of a gap whose own joint was probed: 1 / e^p") {
  const OneGap c;
  const auto& [truth, damaged, better, worse] = c;
  ban::EnsembleOptions o;
  o.prior_seconds = 0.0;
  o.floor_metres = 0.0;
  // Probe errors 0.3 and 0.2 (a constant offset: the probe RMSE is the offset): the worse
  // member's weight is 1 / (1 + 1.5^p).
  for (double power : {2.0, 6.0}) {
    o.own_probe_power = power;
    std::vector<ban::EnsembleGap> report;
    const ban::Motion out = ban::EnsembleFiller({{worse}, {better}}, o).fill(damaged, &report);
    require_contract(damaged, out);
    REQUIRE(report.size() == 1);
    REQUIRE(report[0].source == "probes");
    CHECK(report[0].weights[0] == Approx(1.0 / (1.0 + std::pow(1.5, power))));
    CHECK(max_missing_error(truth, damaged, out) == Approx(0.2 + 0.1 * report[0].weights[0]));
  }
  for (double bad : {0.0, -1.0, std::nan("")}) {
    o.own_probe_power = bad;
    CHECK_THROWS_AS(ban::EnsembleFiller({{better}}, o), ban::ArgumentError);
  }
}

TEST_CASE("a member's fill is left out of the gap frames where it jumps or leaves the clip's box") {
  const ban::Motion truth = sines(3, 300);
  ban::Motion damaged = truth;
  for (std::size_t f = 140; f < 170; ++f) hide(damaged, f, 1);
  // Exact on the probes (elsewhere in the clip), but the real gap gets a 500 cm spike.
  auto exploding = std::make_shared<OffsetFiller>(
      truth, "exploding", [](std::size_t f) { return std::optional<double>(f == 155 ? 500.0 : 0.0); });
  auto steady = std::make_shared<TruthFiller>(truth, 0.5, "steady");
  ban::EnsembleOptions o;
  o.prior_seconds = 0.0;
  std::vector<ban::EnsembleGap> report;
  const ban::Motion out = ban::EnsembleFiller({{exploding}, {steady}}, o).fill(damaged, &report);
  REQUIRE(report.size() == 1);
  CHECK(report[0].probe_rmse[0] == Approx(0.0).margin(1e-12));            // the probes could not tell
  CHECK(report[0].implausible_frames == std::vector<std::size_t>{3, 0});  // frames 154-156
  CHECK(report[0].weights[0] > 0.85);  // elsewhere in the gap (27 of its 30 frames) it was trusted
  CHECK(out.at(155, 1, 0) == Approx(truth.at(155, 1, 0) + 0.5));
  CHECK(out.at(150, 1, 0) == Approx(truth.at(150, 1, 0)).margin(0.01));
  CHECK(max_missing_error(truth, damaged, out) < 1.0);
  // With the check off, the spike goes through.
  o.plausible_speed = 0.0;
  o.plausible_margin = 0.0;
  report.clear();
  const ban::Motion raw = ban::EnsembleFiller({{exploding}, {steady}}, o).fill(damaged, &report);
  CHECK(report[0].implausible_frames == std::vector<std::size_t>{0, 0});
  CHECK(max_missing_error(truth, damaged, raw) > 100.0);
}

TEST_CASE("a static joint's gaps are interpolated, whatever the members say") {
  // Joint 1 is pinned (a root at the origin, a marker on the floor): 0.4 mm of noise about a
  // fixed point. Every member fills it 3 cm off; interpolation between the gap's edges is within
  // the noise.
  ban::Motion truth = sines(4, 200);
  for (std::size_t f = 0; f < truth.frames(); ++f)
    for (int a = 0; a < 3; ++a) truth.at(f, 1, a) = 5.0 + 0.04 * std::sin(1.3 * static_cast<double>(f) + a);
  ban::Motion damaged = truth;
  for (std::size_t f = 60; f < 90; ++f) hide(damaged, f, 1);
  for (std::size_t f = 185; f < 200; ++f) hide(damaged, f, 1);  // touches the clip's end: held
  auto off = std::make_shared<TruthFiller>(truth, 3.0, "off");
  ban::EnsembleOptions o;
  std::vector<ban::EnsembleGap> report;
  const ban::Motion out = ban::EnsembleFiller({{off}}, o).fill(damaged, &report);
  require_contract(damaged, out);
  REQUIRE(report.size() == 2);
  CHECK(report[0].source == "static");
  CHECK(report[0].weights == std::vector<double>{0.0});
  CHECK(report[0].static_rms == Approx(0.04 * std::sqrt(1.5)).epsilon(0.1));  // 3 axes of RMS 0.04 / sqrt 2
  CHECK(max_missing_error(truth, damaged, out) < 0.09);
  for (int a = 0; a < 3; ++a) {
    const double t = 16.0 / 31.0;  // frame 75 between the edges 59 and 90
    CHECK(out.at(75, 1, a) == Approx((1 - t) * truth.at(59, 1, a) + t * truth.at(90, 1, a)));
    CHECK(out.at(199, 1, a) == truth.at(184, 1, a));
  }
  // Moving by more than static_metres (here 0.1 mm): the members' fill, 3 cm off.
  o.static_metres = 0.0001;
  const ban::Motion moving = ban::EnsembleFiller({{off}}, o).fill(damaged, &report);
  CHECK(max_missing_error(truth, damaged, moving) == Approx(3.0));
  // Observed for under a second (frames 160-184): not known to be static.
  o.static_metres = 0.001;
  ban::Motion sparse = damaged;
  for (std::size_t f = 0; f < 160; ++f) hide(sparse, f, 1);
  CHECK(ban::EnsembleFiller({{off}}, o).fill(sparse, &report).at(100, 1, 0) == Approx(truth.at(100, 1, 0) + 3.0));
  // Observed for two seconds but only at the start (frames 0-59 of 200): not known to be static.
  ban::Motion early = damaged;
  for (std::size_t f = 60; f < 200; ++f) hide(early, f, 1);
  CHECK(ban::EnsembleFiller({{off}}, o).fill(early, &report).at(100, 1, 0) == Approx(truth.at(100, 1, 0) + 3.0));
}

namespace {

// A body of `moving` joints travelling 2 cm a frame along x (plus `pinned` joints held at the
// origin), joint 1 missing in frames 140-199, and two members: "drifting", exact on the probes,
// lets joint 1 drift off the body in the real gap (2 cm a frame on each axis): inside the clip's
// box and slower than its fastest step, but soon farther from the other joints' centroid than
// joint 1 ever is; "steady" is 0.5 cm off everywhere.
struct Runner {
  ban::Motion truth, damaged;
  std::vector<ban::EnsembleMember> members;
};
Runner runner(std::size_t moving, std::size_t pinned) {
  Runner r{sines(moving + pinned, 300), {}, {}};
  for (std::size_t f = 0; f < r.truth.frames(); ++f)
    for (std::size_t j = 0; j < r.truth.joints(); ++j)
      for (int a = 0; a < 3; ++a) {
        if (j >= moving)
          r.truth.at(f, j, a) = 0.0;
        else if (a == 0)
          r.truth.at(f, j, a) += 2.0 * static_cast<double>(f);
      }
  r.damaged = r.truth;
  for (std::size_t f = 140; f < 200; ++f) hide(r.damaged, f, 1);
  r.members.emplace_back(std::make_shared<OffsetFiller>(r.truth, "drifting", [](std::size_t f) {
    return std::optional<double>(f >= 140 && f < 200 ? -2.0 * static_cast<double>(f - 139) : 0.0);
  }));
  r.members.emplace_back(std::make_shared<TruthFiller>(r.truth, 0.5, "steady"));
  return r;
}

}  // namespace

TEST_CASE("a member's fill is left out where it leaves the body: farther from the others than the joint reaches") {
  const Runner r = runner(5, 0);
  ban::EnsembleOptions o;
  o.prior_seconds = 0.0;
  std::vector<ban::EnsembleGap> report;
  const ban::Motion out = ban::EnsembleFiller(r.members, o).fill(r.damaged, &report);
  REQUIRE(report.size() == 1);
  CHECK(report[0].probe_rmse[0] == Approx(0.0).margin(1e-12));
  CHECK(report[0].implausible_frames[0] > 40);
  CHECK(report[0].implausible_frames[1] == 0);
  CHECK(out.at(190, 1, 0) == Approx(r.truth.at(190, 1, 0) + 0.5));
  CHECK(max_missing_error(r.truth, r.damaged, out) < 30.0);  // the first frames of the drift are within reach
  // With the check off, the drift goes through: 120 cm.
  o.reach_margin = 0.0;
  const ban::Motion through = ban::EnsembleFiller(r.members, o).fill(r.damaged, &report);
  CHECK(max_missing_error(r.truth, r.damaged, through) > 100.0);
}

TEST_CASE("a static joint is not part of the body the reach check measures") {
  // As above, with joint 5 pinned at the origin (a Bandai Namco root) while the body travels 6 m:
  // its distance from the others' centroid is no reach of the body, or the check would allow
  // metres.
  const Runner r = runner(5, 1);
  ban::EnsembleOptions o;
  o.prior_seconds = 0.0;
  std::vector<ban::EnsembleGap> report;
  const ban::Motion out = ban::EnsembleFiller(r.members, o).fill(r.damaged, &report);
  REQUIRE(report.size() == 1);
  CHECK(report[0].implausible_frames[0] > 40);
  CHECK(max_missing_error(r.truth, r.damaged, out) < 30.0);
  // Not known to be static (static_metres off): the pinned joint counts, and the drift goes through.
  o.static_metres = 0.0;
  const ban::Motion through = ban::EnsembleFiller(r.members, o).fill(r.damaged, &report);
  CHECK(max_missing_error(r.truth, r.damaged, through) > 100.0);
}
