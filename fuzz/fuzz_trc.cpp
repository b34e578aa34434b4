// libFuzzer harness: TRC files. Any input must parse or raise a ban::Error. A parsed clip must
// survive write_trc + parse_trc bit for bit (names, mask, positions, rate, units), unless its
// marker names cannot be written (a DataError).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>

#include "ban/error.hpp"
#include "ban/io/trc.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  ban::Motion m;
  try {
    m = ban::io::parse_trc(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.trc");
  } catch (const ban::Error&) {
    return 0;
  }
  if (m.joints() == 0 || m.frames() == 0) std::abort();
  if (m.positions.size() != m.observed.size() * 3) std::abort();
  for (std::size_t i = 0; i < m.observed.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      const double v = m.positions[i * 3 + static_cast<std::size_t>(a)];
      if (m.observed[i] ? !std::isfinite(v) : !std::isnan(v)) std::abort();
    }
  }
  std::ostringstream out;
  ban::io::TrcWriteOptions options;
  options.missing = size % 2 ? ban::io::TrcMissing::NaN : ban::io::TrcMissing::Blank;
  options.separator = size % 3 == 0 ? ',' : '\t';
  try {
    ban::io::write_trc(m, out, options, "fuzz.trc");
  } catch (const ban::DataError&) {
    return 0;  // a marker name with a tab or comma, ...
  }
  const ban::Motion back = ban::io::parse_trc(out.str(), "fuzz-roundtrip.trc");  // must not throw
  if (back.skeleton.names() != m.skeleton.names() || back.observed != m.observed) std::abort();
  if (back.positions.size() != m.positions.size()) std::abort();
  for (std::size_t i = 0; i < m.positions.size(); ++i) {
    if (m.observed[i / 3] && std::memcmp(&back.positions[i], &m.positions[i], sizeof(double)) != 0) std::abort();
  }
  if (!(back.fps == m.fps) || back.unit != m.unit) std::abort();
  if (m.first_frame >= 1 && back.first_frame != m.first_frame) std::abort();
  return 0;
}
