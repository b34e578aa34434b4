#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "ban/error.hpp"
#include "ban/io/csv.hpp"
#include "support/io_expect.hpp"
#include "support/test_data.hpp"

namespace fs = std::filesystem;
using ban::test::malformed;
using ban::test::require_error;

namespace {

ban::Motion parse(const std::string& text, const ban::Skeleton* skeleton = nullptr) {
  std::istringstream in(text);
  return ban::io::parse_csv(in, "mem.csv", skeleton);
}

auto parser(const std::string& text, const ban::Skeleton* skeleton = nullptr) {
  return [text, skeleton] { parse(text, skeleton); };
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST_CASE("CSV: header in any joint order, names with underscores, missing cells") {
  const ban::Motion m = parse(
      "# a comment\n# fps=120\n# units=cm\n"
      "frame,left_toe_x,left_toe_y,left_toe_z,b_z,b_x,b_y\n"
      "5,1,2,3,6,4,5\n"
      "6,,,,NaN,nan,-nan\n"
      "# comments may come anywhere\n"
      "7,1.5, 2.5 ,3.5,,,\n");
  REQUIRE(m.skeleton.names() == std::vector<std::string>{"left_toe", "b"});
  CHECK(m.skeleton.parents() == std::vector<int>{-1, -1});
  REQUIRE(m.frames() == 3);
  CHECK(m.fps == 120.0);
  CHECK(m.unit == ban::Unit::Centimetre);
  CHECK(m.at(0, 1, 0) == 4.0);
  CHECK(m.at(0, 1, 1) == 5.0);
  CHECK(m.at(0, 1, 2) == 6.0);
  CHECK(m.is_observed(0, 0));
  CHECK_FALSE(m.is_observed(1, 0));
  CHECK_FALSE(m.is_observed(1, 1));
  CHECK(std::isnan(m.at(1, 0, 0)));
  CHECK(m.is_observed(2, 0));
  CHECK(m.at(2, 0, 1) == 2.5);
  CHECK_FALSE(m.is_observed(2, 1));
  CHECK(m.observed_count() == 3);
}

TEST_CASE("CSV: fps stays 0 and units File when the comments are absent") {
  const ban::Motion m = parse("frame,a_x,a_y,a_z\n0,1,2,3\n");
  CHECK(m.fps == 0.0);
  CHECK(m.unit == ban::Unit::File);
  CHECK(m.file_unit_metres == 0.0);
}

TEST_CASE("CSV: a skeleton fixes the joint order; its joints absent from the file are missing") {
  const ban::Skeleton sk({"root", "a", "b"}, {-1, 0, 1});
  const ban::Motion m = parse("frame,b_x,b_y,b_z,root_x,root_y,root_z\n0,1,2,3,4,5,6\n", &sk);
  REQUIRE(m.skeleton == sk);
  CHECK(m.at(0, 0, 0) == 4.0);
  CHECK(m.at(0, 2, 2) == 3.0);
  CHECK_FALSE(m.is_observed(0, 1));
  CHECK(m.is_observed(0, 2));
  std::string msg = require_error<ban::SkeletonError>(
      [&sk] { ban::io::read_csv(malformed("csv_unknown_joint.csv"), &sk); }, malformed("csv_unknown_joint.csv"), 2);
  CHECK_THAT(msg, Catch::Contains("'a'") || Catch::Contains("'elbow'"));
}

TEST_CASE("CSV: write then read gives every value back bit for bit, missing stays missing") {
  const ban::Skeleton sk({"root", "l_hip", "x_y_z"}, {-1, 0, 1});
  ban::Motion m = ban::Motion::make(sk, 50, 119.88, true);
  m.unit = ban::Unit::File;
  m.file_unit_metres = 0.0254 / 0.45;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1e3, 1e3);
  for (double& v : m.positions) v = u(rng);
  m.at(3, 1, 0) = 0.1;  // classic non-representable decimal
  m.at(4, 1, 0) = 1e-300;
  m.at(5, 1, 0) = -0.0;
  m.at(6, 1, 0) = 5e-324;  // denormal
  for (std::size_t f = 10; f < 20; ++f) {
    m.observed[f * 3 + 2] = 0;
    for (int a = 0; a < 3; ++a) m.at(f, 2, a) = std::nan("");
  }
  std::ostringstream out;
  ban::io::write_csv(m, out);
  const std::string text = out.str();
  CHECK_THAT(text, Catch::StartsWith("# fps=119.88\n# units=file\n# file_unit_metres="));
  CHECK_THAT(text, Catch::Contains("\nframe,root_x,root_y,root_z,l_hip_x,l_hip_y,l_hip_z,x_y_z_x,x_y_z_y,x_y_z_z\n"));
  CHECK_THAT(text, Catch::Contains(",,,\n"));  // a missing joint is three empty cells, never 0
  const ban::Motion back = parse(text, nullptr);
  REQUIRE(back.skeleton.names() == sk.names());
  REQUIRE(back.frames() == m.frames());
  CHECK(back.fps == m.fps);
  CHECK(back.unit == m.unit);
  CHECK(back.file_unit_metres == m.file_unit_metres);
  CHECK(back.observed == m.observed);
  std::size_t differing = 0;
  for (std::size_t i = 0; i < m.positions.size(); ++i) {
    if (!m.observed[i / 3]) {
      CHECK(std::isnan(back.positions[i]));
    } else if (!same_bits(back.positions[i], m.positions[i])) {
      ++differing;
    }
  }
  CHECK(differing == 0);
}

TEST_CASE("CSV: write_csv(path) replaces the file atomically and leaves nothing on failure") {
  const std::string dir = ban::test::scratch_dir("io_csv_write");
  const std::string path = dir + "/clip.csv";
  ban::Motion m = ban::Motion::make(ban::Skeleton({"a"}, {-1}), 2, 30.0, true);
  m.unit = ban::Unit::Metre;
  for (std::size_t i = 0; i < m.positions.size(); ++i) m.positions[i] = static_cast<double>(i) / 3.0;
  ban::io::write_csv(m, path);
  const ban::Motion back = ban::io::read_csv(path);
  CHECK(back.positions == m.positions);
  CHECK(back.unit == ban::Unit::Metre);
  CHECK(back.fps == 30.0);

  // An observed NaN cannot be written: DataError, the old file is untouched, no temp file stays.
  ban::Motion bad = m;
  bad.at(1, 0, 2) = std::nan("");
  CHECK_THROWS_AS(ban::io::write_csv(bad, path), ban::DataError);
  CHECK(ban::io::read_csv(path).positions == m.positions);
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    (void)e;
    ++files;
  }
  CHECK(files == 1);
  // Nor into a folder that does not exist.
  CHECK_THROWS_AS(ban::io::write_csv(m, dir + "/no/such/dir/x.csv"), ban::IoError);
  CHECK_FALSE(fs::exists(dir + "/no"));
}

