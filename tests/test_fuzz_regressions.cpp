// Replays every input under tests/data/fuzz-regressions/<reader>/ (inputs that once crashed a
// reader or broke a fuzz-harness invariant, see fuzz/) through its reader. Each must either
// read, with the invariants the harness checks, or raise a ban::Error; never crash or throw
// anything else.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "ban/error.hpp"
#include "ban/io/asf_amc.hpp"
#include "ban/io/bvh.hpp"
#include "ban/io/c3d.hpp"
#include "ban/io/csv.hpp"
#include "ban/io/trc.hpp"
#include "ban/train/checkpoint_file.hpp"
#include "support/test_data.hpp"

namespace fs = std::filesystem;

namespace {

std::string regressions(const std::string& reader) {
  return ban::test::source_dir() + "/tests/data/fuzz-regressions/" + reader;
}

std::vector<std::string> inputs(const std::string& reader) {
  std::vector<std::string> out;
  if (!fs::is_directory(regressions(reader))) return out;
  for (const auto& e : fs::directory_iterator(regressions(reader)))
    if (e.is_regular_file()) out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void require_sane(const ban::Motion& m) {
  REQUIRE(m.frames() > 0);
  REQUIRE(m.positions.size() == m.frames() * m.joints() * 3);
  for (std::size_t i = 0; i < m.observed.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      const double v = m.positions[i * 3 + static_cast<std::size_t>(a)];
      CHECK((m.observed[i] ? std::isfinite(v) : std::isnan(v)));
    }
}

// Runs `read` on every regression input of `reader`; returns how many there were.
template <class Read>
std::size_t replay(const std::string& reader, Read read) {
  std::size_t n = 0;
  for (const std::string& path : inputs(reader)) {
    INFO("regression input " << path);
    ++n;
    try {
      read(path);
    } catch (const ban::Error& e) {
      CHECK(!e.file().empty());
    } catch (const std::exception& e) {
      FAIL("not a ban::Error: " << e.what());
    }
  }
  return n;
}

}  // namespace

TEST_CASE("Fuzz regressions: BVH") {
  const std::size_t n = replay("bvh", [](const std::string& path) {
    for (bool end_sites : {false, true}) {
      ban::io::BvhOptions o;
      o.include_end_sites = end_sites;
      const ban::Motion m = ban::io::read_bvh(path, o);
      require_sane(m);
      CHECK(std::isfinite(m.fps));
      CHECK(m.fps > 0);
    }
  });
  CHECK(n >= 2);  // denormal_frame_time.bvh, offset_overflow.bvh
}

TEST_CASE("Fuzz regressions: the known BVH cases fail with located ParseErrors") {
  for (const char* name : {"denormal_frame_time.bvh", "offset_overflow.bvh"}) {
    const std::string path = regressions("bvh") + "/" + name;
    INFO(path);
    try {
      ban::io::read_bvh(path);
      FAIL("read without error");
    } catch (const ban::ParseError& e) {
      CHECK(e.file() == path);
      CHECK(e.line() > 0);
    }
  }
}

TEST_CASE("Fuzz regressions: ASF and AMC") {
  replay("asf", [](const std::string& path) {
    const ban::io::Asf asf = ban::io::read_asf(path);
    CHECK(asf.skeleton.size() == asf.bones.size() + 1);
  });
  const ban::io::Asf tiny = ban::io::read_asf(ban::test::source_dir() + "/tests/data/io/tiny.asf");
  replay("amc", [&tiny](const std::string& path) { require_sane(ban::io::read_amc(path, tiny)); });
}

TEST_CASE("Fuzz regressions: CSV read, write, read again is bit-exact") {
  static const ban::Skeleton given({"root", "a", "b", "c_d"}, {-1, 0, 1, 0});
  replay("csv", [](const std::string& path) {
    for (const ban::Skeleton* sk : {static_cast<const ban::Skeleton*>(nullptr), &given}) {
      ban::Motion m;
      try {
        m = ban::io::read_csv(path, sk);
      } catch (const ban::Error&) {
        continue;
      }
      require_sane(m);
      std::ostringstream out;
      ban::io::write_csv(m, out);
      std::istringstream in(out.str());
      const ban::Motion back = ban::io::parse_csv(in, "roundtrip");
      CHECK(back.skeleton.names() == m.skeleton.names());
      CHECK(back.observed == m.observed);
      REQUIRE(back.positions.size() == m.positions.size());
      CHECK(std::memcmp(back.positions.data(), m.positions.data(), m.positions.size() * sizeof(double)) == 0);
    }
  });
}

TEST_CASE("Fuzz regressions: model-file container") {
  replay("checkpoint_file", [](const std::string& path) {
    const std::string bytes = bytes_of(path);
    const ban::CheckpointSections s = ban::parse_checkpoint(bytes, path);
    CHECK(ban::serialize_checkpoint(s) == bytes);
  });
}

// The C3D harness's invariants: an unmodified rewrite is the input byte for byte; a new file
// made from the clip reads back to the same points, mask and positions.
TEST_CASE("Fuzz regressions: C3D rewrite is identity, re-encode is bit-exact") {
  const std::size_t n = replay("c3d", [](const std::string& path) {
    const std::string bytes = bytes_of(path);
    const ban::io::c3d::File file = ban::io::c3d::File::parse(bytes, path);
    ban::Motion m = ban::io::c3d::to_motion(file);
    CHECK(ban::io::c3d::rewrite(file, m) == bytes);
    if (m.joints() == 0) return;
    m.source.clear();
    const ban::Motion back = ban::io::parse_c3d(ban::io::c3d::encode(m), "roundtrip.c3d");
    CHECK(back.skeleton.names() == m.skeleton.names());
    CHECK(back.observed == m.observed);
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
      if (m.observed[i / 3]) CHECK(std::memcmp(&back.positions[i], &m.positions[i], sizeof(double)) == 0);
    }
  });
  CHECK(n >= 2);  // analog_only_rewrite.c3d, denormal_scale.c3d
}

TEST_CASE("Fuzz regressions: TRC read, write, read again is bit-exact") {
  replay("trc", [](const std::string& path) {
    const ban::Motion m = ban::io::read_trc(path);
    require_sane(m);
    std::ostringstream out;
    ban::io::write_trc(m, out);
    const ban::Motion back = ban::io::parse_trc(out.str(), "roundtrip.trc");
    CHECK(back.skeleton.names() == m.skeleton.names());
    CHECK(back.observed == m.observed);
    REQUIRE(back.positions.size() == m.positions.size());
    for (std::size_t i = 0; i < m.positions.size(); ++i) {
      if (m.observed[i / 3]) CHECK(std::memcmp(&back.positions[i], &m.positions[i], sizeof(double)) == 0);
    }
  });
}
