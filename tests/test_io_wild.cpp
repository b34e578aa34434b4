// Real files from the wild (issue 17): every CMU take of cmu/manifest-extra.tsv, AMC frames
// numbered from anywhere, CR-only and mixed line ends, BVH files whose rows disagree with their
// `Frames:` line, and Latin-1 bytes in comments and names. The variants are made at test time
// from the real files' bytes in a scratch folder: no copy of the data is kept in the project.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "ban/error.hpp"
#include "ban/io/asf_amc.hpp"
#include "ban/io/bvh.hpp"
#include "ban/io/csv.hpp"
#include "ban/io/manifest.hpp"
#include "support/io_expect.hpp"
#include "support/test_data.hpp"

namespace fs = std::filesystem;
using ban::test::io_data;
using ban::test::put;
using ban::test::require_error;
using ban::test::slurp;

namespace {

// The lines of `text` without their ends (LF, CRLF or CR).
std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find_first_of("\r\n", pos);
    if (end == std::string::npos) end = text.size();
    lines.push_back(text.substr(pos, end - pos));
    pos = end + 1;
    if (end < text.size() && text[end] == '\r' && pos < text.size() && text[pos] == '\n') ++pos;
  }
  return lines;
}

// The lines joined with "\n", "\r\n" or "\r", or with all three in turn ("mixed").
std::string join(const std::vector<std::string>& lines, const std::string& ends) {
  static const char* const kMixed[] = {"\n", "\r\n", "\r"};
  std::string out;
  for (std::size_t i = 0; i < lines.size(); ++i) out += lines[i] + (ends == "mixed" ? kMixed[i % 3] : ends);
  return out;
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) {
    s.replace(at, from.size(), to);
  }
  return s;
}

// 0-based index of the first line equal to `line` (after trimming blanks).
std::size_t index_of(const std::vector<std::string>& lines, const std::string& line) {
  for (std::size_t i = 0; i < lines.size(); ++i) {
    std::string t = lines[i];
    while (!t.empty() && (t.back() == ' ' || t.back() == '\t')) t.pop_back();
    if (t == line) return i;
  }
  FAIL("no line " << line);
  return 0;
}

void require_same(const ban::Motion& a, const ban::Motion& b) {
  REQUIRE(a.skeleton.names() == b.skeleton.names());
  CHECK(a.skeleton.parents() == b.skeleton.parents());
  CHECK(a.positions == b.positions);
  CHECK(a.observed == b.observed);
  CHECK(a.fps == b.fps);
  CHECK(a.first_frame == b.first_frame);
}

std::string cmu(const std::string& rel) { return ban::test::cmu_dir() + "/" + rel; }

// CMU take 35_01 (an extra take numbered 135..358) and its skeleton.
const char* const kTake = "extra/35/35_01.amc";
const char* const kTakeAsf = "extra/asf/35.asf";

// Warnings of one BVH read, collected.
struct Warnings {
  std::vector<ban::Error> seen;
  ban::io::BvhOptions options() {
    ban::io::BvhOptions o;
    o.warning = [this](const ban::Error& e) { seen.push_back(e); };
    return o;
  }
};

}  // namespace

// ~140 MB of AMC: each take is read once, the way `ban info FILE --asf ASF` reads it.
TEST_CASE("Wild: every take of manifest-extra.tsv loads with its skeleton and listed frame count") {
  const ban::io::Manifest man = ban::io::read_manifest_file(cmu("manifest-extra.tsv"));
  REQUIRE(man.entries.size() == 190);
  std::size_t renumbered = 0;
  for (const ban::io::ManifestEntry& e : man.entries) {
    INFO(e.manifest << ":" << e.line << ": " << e.path);
    REQUIRE(e.format == "amc");
    ban::io::LoadOptions load;
    load.asf = (fs::path(man.root) / e.skeleton).string();
    load.fps = e.fps;
    const ban::Motion m = ban::io::read_motion((fs::path(man.root) / e.path).string(), load);
    CHECK(static_cast<long>(m.frames()) == e.frames);
    CHECK(static_cast<int>(m.joints()) == e.joints);
    CHECK(m.joints() == 31);
    CHECK(m.observed_count() == m.frames() * m.joints());
    if (m.first_frame != 1) ++renumbered;
  }
  CHECK(renumbered == 16);  // numbered from 10, 16, 20, 30, 50, 80, 120, 135, 150 or 160
}