TEST_CASE("CSV: malformed files are errors naming file and line") {
  auto csv = [](const std::string& name) { return [name] { ban::io::read_csv(malformed(name)); }; };
  std::string msg;
  msg = require_error<ban::ParseError>(csv("csv_ragged.csv"), malformed("csv_ragged.csv"), 5);
  CHECK_THAT(msg, Catch::Contains("6 cells") && Catch::Contains("7"));
  msg = require_error<ban::ParseError>(csv("csv_partial_joint.csv"), malformed("csv_partial_joint.csv"), 4);
  CHECK_THAT(msg, Catch::Contains("'b'") && Catch::Contains("only 1 of its 3"));
  msg = require_error<ban::ParseError>(csv("csv_not_a_number.csv"), malformed("csv_not_a_number.csv"), 3);
  CHECK_THAT(msg, Catch::Contains("'two'"));
  msg = require_error<ban::ParseError>(csv("csv_inf.csv"), malformed("csv_inf.csv"), 3);
  CHECK_THAT(msg, Catch::Contains("infinite"));
  msg = require_error<ban::ParseError>(csv("csv_duplicate_column.csv"), malformed("csv_duplicate_column.csv"), 1);
  CHECK_THAT(msg, Catch::Contains("duplicate column 'a_y'"));
  msg = require_error<ban::ParseError>(csv("csv_frame_gap.csv"), malformed("csv_frame_gap.csv"), 4);
  CHECK_THAT(msg, Catch::Contains("consecutive"));
  require_error<ban::ParseError>(csv("empty.csv"), malformed("empty.csv"), 1);
  require_error<ban::IoError>(csv("does_not_exist.csv"), malformed("does_not_exist.csv"), 0);
  const std::string folder = ban::test::source_dir() + "/tests/data/malformed";
  require_error<ban::IoError>([&folder] { ban::io::read_csv(folder); }, folder, 0);
}

