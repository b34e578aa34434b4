#include "test_data.hpp"

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>

namespace fs = std::filesystem;

namespace ban::test {

std::string data_dir() {
  const char* env = std::getenv("BAN_DATA_DIR");
  std::string dir = env && *env ? env : BAN_TEST_DEFAULT_DATA_DIR;
  if (!fs::exists(fs::path(dir) / "cmu" / "manifest.tsv")) {
    FAIL("the shared mocap data was not found at '"
         << dir << "' (no cmu/manifest.tsv); set BAN_DATA_DIR to the folder that holds cmu/ and bandai_namco/");
  }
  return dir;
}

std::string cmu_dir() { return (fs::path(data_dir()) / "cmu").string(); }

std::string scratch_dir(const std::string& name) {
  fs::path p = fs::path(BAN_TEST_BINARY_DIR) / "test-scratch" / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

std::string source_dir() { return BAN_TEST_SOURCE_DIR; }

}  // namespace ban::test