TEST_CASE("Wild: `ban info` reads a take numbered from 135") {
  const std::string out = ban::test::scratch_dir("io_wild_info") + "/info.txt";
  const std::string cmd = std::string("'") + BAN_CLI_PATH + "' info '" + cmu(kTake) + "' --asf '" + cmu(kTakeAsf) +
                          "' > '" + out + "' 2>&1";
  INFO(cmd);
  REQUIRE(std::system(cmd.c_str()) == 0);
  CHECK_THAT(slurp(out), Catch::Contains("frames:    224") && Catch::Contains("joints:    31"));
}

TEST_CASE("Wild: an AMC numbered from 135 keeps first_frame and writes it as the CSV frame column") {
  const ban::io::Asf asf = ban::io::read_asf(cmu(kTakeAsf));
  const ban::Motion m = ban::io::read_amc(cmu(kTake), asf);
  REQUIRE(m.frames() == 224);
  CHECK(m.first_frame == 135);
  const ban::Motion cm = ban::convert_units(m, ban::Unit::Centimetre);
  CHECK(cm.first_frame == 135);
  CHECK(ban::resample(m, 30.0).first_frame == 135);

  std::ostringstream out;
  ban::io::write_csv(m, out);
  const std::vector<std::string> lines = lines_of(out.str());
  REQUIRE(lines.size() == 4 + 1 + 224);  // # fps, # units, # file_unit_metres, # up, header, rows
  CHECK(lines[5].rfind("135,", 0) == 0);
  CHECK(lines.back().rfind("358,", 0) == 0);

  const std::string path = put(ban::test::scratch_dir("io_wild_csv"), "35_01.csv", out.str());
  const ban::Motion back = ban::io::read_csv(path);
  CHECK(back.first_frame == 135);
  CHECK(back.positions == m.positions);
  std::ostringstream again;
  ban::io::write_csv(back, again);
  CHECK(again.str() == out.str());
  // read_motion (what `ban recover` reads) keeps it too.
  CHECK(ban::io::read_motion(path).first_frame == 135);
}

TEST_CASE("Wild: a gap or a repeat in a real take's frame numbers is an error at that line") {
  const std::string dir = ban::test::scratch_dir("io_wild_numbering");
  const ban::io::Asf asf = ban::io::read_asf(cmu(kTakeAsf));
  std::vector<std::string> lines = lines_of(slurp(cmu(kTake)));
  const std::size_t at = index_of(lines, "137");
  SECTION("gap") {
    lines[at] = "138";
    const std::string path = put(dir, "gap.amc", join(lines, "\n"));
    const std::string msg = require_error<ban::ParseError>([&] { ban::io::read_amc(path, asf); }, path, at + 1);
    CHECK_THAT(msg, Catch::Contains("frame number 138 where 137 was expected"));
  }
  SECTION("repeat") {
    lines[at] = "136";
    const std::string path = put(dir, "repeat.amc", join(lines, "\n"));
    const std::string msg = require_error<ban::ParseError>([&] { ban::io::read_amc(path, asf); }, path, at + 1);
    CHECK_THAT(msg, Catch::Contains("frame number 136 where 137 was expected"));
  }
}

