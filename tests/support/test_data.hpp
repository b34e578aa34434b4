// Where tests find the real data (../shared/data) and scratch space. A test that needs the
// data and does not find it fails with a message saying how to set BAN_DATA_DIR.
#pragma once

#include <string>

namespace ban::test {

// BAN_DATA_DIR if set, else ../shared/data beside the source tree. Fails the running test
// (Catch2 FAIL) when the folder or its cmu/manifest.tsv is missing.
std::string data_dir();
std::string cmu_dir();
// A fresh empty folder under the build tree (never inside the data folder, which is read-only
// in CI).
std::string scratch_dir(const std::string& name);
std::string source_dir();
// Writes <dir>/manifest.tsv listing six short real CMU running clips (four train, two val) by
// absolute path into the read-only data folder: the data of the process-level trainer tests.
void write_small_manifest(const std::string& dir);

}  // namespace ban::test