TEST_CASE("CSV: in-memory edge cases") {
  // First column must be 'frame'; columns must be <joint>_x|y|z; every joint needs all three.
  require_error<ban::ParseError>(parser("time,a_x,a_y,a_z\n0,1,2,3\n"), "mem.csv", 1);
  require_error<ban::ParseError>(parser("frame,a_x,a_y,a_w\n0,1,2,3\n"), "mem.csv", 1);
  require_error<ban::ParseError>(parser("frame,ax,ay,az\n0,1,2,3\n"), "mem.csv", 1);
  require_error<ban::ParseError>(parser("frame,a_x,a_y\n0,1,2\n"), "mem.csv", 1);
  require_error<ban::ParseError>(parser("frame\n0\n"), "mem.csv", 1);
  // Header only / comments only.
  require_error<ban::ParseError>(parser("# fps=30\nframe,a_x,a_y,a_z\n"), "mem.csv", 2);
  require_error<ban::ParseError>(parser("# fps=30\n"), "mem.csv", 1);
  // Frame numbers: integers, consecutive from whatever the first is.
  CHECK(parse("frame,a_x,a_y,a_z\n1,1,2,3\n2,1,2,3\n").frames() == 2);
  // The first frame number is kept (Motion::first_frame) and written back: files numbered
  // from 0 (as write_csv wrote them before first_frame existed) read and write as before.
  for (const char* first : {"0", "5", "-3"}) {
    const std::string n0 = first, n1 = std::to_string(std::stol(first) + 1);
    const ban::Motion f = parse("frame,a_x,a_y,a_z\n" + n0 + ",1,2,3\n" + n1 + ",1,2,3\n");
    CHECK(f.first_frame == std::stol(first));
    std::ostringstream out;
    ban::io::write_csv(f, out);
    CHECK_THAT(out.str(), Catch::EndsWith("\n" + n0 + ",1,2,3\n" + n1 + ",1,2,3\n"));
  }
  CHECK(ban::Motion::make(ban::Skeleton({"a"}, {-1}), 1, 30.0).first_frame == 0);
  // No frame follows the largest number; a first_frame whose numbers would overflow is not written.
  require_error<ban::ParseError>(parser("frame,a_x,a_y,a_z\n9223372036854775807,1,2,3\n-9223372036854775808,1,2,3\n"),
                                 "mem.csv", 3);
  {
    ban::Motion big = ban::Motion::make(ban::Skeleton({"a"}, {-1}), 2, 30.0);
    std::fill(big.positions.begin(), big.positions.end(), 1.0);
    big.first_frame = 9223372036854775807;
    std::ostringstream out;
    CHECK_THROWS_AS(ban::io::write_csv(big, out), ban::DataError);
  }
  require_error<ban::ParseError>(parser("frame,a_x,a_y,a_z\n0,1,2,3\n0,1,2,3\n"), "mem.csv", 3);
  require_error<ban::ParseError>(parser("frame,a_x,a_y,a_z\n0.5,1,2,3\n"), "mem.csv", 2);
  // Bad comments that the reader understands.
  require_error<ban::ParseError>(parser("# fps=fast\nframe,a_x,a_y,a_z\n0,1,2,3\n"), "mem.csv", 1);
  require_error<ban::ParseError>(parser("# units=furlong\nframe,a_x,a_y,a_z\n0,1,2,3\n"), "mem.csv", 1);
  require_error<ban::ParseError>(parser("# fps=30\n# fps=60\nframe,a_x,a_y,a_z\n0,1,2,3\n"), "mem.csv", 2);
  // -inf, overflow and trailing junk are errors, not missing values.
  require_error<ban::ParseError>(parser("frame,a_x,a_y,a_z\n0,1,-inf,3\n"), "mem.csv", 2);
  require_error<ban::ParseError>(parser("frame,a_x,a_y,a_z\n0,1,1e999,3\n"), "mem.csv", 2);
  require_error<ban::ParseError>(parser("frame,a_x,a_y,a_z\n0,1,2 3,3\n"), "mem.csv", 2);
  // CRLF.
  const ban::Motion m = parse("# fps=60\r\nframe,a_x,a_y,a_z\r\n0,1,2,3\r\n");
  CHECK(m.fps == 60.0);
  CHECK(m.at(0, 0, 2) == 3.0);
  // Too many joints.
  std::string wide = "frame";
  for (int j = 0; j < 1025; ++j)
    wide += ",j" + std::to_string(j) + "_x,j" + std::to_string(j) + "_y,j" + std::to_string(j) + "_z";
  try {
    parse(wide + "\n");
    FAIL("no LimitError");
  } catch (const ban::LimitError& e) {
    CHECK(e.line() == 1);
  }
}

