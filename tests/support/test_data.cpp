#include "test_data.hpp"

#include <catch2/catch.hpp>
#include <cstdlib>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace fs = std::filesystem;

namespace ban::test {

// A manifest of a few real CMU clips (absolute paths into the read-only data folder).
void write_small_manifest(const std::string& dir) {
  const std::string cmu = cmu_dir();
  std::ifstream in(cmu + "/manifest.tsv");
  REQUIRE(in);
  std::string header;
  std::getline(in, header);
  std::vector<std::string> columns;
  {
    std::stringstream ss(header);
    for (std::string c; std::getline(ss, c, '\t');) columns.push_back(c);
  }
  const auto column = [&](const std::string& name) {
    const auto it = std::find(columns.begin(), columns.end(), name);
    REQUIRE(it != columns.end());
    return static_cast<std::size_t>(it - columns.begin());
  };
  const std::size_t path_col = column("path"), skeleton_col = column("skeleton");
  const std::vector<std::string> wanted{"running/09_01.amc", "running/09_02.amc", "running/09_03.amc",
                                        "running/16_49.amc", "running/09_10.amc", "running/09_11.amc"};
  std::ofstream out(dir + "/manifest.tsv");
  out << header << '\n';
  std::size_t found = 0;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, '\t');) cells.push_back(c);
    if (cells.size() != columns.size() || std::find(wanted.begin(), wanted.end(), cells[path_col]) == wanted.end()) {
      continue;
    }
    cells[path_col] = cmu + "/" + cells[path_col];
    cells[skeleton_col] = cmu + "/" + cells[skeleton_col];
    for (std::size_t c = 0; c < cells.size(); ++c) out << (c ? "\t" : "") << cells[c];
    out << '\n';
    ++found;
  }
  REQUIRE(found == wanted.size());  // four short train clips, two val clips (~1 s each)
}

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
