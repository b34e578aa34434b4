// Test helper for the io readers: runs `fn`, requires that it throws exactly the ban::Error
// kind `E` about `file` at `line`, and returns the message for further checks.
#pragma once

#include <catch2/catch.hpp>
#include <fstream>
#include <iterator>
#include <string>

#include "ban/error.hpp"
#include "ban/motion.hpp"
#include "test_data.hpp"

namespace ban::test {

template <class E, class Fn>
std::string require_error(Fn&& fn, const std::string& file, std::size_t line) {
  try {
    fn();
  } catch (const E& e) {
    INFO("what(): " << e.what());
    CHECK(e.file() == file);
    CHECK(e.line() == line);
    return e.message();
  } catch (const ban::Error& e) {
    FAIL("wrong error kind " << ban::to_string(e.kind()) << ": " << e.what());
  }
  FAIL("no error thrown for " << file);
  return {};
}

// Files under tests/data/io and tests/data/malformed.
// A file's bytes (REQUIREs that it opens), and bytes written as dir/name (returns the path).
inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  REQUIRE(in);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

inline std::string put(const std::string& dir, const std::string& name, const std::string& bytes) {
  const std::string path = dir + "/" + name;
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

inline std::string io_data(const std::string& name) { return source_dir() + "/tests/data/io/" + name; }
inline std::string malformed(const std::string& name) { return source_dir() + "/tests/data/malformed/" + name; }

// A joint's position in one frame, to 1e-12.
inline void require_at(const ban::Motion& m, std::size_t frame, const std::string& joint, double x, double y,
                       double z) {
  const std::size_t j = m.skeleton.index(joint);
  INFO("frame " << frame << " joint " << joint);
  CHECK(m.at(frame, j, 0) == Approx(x).margin(1e-12));
  CHECK(m.at(frame, j, 1) == Approx(y).margin(1e-12));
  CHECK(m.at(frame, j, 2) == Approx(z).margin(1e-12));
}

}  // namespace ban::test
