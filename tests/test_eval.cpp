#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>

#include "ban/error.hpp"
#include "ban/eval.hpp"
#include "support/test_data.hpp"

namespace {
ban::EvalOptions quick(const std::string& out = {}) {
  ban::EvalOptions o;
  o.data_dir = ban::test::cmu_dir();
  o.max_clips = 3;
  o.repeats = 1;
  o.protocols = {"long-gap:0.5", "long-gap:1", "random:0.4"};
  o.out_dir = out;
  return o;
}
}  // namespace

TEST_CASE("every method sees identical masks and the numbers are reproducible with the seed") {
  std::vector<std::shared_ptr<ban::GapFiller>> methods{ban::make_filler("linear"), ban::make_filler("spline"),
                                                       ban::make_filler("lrmc"), ban::make_filler("pca")};
  const ban::EvalResult a = ban::evaluate(quick(), methods);
  const ban::EvalResult b = ban::evaluate(quick(), methods);
  REQUIRE(a.methods == std::vector<std::string>{"linear", "spline", "lrmc", "pca"});
  REQUIRE(a.cells.size() == b.cells.size());
  REQUIRE(!a.cells.empty());
  for (std::size_t i = 0; i < a.cells.size(); ++i) {
    REQUIRE(a.cells[i].scores.rmse == b.cells[i].scores.rmse);
    REQUIRE(a.cells[i].scores.rmse > 0);
  }
  // Identical damage: every method scores the same number of entries in a cell.
  for (const auto& p : a.protocols) {
    const auto* lin = a.find("linear", p, "all");
    REQUIRE(lin != nullptr);
    for (const auto& m : a.methods) REQUIRE(a.find(m, p, "all")->scores.entries == lin->scores.entries);
  }
  ban::EvalOptions other = quick();
  other.seed = 2;
  const ban::EvalResult c = ban::evaluate(other, {methods[0]});
  REQUIRE(c.find("linear", "random:0.4", "all")->scores.rmse != a.find("linear", "random:0.4", "all")->scores.rmse);
}

TEST_CASE("eval writes tables, CSV, JSON and plots") {
  const std::string dir = ban::test::scratch_dir("eval");
  const ban::EvalResult r = ban::evaluate(quick(dir), {ban::make_filler("linear"), ban::make_filler("spline")});
  for (const char* f : {"results.md", "results.csv", "results.json", "rmse_vs_time.svg", "rmse_vs_ratio.svg"}) {
    INFO(f);
    REQUIRE(std::filesystem::exists(std::filesystem::path(dir) / f));
  }
  REQUIRE(ban::table1_markdown(r).find("| all | spline |") != std::string::npos);
  CHECK_THAT(ban::tables_markdown(r), Catch::Contains("## Table 1") && Catch::Contains("## Table 2") &&
                                          Catch::Contains("## Fig. 4") && !Catch::Contains("## Extremity gaps"));
  REQUIRE_THROWS_AS(ban::make_filler("magic"), ban::ArgumentError);
}

TEST_CASE("eval's extremity and long-random protocols get their own tables; --turn turns the clips") {
  const std::string dir = ban::test::scratch_dir("eval_hard");
  ban::EvalOptions o = quick(dir);
  o.protocols = {"extremity:0.5", "long-random:0.2", "limb:0.5"};
  o.strips = false;
  const auto linear = ban::make_filler("linear");
  const ban::EvalResult r = ban::evaluate(o, {linear});
  REQUIRE(r.find("linear", "extremity:0.5", "all"));
  REQUIRE(r.find("linear", "long-random:0.2", "all"));
  REQUIRE(r.find("linear", "limb:0.5", "all"));
  // A whole limb missing has more entries than one joint over the same time.
  CHECK(r.find("linear", "limb:0.5", "all")->scores.entries > r.find("linear", "extremity:0.5", "all")->scores.entries);
  CHECK_THAT(ban::extremity_markdown(r), Catch::Contains("| 500 ms |"));
  CHECK_THAT(ban::long_random_markdown(r), Catch::Contains("| 20 % |"));
  CHECK_THAT(ban::limb_markdown(r), Catch::Contains("| 500 ms |"));
  // Only the tables of the protocols run: no empty Table 1, Table 2 or Fig. 4.
  const std::string md = ban::tables_markdown(r);
  CHECK_THAT(md, Catch::Contains("## Extremity gaps") && Catch::Contains("## Long random gaps") &&
                     Catch::Contains("## Limb segments"));
  CHECK_THAT(md, !Catch::Contains("## Table 1") && !Catch::Contains("## Table 2") && !Catch::Contains("## Fig. 4"));
  // Linear interpolation does not care how the body is turned: the same masks give the same
  // RMSE upside down (the clips really are turned: the bone errors are the same, positions not).
  o.turn_degrees = 180;
  const ban::EvalResult t = ban::evaluate(o, {linear});
  for (const char* p : {"extremity:0.5", "long-random:0.2", "limb:0.5"}) {
    CHECK(t.find("linear", p, "all")->scores.rmse == Approx(r.find("linear", p, "all")->scores.rmse).epsilon(1e-9));
  }
  // What --turn does to a clip: 180 degrees about x sends (x, y, z) to (x, -y, -z); NaN stays NaN.
  ban::Motion m = ban::Motion::make(ban::Skeleton({"a"}, {-1}), 2, 30.0);
  m.positions = {1, 2, 3, std::nan(""), 5, 6};
  const ban::Motion turned = ban::turn_about_x(m, 180);
  CHECK(turned.positions[0] == 1);
  CHECK(turned.positions[1] == Approx(-2));
  CHECK(turned.positions[2] == Approx(-3));
  CHECK(std::isnan(turned.positions[3]));
  CHECK(ban::turn_about_x(m, 90).positions[2] == Approx(2));  // y -> z
}

TEST_CASE("ban eval's protocol groups expand in order; other entries are kept as they are") {
  using V = std::vector<std::string>;
  CHECK(ban::expand_protocol_groups({"long-gap"}) == V{"long-gap:0.5", "long-gap:1", "long-gap:1.5", "long-gap:2"});
  CHECK(ban::expand_protocol_groups({"random:0.2", "extremity:1"}) == V{"random:0.2", "extremity:1"});
  const V hard = ban::expand_protocol_groups({"hard"});
  REQUIRE(hard.size() == 11);
  CHECK(hard.front() == "extremity:0.5");
  CHECK(hard[7] == "long-random:0.4");
  CHECK(hard.back() == "limb:2");
  CHECK(ban::expand_protocol_groups({"limb"}) == V{"limb:0.5", "limb:1", "limb:2"});
  CHECK(ban::expand_protocol_groups({"random", "long-gap:3"}).size() == 5);
  CHECK(ban::expand_protocol_groups({}).empty());
}
