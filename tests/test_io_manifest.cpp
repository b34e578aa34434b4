#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "ban/error.hpp"
#include "ban/io/asf_amc.hpp"
#include "ban/io/csv.hpp"
#include "ban/io/manifest.hpp"
#include "support/io_expect.hpp"
#include "support/test_data.hpp"

namespace fs = std::filesystem;
using ban::test::require_error;

namespace {

std::string malformed(const std::string& name) { return ban::test::source_dir() + "/tests/data/malformed/" + name; }
std::string io_data(const std::string& name) { return ban::test::source_dir() + "/tests/data/io/" + name; }

double bone_length(const ban::Motion& m, std::size_t frame, std::size_t joint) {
  const std::size_t p = static_cast<std::size_t>(m.skeleton.parent(joint));
  double s = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double d = m.at(frame, joint, a) - m.at(frame, p, a);
    s += d * d;
  }
  return std::sqrt(s);
}

}  // namespace

TEST_CASE("manifest: the CMU manifest lists 117 clips with valid columns") {
  const ban::io::Manifest man = ban::io::read_manifest(ban::test::cmu_dir());
  REQUIRE(man.entries.size() == 117);
  CHECK(std::count_if(man.entries.begin(), man.entries.end(), [](const auto& e) { return e.format == "amc"; }) == 111);
  const auto& first = man.entries.front();
  CHECK(first.path == "running/09_01.amc");
  CHECK(first.clip == "09_01");
  CHECK(first.activity == "running");
  CHECK(first.frames == 148);
  CHECK(first.fps == 120.0);
  CHECK(first.joints == 31);
  CHECK(first.split == "train");
  CHECK(first.subject == "09");
  CHECK(first.skeleton == "asf/09.asf");
}

// Reads all ~105 MB of clips.
TEST_CASE("manifest: every clip loads with 31 joints, the listed frame count and constant bone lengths") {
  const ban::io::Manifest man = ban::io::read_manifest(ban::test::cmu_dir());
  std::size_t total_frames = 0;
  for (const auto& e : man.entries) {
    INFO(e.path);
    const ban::Motion m = ban::io::read_entry(man, e);  // as training reads it: no End Sites
    REQUIRE(static_cast<long>(m.frames()) == e.frames);
    REQUIRE(static_cast<int>(m.joints()) == e.joints);
    REQUIRE(m.joints() == 31);
    CHECK(m.fps == e.fps);
    CHECK(m.observed_count() == m.frames() * m.joints());
    total_frames += m.frames();
    double worst = 0.0;
    for (std::size_t j = 1; j < m.joints(); ++j) {
      if (m.skeleton.parent(j) < 0) continue;
      const double l0 = bone_length(m, 0, j);
      for (std::size_t f = 1; f < m.frames(); ++f) {
        const double rel = std::fabs(bone_length(m, f, j) - l0) / std::max(l0, 1e-300);
        if (l0 == 0.0 && bone_length(m, f, j) == 0.0) continue;
        worst = std::max(worst, rel);
      }
    }
    CHECK(worst < 1e-5);
    if (e.format == "amc") {
      // AMC gets the ASF's unit; conversions go through it.
      CHECK(m.file_unit_metres == Approx(0.0254 / 0.45));
    }
  }
  CHECK(total_frames > 100000);
}

TEST_CASE("read_motion: finds <subject>.asf in ../asf, converts units, dispatches on extension") {
  const std::string cmu = ban::test::cmu_dir();
  const std::string clip = cmu + "/running/09_01.amc";
  ban::io::LoadOptions opt;
  const ban::Motion file_units = ban::io::read_motion(clip, opt);
  CHECK(file_units.fps == 120.0);
  opt.unit = ban::Unit::Metre;
  opt.fps = 60.0;
  const ban::Motion metres = ban::io::read_motion(clip, opt);
  CHECK(metres.unit == ban::Unit::Metre);
  CHECK(metres.fps == 60.0);
  CHECK(metres.at(10, 5, 1) == Approx(file_units.at(10, 5, 1) * 0.0254 / 0.45));
  // An explicit ASF.
  ban::io::LoadOptions explicit_asf;
  explicit_asf.asf = cmu + "/asf/09.asf";
  CHECK(ban::io::read_motion(clip, explicit_asf).positions == file_units.positions);

  // <subject>.asf next to the file: tests/data/io/tiny.amc has no '_' so its subject is "tiny".
  const ban::Motion tiny = ban::io::read_motion(io_data("tiny.amc"));
  CHECK(tiny.joints() == 5);

  // A CSV written by write_csv comes back through read_motion; BVH has no known unit.
  const std::string dir = ban::test::scratch_dir("io_read_motion");
  ban::io::write_csv(tiny, dir + "/tiny.csv");
  const ban::Motion csv = ban::io::read_motion(dir + "/tiny.csv");
  CHECK(csv.positions == tiny.positions);
  CHECK(csv.file_unit_metres == tiny.file_unit_metres);
  ban::io::LoadOptions cm;
  cm.unit = ban::Unit::Centimetre;
  CHECK(ban::io::read_motion(dir + "/tiny.csv", cm).at(1, 3, 1) == Approx(5.0 * 2.54 / 0.5));
  CHECK_THROWS_AS(ban::io::read_motion(cmu + "/bvh_samples/02_01.bvh", cm), ban::ArgumentError);
  ban::io::LoadOptions ends;
  ends.include_end_sites = true;
  CHECK(ban::io::read_motion(cmu + "/bvh_samples/02_01.bvh", ends).joints() > 31);

  // Errors: unknown extension, no ASF to be found.
  CHECK_THROWS_AS(ban::io::read_motion(dir + "/clip.txt"), ban::ArgumentError);
  std::ofstream(dir + "/77_01.amc") << "1\n";
  require_error<ban::IoError>([&] { ban::io::read_motion(dir + "/77_01.amc"); }, dir + "/77_01.amc", 0);
}

