// libFuzzer harness: CSV of joint positions, with and without a given skeleton (chosen by the
// input's length). Any input must parse or raise a ban::Error. A parsed clip must survive
// write_csv + parse_csv bit for bit (nothing silently altered), unless its joint names cannot
// be written (a DataError).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>

#include "ban/error.hpp"
#include "ban/io/csv.hpp"

namespace {

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const ban::Skeleton given({"root", "a", "b", "c_d"}, {-1, 0, 1, 0});
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  ban::Motion m;
  try {
    m = ban::io::parse_csv(in, "fuzz.csv", size % 2 == 1 ? &given : nullptr);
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
  try {
    ban::io::write_csv(m, out);
  } catch (const ban::DataError&) {
    return 0;  // a joint name with a comma, '#', ... (read from a header it cannot have come from)
  }
  std::istringstream back_in(out.str());
  const ban::Motion back = ban::io::parse_csv(back_in, "fuzz-roundtrip.csv");  // must not throw
  if (back.skeleton.names() != m.skeleton.names() || back.observed != m.observed) std::abort();
  if (!same_bits(back.positions, m.positions)) std::abort();
  if (back.unit != m.unit || back.file_unit_metres != m.file_unit_metres) std::abort();
  if (back.first_frame != m.first_frame) std::abort();
  if (!(back.fps == m.fps)) std::abort();
  return 0;
}