TEST_CASE("Wild: CR-only, CRLF and mixed line ends read like LF") {
  const std::string dir = ban::test::scratch_dir("io_wild_line_ends");
  SECTION("BVH, LF and CRLF originals") {
    for (const char* name : {"bvh_samples/02_01.bvh", "bvh_samples/131_01.bvh"}) {
      INFO(name);
      const ban::Motion original = ban::io::read_bvh(cmu(name));
      const std::vector<std::string> lines = lines_of(slurp(cmu(name)));
      for (const char* ends : {"\r", "\r\n", "mixed"}) {
        const std::string path = put(dir, "ends.bvh", join(lines, ends));
        require_same(ban::io::read_bvh(path), original);
      }
    }
  }
  SECTION("ASF and AMC") {
    const ban::io::Asf asf = ban::io::read_asf(cmu(kTakeAsf));
    const ban::Motion original = ban::io::read_amc(cmu(kTake), asf);
    const std::vector<std::string> asf_lines = lines_of(slurp(cmu(kTakeAsf)));
    const std::vector<std::string> amc_lines = lines_of(slurp(cmu(kTake)));
    for (const char* ends : {"\r", "mixed"}) {
      INFO("ends " << (std::string(ends) == "\r" ? "CR" : ends));
      const ban::io::Asf a = ban::io::read_asf(put(dir, "ends.asf", join(asf_lines, ends)));
      CHECK(a.skeleton == asf.skeleton);
      require_same(ban::io::read_amc(put(dir, "ends.amc", join(amc_lines, ends)), a), original);
    }
  }
  SECTION("CSV") {
    std::ostringstream out;
    ban::io::write_csv(ban::io::read_bvh(io_data("tiny.bvh")), out);
    const ban::Motion original = ban::io::read_csv(put(dir, "lf.csv", out.str()));
    for (const char* ends : {"\r", "mixed"}) {
      require_same(ban::io::read_csv(put(dir, "ends.csv", join(lines_of(out.str()), ends))), original);
    }
  }
  SECTION("the former malformed CR-only files read like their LF originals") {
    const ban::io::Asf tiny = ban::io::read_asf(io_data("tiny.asf"));
    CHECK(ban::io::read_asf(io_data("cr_endings.asf")).skeleton == tiny.skeleton);
    require_same(ban::io::read_amc(io_data("cr_endings.amc"), tiny), ban::io::read_amc(io_data("tiny.amc"), tiny));
    const ban::Motion bvh = ban::io::read_bvh(io_data("cr_endings.bvh"));
    CHECK(bvh.skeleton.names() == std::vector<std::string>{"base", "arm"});
    CHECK(bvh.frames() == 1);
    const ban::Motion csv = ban::io::read_csv(io_data("cr_endings.csv"));
    CHECK(csv.frames() == 2);
    CHECK(csv.first_frame == 0);
  }
}

TEST_CASE("Wild: BVH rows beyond `Frames:` are ignored with one warning, or an error when strict") {
  const std::string dir = ban::test::scratch_dir("io_wild_extra_rows");
  const std::string real = cmu("bvh_samples/02_01.bvh");
  const ban::Motion original = ban::io::read_bvh(real);
  REQUIRE(original.frames() == 343);
  const std::vector<std::string> lines = lines_of(slurp(real));
  const std::size_t frames_line = index_of(lines, "Frames: 343");  // then Frame Time:, then the rows

  auto check = [&](const std::string& name, const std::string& text, std::size_t extra_line, std::size_t frames) {
    INFO(name);
    const std::string path = put(dir, name, text);
    Warnings w;
    const ban::Motion m = ban::io::read_bvh(path, w.options());
    CHECK(m.frames() == frames);
    REQUIRE(w.seen.size() == 1);
    CHECK(w.seen[0].kind() == ban::ErrorKind::Parse);
    CHECK(w.seen[0].file() == path);
    CHECK(w.seen[0].line() == extra_line);
    CHECK_THAT(w.seen[0].message(), Catch::Contains("more frame lines than 'Frames: " + std::to_string(frames) + "'"));
    ban::io::BvhOptions strict;
    strict.strict_frame_count = true;
    const std::string msg = require_error<ban::ParseError>([&] { ban::io::read_bvh(path, strict); }, path, extra_line);
    CHECK_THAT(msg, Catch::Contains("'Frames: " + std::to_string(frames) + "'"));
    return m;
  };
  SECTION("one row too many (an exporter's off-by-one)") {
    std::vector<std::string> more = lines;
    more.push_back(lines.back());
    const ban::Motion m = check("one_more.bvh", join(more, "\n"), lines.size() + 1, 343);
    require_same(m, original);
  }
  SECTION("a Frames: line that says less than the rows hold") {
    std::vector<std::string> fewer = lines;
    fewer[frames_line] = "Frames: 100";
    // Row k (1-based) is on line frames_line + 2 + k.
    const ban::Motion m = check("says_100.bvh", join(fewer, "\r\n"), frames_line + 2 + 101, 100);
    CHECK(std::equal(m.positions.begin(), m.positions.end(), original.positions.begin()));
  }
  SECTION("junk rows after the declared frames") {
    std::vector<std::string> junk = lines;
    junk.push_back("");
    junk.push_back("junk \xE9t\xE9 1 2 3");
    junk.push_back("more junk");
    const ban::Motion m = check("junk.bvh", join(junk, "\n"), lines.size() + 2, 343);
    require_same(m, original);
  }
  SECTION("without a warning callback the warning goes to stderr and the read succeeds") {
    std::vector<std::string> more = lines;
    more.push_back(lines.back());
    CHECK(ban::io::read_bvh(put(dir, "stderr.bvh", join(more, "\n"))).frames() == 343);
  }
}

