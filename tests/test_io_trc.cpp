// TRC reader and writer (issue 13): the synthetic files of tests/data/io (made by
// tests/data/make_marker_files.py: tabs, commas, CRLF, a Windows path, e-notation, blank and NaN
// cells, a non-integer rate), errors naming the line, the NaN-free option, and every real TRC
// file of $BAN_DATA_DIR/markers (they read with the marker count, frames and units that
// opencap51/FILES_SUMMARY.tsv lists, and round-trip bit for bit).
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "ban/error.hpp"
#include "ban/io/manifest.hpp"
#include "ban/io/trc.hpp"
#include "support/io_expect.hpp"
#include "support/test_data.hpp"

namespace fs = std::filesystem;
using ban::test::io_data;

namespace {

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE(in);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void require_same(const ban::Motion& a, const ban::Motion& b) {
  CHECK(a.skeleton == b.skeleton);
  CHECK(a.observed == b.observed);
  CHECK(same_bits(a.positions, b.positions));
  CHECK(a.fps == b.fps);
  CHECK(a.unit == b.unit);
  CHECK(a.first_frame == b.first_frame);
}

ban::Motion round_trip(const ban::Motion& m, const ban::io::TrcWriteOptions& options = {}) {
  std::ostringstream out;
  ban::io::write_trc(m, out, options, "rt.trc");
  return ban::io::parse_trc(out.str(), "rt.trc");
}

}  // namespace

TEST_CASE("TRC: tabs, commas, CRLF with a Windows path and e-notation read the same") {
  const ban::Motion tabs = ban::io::read_trc(io_data("markers_tabs.trc"));
  REQUIRE(tabs.joints() == 3);
  REQUIRE(tabs.frames() == 4);
  CHECK(tabs.skeleton.names() == std::vector<std::string>{"A", "B", "C"});
  CHECK(tabs.skeleton.bones().empty());
  CHECK(tabs.fps == 100.0);
  CHECK(tabs.unit == ban::Unit::Millimetre);
  CHECK(tabs.first_frame == 1);
  CHECK_FALSE(tabs.is_observed(1, 1));  // blank cells
  CHECK_FALSE(tabs.is_observed(2, 2));  // NaN, nan, NAN
  CHECK(tabs.observed_count() == 10);
  ban::test::require_at(tabs, 3, "B", 11.5, 19.25, 101.0);
  for (const char* name : {"markers_commas.trc", "markers_windows.trc"}) {
    INFO(name);
    const ban::Motion m = ban::io::read_motion(io_data(name));
    CHECK(m.skeleton == tabs.skeleton);
    CHECK(m.observed == tabs.observed);
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
      if (m.observed[i / 3]) CHECK(m.positions[i] == Approx(tabs.positions[i]).margin(1e-9));
    }
  }
  const ban::Motion odd = ban::io::read_trc(io_data("markers_rate_fraction.trc"));  // no X1 Y1 Z1 line
  CHECK(odd.fps == 29.97);
  CHECK(odd.unit == ban::Unit::Metre);
  CHECK(odd.frames() == 4);
}

TEST_CASE("TRC: write -> read is lossless; missing samples as blanks, NaN or refused") {
  const ban::Motion m = ban::io::read_trc(io_data("markers_tabs.trc"));
  require_same(round_trip(m), m);
  ban::io::TrcWriteOptions nan;
  nan.missing = ban::io::TrcMissing::NaN;
  require_same(round_trip(m, nan), m);
  ban::io::TrcWriteOptions commas;
  commas.separator = ',';
  require_same(round_trip(m, commas), m);
  std::ostringstream text;
  ban::io::write_trc(m, text, nan);
  CHECK(text.str().find("NaN") != std::string::npos);
  ban::io::TrcWriteOptions refuse;
  refuse.missing = ban::io::TrcMissing::Refuse;
  std::ostringstream sink;
  const std::string msg =
      ban::test::require_error<ban::DataError>([&] { ban::io::write_trc(m, sink, refuse); }, m.source, 0);
  CHECK(msg.find("marker 'B' is missing in frame 1") != std::string::npos);
  // Nothing written on error (write_motion to a path).
  const std::string dir = ban::test::scratch_dir("trc_write");
  ban::io::WriteOptions wo;
  wo.trc_missing = ban::io::TrcMissing::Refuse;
  CHECK_THROWS_AS(ban::io::write_motion(m, dir + "/out.trc", wo), ban::DataError);
  CHECK_FALSE(fs::exists(dir + "/out.trc"));
  // Odd values: e-notation and extremes read back bit for bit; first frames other than 1 kept.
  ban::Motion odd = m;
  odd.at(0, 0, 0) = 1.2345678901234567e-300;
  odd.at(0, 0, 1) = -9.87654321e+200;
  odd.first_frame = 250;
  odd.fps = 119.88;
  require_same(round_trip(odd), odd);
  ban::io::write_motion(odd, dir + "/odd.trc");
  require_same(ban::io::read_motion(dir + "/odd.trc"), odd);
}