TEST_CASE("CSV: lines that cross the reader's 64 KiB chunks") {
  // The reader reads its input through a 64 KiB buffer (StreamLines::kChunkBytes). A row whose
  // "\r\n" straddles the end of the first chunk, at each offset around it, must read as one line.
  constexpr std::size_t kChunk = std::size_t{1} << 16;
  const std::string head = "# fps=30\r\nframe,a_x,a_y,a_z\r\n";
  for (std::size_t cr_at = kChunk - 3; cr_at <= kChunk + 1; ++cr_at) {
    for (const char* ending : {"\r\n", "\r", "\n"}) {
      std::string text = "\xEF\xBB\xBF" + head;
      const std::string row0 = "0,1.5,-2,3e-3";
      // A comment line pads the text so that row 0's line end falls at `cr_at`.
      const std::size_t pad = cr_at - text.size() - row0.size() - std::strlen(ending);
      text += "#" + std::string(pad - 1, 'x') + ending + row0;
      REQUIRE(text.size() == cr_at);
      text += ending;
      for (int f = 1; f < 40000; ++f) text += std::to_string(f) + ",1.5,-2," + std::to_string(f) + ending;
      text += "40000,,,";  // the last line has no ending
      const ban::Motion m = parse(text);
      INFO("line end at " << cr_at << ", ending of " << std::strlen(ending) << " bytes");
      REQUIRE(m.frames() == 40001);
      CHECK(m.fps == 30.0);
      CHECK(m.at(0, 0, 2) == 3e-3);
      CHECK(m.at(39999, 0, 2) == 39999.0);
      CHECK(!m.is_observed(40000, 0));
      // Line numbers count the straddling ending once.
      require_error<ban::ParseError>(parser(text + ending + "oops,1,2,3"), "mem.csv", 40005);
    }
  }
  // A line past the 1 MiB limit names its line, also when it starts in one chunk and ends in the next.
  std::string text = "frame,a_x,a_y,a_z\n0,1,2,3\n#" + std::string(std::size_t{1} << 20, 'x') + "\n1,1,2,3\n";
  require_error<ban::LimitError>(parser(text), "mem.csv", 3);
  // The same through a file.
  const fs::path path = fs::temp_directory_path() / "ban-test-chunks.csv";
  {
    std::ofstream out(path, std::ios::binary);
    out << "frame,a_x,a_y,a_z\n";
    for (int f = 0; f < 100000; ++f) out << f << ",0.25," << f << ",-1\r\n";
  }
  const ban::Motion m = ban::io::read_csv(path.string());
  fs::remove(path);
  REQUIRE(m.frames() == 100000);
  CHECK(m.at(99999, 0, 1) == 99999.0);
}