TEST_CASE("Wild: BVH rows short of `Frames:` are an error naming the last line") {
  const std::string dir = ban::test::scratch_dir("io_wild_fewer_rows");
  std::vector<std::string> lines = lines_of(slurp(cmu("bvh_samples/02_01.bvh")));
  lines.resize(lines.size() - 2);
  const std::string path = put(dir, "short.bvh", join(lines, "\n"));
  for (bool strict : {false, true}) {
    ban::io::BvhOptions o;
    o.strict_frame_count = strict;
    const std::string msg = require_error<ban::ParseError>([&] { ban::io::read_bvh(path, o); }, path, lines.size());
    CHECK_THAT(msg, Catch::Contains("341 frame lines") && Catch::Contains("'Frames: 343'"));
  }
}

TEST_CASE("Wild: Latin-1 bytes in comments and names read, names as UTF-8") {
  const std::string dir = ban::test::scratch_dir("io_wild_latin1");
  SECTION("BVH joint name") {
    const std::string real = cmu("bvh_samples/02_01.bvh");
    const std::string text = replace_all(slurp(real), "JOINT LeftUpLeg", "JOINT Cuisse\xE9");
    const ban::Motion m = ban::io::read_bvh(put(dir, "latin1.bvh", text));
    const ban::Motion original = ban::io::read_bvh(real);
    CHECK(m.skeleton.find("Cuisse\xC3\xA9").has_value());
    CHECK_FALSE(m.skeleton.find("LeftUpLeg").has_value());
    CHECK(m.positions == original.positions);
  }
  SECTION("ASF and AMC: comments, documentation and a bone name") {
    const std::string comment =
        "# r\xE9"
        "alis\xE9 \xE0 Pittsburgh, donn\xE9"
        "es brutes\n";
    std::string asf_text = comment + replace_all(slurp(cmu(kTakeAsf)), "lfemur", "f\xE9mur");
    asf_text =
        replace_all(asf_text, ":documentation\n", ":documentation\n   Sujet 35, cr\xE9\xE9 par le laboratoire\n");
    const std::string amc_text = comment + replace_all(slurp(cmu(kTake)), "lfemur", "f\xE9mur");
    const ban::io::Asf asf = ban::io::read_asf(put(dir, "latin1.asf", asf_text));
    const ban::Motion m = ban::io::read_amc(put(dir, "latin1.amc", amc_text), asf);
    const ban::io::Asf real_asf = ban::io::read_asf(cmu(kTakeAsf));
    const ban::Motion original = ban::io::read_amc(cmu(kTake), real_asf);
    CHECK(m.skeleton.index("f\xC3\xA9mur") == original.skeleton.index("lfemur"));
    CHECK(m.positions == original.positions);
    CHECK(m.first_frame == 135);
  }
  SECTION("CSV comment and header") {
    const std::string path = put(dir, "latin1.csv",
                                 "# donn\xE9"
                                 "es\n# fps=30\nframe,h\xE9_x,h\xE9_y,h\xE9_z\n0,1,2,3\n");
    const ban::Motion m = ban::io::read_csv(path);
    CHECK(m.skeleton.names() == std::vector<std::string>{"h\xC3\xA9"});
    std::ostringstream out;
    ban::io::write_csv(m, out);
    CHECK_THAT(out.str(), Catch::Contains("frame,h\xC3\xA9_x,"));
  }
  SECTION("the former malformed non-UTF-8 files") {
    CHECK(ban::io::read_bvh(io_data("latin1_name.bvh")).skeleton.find("\xC3\xA9paule").has_value());
    CHECK(ban::io::read_csv(io_data("latin1_name.csv")).skeleton.find("\xC3\xBE").has_value());
  }
}
