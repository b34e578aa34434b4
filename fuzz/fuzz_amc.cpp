// libFuzzer harness: AMC motion against a fixed small ASF (tests/data/io/tiny.asf, or the file
// named by BAN_FUZZ_ASF). Any input must parse or raise a ban::Error; a parsed clip must have
// frames * joints * 3 finite, observed positions.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>

#include "ban/error.hpp"
#include "ban/io/asf_amc.hpp"

namespace {
ban::io::Asf* skeleton = nullptr;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const char* env = std::getenv("BAN_FUZZ_ASF");
  const std::string path = env && *env ? env : BAN_FUZZ_DEFAULT_ASF;
  try {
    skeleton = new ban::io::Asf(ban::io::read_asf(path));
  } catch (const ban::Error& e) {
    std::fprintf(stderr, "fuzz_amc: cannot read the skeleton: %s\n", e.what());
    std::abort();
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const ban::Motion m = ban::io::parse_amc(in, "fuzz.amc", *skeleton);
    if (m.frames() == 0 || m.positions.size() != m.frames() * m.joints() * 3) std::abort();
    if (m.first_frame < 0) std::abort();  // frame numbers start with a digit
    for (double v : m.positions)
      if (!std::isfinite(v)) std::abort();
  } catch (const ban::Error&) {
  }
  return 0;
}