TEST_CASE("TRC: errors name the file and the line") {
  const std::string dir = ban::test::scratch_dir("trc_errors");
  const std::string good = slurp(io_data("markers_tabs.trc"));
  auto put = [&](const std::string& name, const std::string& bytes) {
    const std::string path = dir + "/" + name;
    std::ofstream(path, std::ios::binary) << bytes;
    return path;
  };
  // A row loses its last cell: ragged, on its own line.
  std::string bytes = good;
  const std::size_t row3 = bytes.find("\n3\t");
  const std::size_t end3 = bytes.find('\n', row3 + 1);
  bytes.erase(bytes.rfind('\t', end3), end3 - bytes.rfind('\t', end3));
  std::string path = put("ragged.trc", bytes);
  std::string msg = ban::test::require_error<ban::ParseError>([&] { ban::io::read_trc(path); }, path, 9);
  CHECK(msg.find("row has 10 cells, expected 11") != std::string::npos);
  // A digit becomes a letter.
  bytes = good;
  bytes[bytes.find("\n4\t0.03\t") + 8] = 'x';  // the first cell of marker A
  path = put("letter.trc", bytes);
  msg = ban::test::require_error<ban::ParseError>([&] { ban::io::read_trc(path); }, path, 10);
  CHECK(msg.find("is not a number") != std::string::npos);
  // Empty file.
  path = put("empty.trc", "");
  ban::test::require_error<ban::ParseError>([&] { ban::io::read_trc(path); }, path, 1);
}

TEST_CASE("TRC: every real file in markers/ reads as FILES_SUMMARY.tsv says and round-trips") {
  const fs::path root = fs::path(ban::test::data_dir()) / "markers";
  REQUIRE(fs::exists(root));
  // opencap51/FILES_SUMMARY.tsv: relative_path n_points n_frames rate_hz units ...
  std::map<std::string, std::vector<std::string>> summary;
  {
    std::ifstream in(root / "opencap51" / "FILES_SUMMARY.tsv");
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::vector<std::string> cells;
      std::stringstream ss(line);
      std::string cell;
      while (std::getline(ss, cell, '\t')) cells.push_back(cell);
      if (cells.size() >= 5) summary[cells[0]] = cells;
    }
  }
  CHECK(summary.size() >= 60);
  std::size_t files = 0, checked = 0;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file() || e.path().extension() != ".trc") continue;
    const std::string path = e.path().string();
    INFO(path);
    const ban::Motion m = ban::io::read_motion(path);
    ++files;
    CHECK(m.joints() > 0);
    CHECK(m.frames() > 0);
    CHECK(m.fps > 0);
    const std::string rel = fs::relative(e.path(), root / "opencap51").generic_string();
    if (auto it = summary.find(rel); it != summary.end()) {
      CHECK(m.joints() == std::stoul(it->second[1]));
      CHECK(m.frames() == std::stoul(it->second[2]));
      CHECK(m.fps == Approx(std::stod(it->second[3])));
      CHECK(std::string(ban::to_string(m.unit)) == it->second[4]);
      ++checked;
    }
    require_same(round_trip(m), m);
  }
  CHECK(files >= 68);
  CHECK(checked == summary.size());
}
