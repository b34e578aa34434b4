// libFuzzer harness: C3D files. Any input must parse or raise a ban::Error. A parsed file must
// (1) give a Motion whose observed entries are finite and missing ones NaN, (2) rewrite to
// exactly its own bytes when nothing changed, (3) re-encode as a new file that reads back to
// the same points, mask and positions bit for bit (unless the clip cannot be written: a
// DataError, e.g. a label longer than a new file allows).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <string_view>

#include "ban/error.hpp"
#include "ban/io/c3d.hpp"

namespace c3d = ban::io::c3d;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  c3d::File file;
  ban::Motion m;
  try {
    file = c3d::File::parse(bytes, "fuzz.c3d");
    m = c3d::to_motion(file);
  } catch (const ban::Error&) {
    return 0;
  }
  if (m.positions.size() != m.observed.size() * 3) std::abort();
  if (m.joints() != file.labels.size()) std::abort();
  if (m.joints() && m.frames() != file.data.layout.frames) std::abort();
  for (std::size_t i = 0; i < m.observed.size(); ++i) {
    for (int a = 0; a < 3; ++a) {
      const double v = m.positions[i * 3 + static_cast<std::size_t>(a)];
      if (m.observed[i] ? !std::isfinite(v) : !std::isnan(v)) std::abort();
    }
  }
  if (c3d::rewrite(file, m) != bytes) std::abort();  // must not throw either
  if (m.joints() == 0) return 0;
  std::string fresh;
  try {
    ban::Motion copy = m;
    copy.source.clear();
    fresh = c3d::encode(copy);
  } catch (const ban::DataError&) {
    return 0;
  }
  const ban::Motion back = ban::io::parse_c3d(fresh, "fuzz-roundtrip.c3d");  // must not throw
  if (back.skeleton.names() != m.skeleton.names() || back.observed != m.observed) std::abort();
  if (back.positions.size() != m.positions.size()) std::abort();
  for (std::size_t i = 0; i < m.positions.size(); ++i) {
    if (m.observed[i / 3] && std::memcmp(&back.positions[i], &m.positions[i], sizeof(double)) != 0) std::abort();
  }
  if (m.first_frame >= 1 && back.first_frame != m.first_frame) std::abort();
  if (!(back.fps == static_cast<double>(static_cast<float>(m.fps)))) std::abort();
  return 0;
}
