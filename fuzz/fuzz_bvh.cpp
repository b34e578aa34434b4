// libFuzzer harness: BVH files, with and without End Sites as joints (all, or those named as
// the seed corpus and the CMU conventions name them), and with and without a strict frame count
// (chosen by the input's length, so a given input always takes the same path). Any input must
// parse or raise a ban::Error; a parsed clip must have finite positions of the right size; at
// most one warning, naming the file and a line.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "ban/error.hpp"
#include "ban/io/bvh.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  ban::io::BvhOptions options;
  options.include_end_sites = size % 2 == 1;
  if (size % 8 >= 4) options.end_sites = {"arm_end", "slider_end", "Head_end", "LeftToeBase_end", "a_end"};
  options.strict_frame_count = size % 4 >= 2;
  int warnings = 0;
  options.warning = [&warnings](const ban::Error& e) {
    if (++warnings > 1 || e.file() != "fuzz.bvh" || e.line() == 0) std::abort();
  };
  try {
    const ban::Motion m = ban::io::parse_bvh(in, "fuzz.bvh", options);
    if (m.frames() == 0 || m.positions.size() != m.frames() * m.joints() * 3) std::abort();
    if (!(m.fps > 0.0) || !std::isfinite(m.fps)) std::abort();
    if (options.strict_frame_count && warnings != 0) std::abort();
    for (double v : m.positions)
      if (!std::isfinite(v)) std::abort();
  } catch (const ban::Error&) {
  }
  return 0;
}