TEST_CASE("manifests: manifest.tsv and manifest-extra.tsv read as one, by file or by folder") {
  const std::string cmu = ban::test::cmu_dir();
  const ban::io::Manifest both = ban::io::read_manifests(cmu, {"manifest.tsv", "manifest-extra.tsv"});
  REQUIRE(both.entries.size() == 117 + 190);
  CHECK(both.root == cmu);
  CHECK(both.entries.front().path == "running/09_01.amc");
  CHECK(both.entries.front().manifest == cmu + "/manifest.tsv");
  CHECK(both.entries.front().line == 2);
  CHECK(both.entries[117].path == "extra/06/06_01.amc");
  CHECK(both.entries[117].manifest == cmu + "/manifest-extra.tsv");
  // A folder: its manifest.tsv first, then the other manifest*.tsv by name.
  CHECK(ban::io::manifest_files(cmu, {"."}) ==
        std::vector<std::string>{cmu + "/./manifest.tsv", cmu + "/./manifest-extra.tsv"});
  const ban::io::Manifest folder = ban::io::read_manifests(cmu, {"."});
  REQUIRE(folder.entries.size() == both.entries.size());
  for (std::size_t i = 0; i < both.entries.size(); ++i) CHECK(folder.entries[i].path == both.entries[i].path);
  // No list: manifest.tsv alone, as read_manifest.
  CHECK(ban::io::read_manifests(cmu, {}).entries.size() == 117);
  // A manifest listed twice would train (or score) its clips twice: an error at the repeat.
  const std::string msg = require_error<ban::ParseError>(
      [&] {
        ban::io::read_manifests(cmu, {"manifest.tsv", "manifest.tsv"});
      },
      cmu + "/manifest.tsv", 2);
  CHECK_THAT(msg, Catch::Contains("'running/09_01.amc' is listed twice"));
  CHECK_THROWS_AS(ban::io::read_manifests(cmu, {"manifest-nope.tsv"}), ban::IoError);
  CHECK_THROWS_AS(ban::io::read_manifests(cmu, {"asf"}), ban::ArgumentError);  // a folder without manifests
}

TEST_CASE("manifests: entries of a manifest in another folder get absolute paths") {
  const std::string dir = ban::test::scratch_dir("io_manifests_other");
  fs::create_directories(dir + "/other");
  fs::copy_file(io_data("tiny.amc"), dir + "/other/tiny.amc");
  fs::copy_file(io_data("tiny.asf"), dir + "/other/tiny.asf");
  std::ofstream(dir + "/other/more.tsv")
      << "path\tclip\tactivity\tframes\tfps\tjoints\tsplit\tformat\tsubject\tskeleton\n"
      << "tiny.amc\ttiny\ttest\t2\t120\t5\tval\tamc\ttiny\ttiny.asf\n";
  const std::string cmu = ban::test::cmu_dir();
  const ban::io::Manifest m = ban::io::read_manifests(cmu, {"manifest.tsv", dir + "/other/more.tsv"});
  REQUIRE(m.entries.size() == 118);
  const ban::io::ManifestEntry& e = m.entries.back();
  CHECK(fs::path(e.path).is_absolute());
  CHECK(fs::equivalent(fs::path(m.root) / e.path, dir + "/other/tiny.amc"));
  ban::io::LoadOptions load;
  load.asf = (fs::path(m.root) / e.skeleton).string();
  CHECK(ban::io::read_motion((fs::path(m.root) / e.path).string(), load).frames() == 2);
}

