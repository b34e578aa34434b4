#include <catch2/catch.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "ban/error.hpp"
#include "ban/train/checkpoint_file.hpp"
#include "ban/util/atomic_file.hpp"
#include "support/test_data.hpp"

namespace {
ban::CheckpointSections sample() {
  ban::CheckpointSections s;
  s.set("meta", R"({"kind":"test"})");
  std::string blob;
  for (int i = 0; i < 1000; ++i) blob.push_back(static_cast<char>(i * 37));
  s.set("weights", blob);
  return s;
}
}  // namespace

TEST_CASE("checkpoint container round-trips sections") {
  const std::string bytes = ban::serialize_checkpoint(sample());
  auto back = ban::parse_checkpoint(bytes, "mem");
  REQUIRE(back.all() == sample().all());
  REQUIRE(back.at("meta") == R"({"kind":"test"})");
  REQUIRE_THROWS_AS(back.at("optimizer", "mem"), ban::CheckpointError);
}

TEST_CASE("every truncation and every single-byte flip is refused") {
  const std::string bytes = ban::serialize_checkpoint(sample());
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    REQUIRE_THROWS_AS(ban::parse_checkpoint(std::string_view(bytes).substr(0, n), "cut"), ban::CheckpointError);
  }
  for (std::size_t i = 0; i < bytes.size(); ++i) {
    std::string bad = bytes;
    bad[i] = static_cast<char>(bad[i] ^ 0x10);
    REQUIRE_THROWS_AS(ban::parse_checkpoint(bad, "flip"), ban::CheckpointError);
  }
  REQUIRE_THROWS_AS(ban::parse_checkpoint(bytes + "x", "tail"), ban::CheckpointError);
  REQUIRE_THROWS_WITH(ban::parse_checkpoint("PK\x03\x04 a zip file, not ours", "foreign.pt"),
                      Catch::Contains("foreign.pt") && Catch::Contains("not a libban model file"));
}

TEST_CASE("checkpoint files are written atomically and read back") {
  const std::string dir = ban::test::scratch_dir("checkpoint_file");
  const std::string path = dir + "/m.pt";
  ban::write_checkpoint_file(path, sample());
  ban::write_checkpoint_file(path, sample());  // overwrite in place
  REQUIRE(ban::read_checkpoint_file(path).all() == sample().all());
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    (void)e;
    ++files;
  }
  REQUIRE(files == 1);  // no temp file left behind
  REQUIRE_THROWS_AS(ban::read_checkpoint_file(dir + "/absent.pt"), ban::IoError);
  REQUIRE_THROWS_AS(ban::write_file_atomic(dir + "/no/such/dir/x", "x"), ban::IoError);
}

TEST_CASE("an atomic write removes temp files of killed writers, and only those") {
  namespace fs = std::filesystem;
  const std::string dir = ban::test::scratch_dir("atomic_stale");
  fs::remove_all(dir);
  fs::create_directories(dir);
  const pid_t child = ::fork();  // a pid that surely belongs to no running process afterwards
  if (child == 0) ::_exit(0);
  REQUIRE(child > 0);
  ::waitpid(child, nullptr, 0);
  const std::string dead = std::to_string(child), live = std::to_string(::getppid());
  for (const std::string& name : {"x.tmp-" + dead, "x.tmp-" + live, std::string("x.tmp-abc"), "y.tmp-" + dead})
    std::ofstream(dir + "/" + name) << "partial";
  ban::write_file_atomic(dir + "/x", "whole");
  REQUIRE(ban::read_file(dir + "/x") == "whole");
  REQUIRE_FALSE(fs::exists(dir + "/x.tmp-" + dead));  // its writer is gone
  REQUIRE(fs::exists(dir + "/x.tmp-" + live));        // a running process may still be writing
  REQUIRE(fs::exists(dir + "/x.tmp-abc"));            // not a temp file of ours
  REQUIRE(fs::exists(dir + "/y.tmp-" + dead));        // another file's
  fs::remove_all(dir);
}

TEST_CASE("one section read by itself: the payload, and a precise error for every cut header") {
  const std::string dir = ban::test::scratch_dir("checkpoint_section");
  ban::CheckpointSections s;
  s.set("weights", std::string(5000, 'w'));
  s.set("meta", R"({"kind":"test"})");
  s.set("optimizer", "opt");
  const std::string path = dir + "/m.pt";
  ban::write_checkpoint_file(path, s);
  CHECK(ban::read_checkpoint_section(path, "meta") == R"({"kind":"test"})");
  CHECK(ban::read_checkpoint_section(path, "weights") == std::string(5000, 'w'));
  CHECK_THROWS_WITH(ban::read_checkpoint_section(path, "none"), Catch::Contains("no 'none' section"));
  CHECK_THROWS_AS(ban::read_checkpoint_section(dir + "/absent.pt", "meta"), ban::IoError);
  const std::string bytes = ban::serialize_checkpoint(s);
  auto write = [&](const std::string& b) {
    std::ofstream(path, std::ios::binary) << b;
    return path;
  };
  // Every cut up to the end of the meta payload is refused, naming the file; no cut reads past it.
  const std::size_t meta_end = bytes.find(R"({"kind":"test"})") + std::string(R"({"kind":"test"})").size();
  for (std::size_t n = 0; n + 8 <= meta_end; ++n) {
    try {
      (void)ban::read_checkpoint_section(write(bytes.substr(0, n)), "meta");
      FAIL("no error at " << n << " bytes");
    } catch (const ban::CheckpointError& e) {
      CHECK(e.file() == path);
    }
  }
  std::string bad = bytes;
  bad[0] = 'X';
  CHECK_THROWS_WITH(ban::read_checkpoint_section(write(bad), "meta"), Catch::Contains("bad magic"));
  bad = bytes;
  bad[8] = 9;  // format version 9
  CHECK_THROWS_WITH(ban::read_checkpoint_section(write(bad), "meta"), Catch::Contains("version 9"));
  // A flipped weights byte: the section reader does not see it (no checksum); loading does.
  bad = bytes;
  bad[40] = static_cast<char>(bad[40] ^ 1);
  CHECK(ban::read_checkpoint_section(write(bad), "meta") == R"({"kind":"test"})");
  CHECK_THROWS_WITH(ban::read_checkpoint_file(path), Catch::Contains("checksum"));
}