TEST_CASE("manifest: malformed manifests are ParseErrors naming file and line") {
  std::string msg =
      require_error<ban::ParseError>([] { ban::io::read_manifest(malformed("manifest_missing_column")); },
                                     (fs::path(malformed("manifest_missing_column")) / "manifest.tsv").string(), 1);
  CHECK_THAT(msg, Catch::Contains("'skeleton'"));
  msg = require_error<ban::ParseError>([] { ban::io::read_manifest(malformed("manifest_ragged")); },
                                       (fs::path(malformed("manifest_ragged")) / "manifest.tsv").string(), 3);
  CHECK_THAT(msg, Catch::Contains("9 fields"));
  CHECK_THROWS_AS(ban::io::read_manifest(malformed("no_such_folder")), ban::IoError);

  const std::string dir = ban::test::scratch_dir("io_manifest_bad");
  const std::string header = "path\tclip\tactivity\tframes\tfps\tjoints\tsplit\tformat\tsubject\tskeleton\n";
  auto write = [&](const std::string& row) { std::ofstream(dir + "/manifest.tsv") << header << row; };
  const std::string path = dir + "/manifest.tsv";
  write("a.amc\ta\tx\tmany\t120\t31\ttrain\tamc\t01\tasf/01.asf\n");
  require_error<ban::ParseError>([&] { ban::io::read_manifest(dir); }, path, 2);
  write("a.amc\ta\tx\t10\t120\t31\ttest\tamc\t01\tasf/01.asf\n");
  require_error<ban::ParseError>([&] { ban::io::read_manifest(dir); }, path, 2);
  write("a.amc\ta\tx\t10\t120\t31\ttrain\tfbx\t01\tasf/01.asf\n");
  require_error<ban::ParseError>([&] { ban::io::read_manifest(dir); }, path, 2);
  write("a.amc\ta\tx\t10\t0\t31\ttrain\tamc\t01\tasf/01.asf\n");
  require_error<ban::ParseError>([&] { ban::io::read_manifest(dir); }, path, 2);
  std::ofstream(dir + "/manifest.tsv").close();
  require_error<ban::ParseError>([&] { ban::io::read_manifest(dir); }, path, 1);
}

TEST_CASE("manifest: an optional 'unit' column labels BVH files, and main_format picks the layout") {
  const std::string dir = ban::test::scratch_dir("io_manifest_unit");
  const std::string bvh = ban::test::data_dir() + "/bandai_namco/dataset-1_bow_active_001.bvh";
  const std::string header = "path\tclip\tactivity\tframes\tfps\tjoints\tsplit\tformat\tsubject\tskeleton\tunit\n";
  std::ofstream(dir + "/manifest.tsv") << header << bvh << "\tbow\tbow\t128\t30\t22\ttrain\tbvh\tactive\t\tcm\n"
                                       << bvh << "\tbow2\tbow\t128\t30\t22\tval\tbvh\tactive\t\t\n";
  const ban::io::Manifest man = ban::io::read_manifest(dir);
  REQUIRE(man.entries.size() == 2);
  CHECK(man.entries[0].unit == ban::Unit::Centimetre);
  CHECK(man.entries[1].unit == ban::Unit::File);  // empty: unknown
  CHECK(ban::io::main_format(man) == "bvh");
  const ban::Motion cm = ban::io::read_entry(man, man.entries[0]);
  CHECK(cm.unit == ban::Unit::Centimetre);
  CHECK(cm.joints() == 22);
  // Labelled cm, so it converts; the unlabelled entry cannot.
  const ban::Motion m = ban::io::read_entry(man, man.entries[0], ban::Unit::Metre);
  CHECK(m.at(0, 1, 1) == Approx(cm.at(0, 1, 1) / 100.0));
  CHECK_THROWS_AS(ban::io::read_entry(man, man.entries[1], ban::Unit::Metre), ban::ArgumentError);

  std::ofstream(dir + "/manifest.tsv") << header << bvh << "\tbow\tbow\t128\t30\t22\ttrain\tbvh\tactive\t\tfurlong\n";
  const std::string msg =
      require_error<ban::ParseError>([&] { ban::io::read_manifest(dir); }, dir + "/manifest.tsv", 2);
  CHECK_THAT(msg, Catch::Contains("furlong"));
  // The CMU manifest lists BVH conversions of some takes: AMC is its main format.
  CHECK(ban::io::main_format(ban::io::read_manifest(ban::test::cmu_dir())) == "amc");
}

TEST_CASE("default_data_dir: BAN_DATA_DIR, else ../shared/data") {
  const char* old = std::getenv("BAN_DATA_DIR");
  const std::string saved = old ? old : "";
  ::setenv("BAN_DATA_DIR", "/some/where", 1);
  CHECK(ban::io::default_data_dir() == "/some/where");
  ::unsetenv("BAN_DATA_DIR");
  CHECK(ban::io::default_data_dir() == "../shared/data");
  if (old) ::setenv("BAN_DATA_DIR", saved.c_str(), 1);
}
