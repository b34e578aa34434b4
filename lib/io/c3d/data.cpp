#include "ban/io/c3d/data.hpp"

#include <cmath>
#include <limits>

#include "ban/error.hpp"

namespace ban::io::c3d {

Data Data::parse(std::string_view bytes, const DataLayout& layout, const std::string& source) {
  const std::size_t fb = layout.frame_bytes();
  if (layout.start > bytes.size()) {
    throw ParseError("at byte " + std::to_string(layout.start) +
                         ": the data section starts past the end of the file (" + std::to_string(bytes.size()) +
                         " bytes)",
                     source);
  }
  if (fb != 0 && layout.frames > (bytes.size() - layout.start) / fb) {
    const std::size_t whole = (bytes.size() - layout.start) / fb;
    throw ParseError("at byte " + std::to_string(layout.start + whole * fb) + ": the file ends inside frame " +
                         std::to_string(whole + 1) + " of " + std::to_string(layout.frames) +
                         " (truncated: " + std::to_string(bytes.size()) + " bytes, the data needs " +
                         std::to_string(layout.start + layout.frames * fb) + ")",
                     source);
  }
  Data d;
  d.layout = layout;
  const std::size_t np = layout.points, na = layout.analog, nf = layout.frames;
  d.xyz.resize(nf * np * 3);
  d.residual_word.resize(nf * np);
  d.analog.resize(nf * na);
  const auto* base = reinterpret_cast<const unsigned char*>(bytes.data());
  const Processor pr = layout.processor;
  const float scale = std::fabs(layout.scale);
  if (fb == 0) return d;  // no points and no analog data: frames without bytes
  for (std::size_t f = 0; f < nf; ++f) {
    const unsigned char* p = base + layout.start + f * fb;
    for (std::size_t j = 0; j < np; ++j) {
      float* out = &d.xyz[(f * np + j) * 3];
      if (layout.is_float) {
        for (int a = 0; a < 3; ++a) out[a] = get_f32(pr, p + 4 * a);
        const float w = get_f32(pr, p + 12);
        // The fourth float holds the residual word as a number; out-of-range values saturate.
        std::int16_t word = -1;
        if (std::isfinite(w)) {
          const float t = std::trunc(w);
          word = t < -32768.0f  ? std::int16_t{-32768}
                 : t > 32767.0f ? std::int16_t{32767}
                                : static_cast<std::int16_t>(t);
        }
        d.residual_word[f * np + j] = word;
        p += 16;
      } else {
        for (int a = 0; a < 3; ++a) out[a] = static_cast<float>(get_i16(pr, p + 2 * a)) * scale;
        d.residual_word[f * np + j] = get_i16(pr, p + 6);
        p += 8;
      }
    }
    for (std::size_t k = 0; k < na; ++k) {
      float v;
      if (layout.is_float) {
        v = get_f32(pr, p);
        p += 4;
      } else {
        v = layout.analog_unsigned ? static_cast<float>(get_u16(pr, p)) : static_cast<float>(get_i16(pr, p));
        p += 2;
      }
      d.analog[f * na + k] = v;
    }
  }
  return d;
}

void Data::encode_point(const DataLayout& layout, unsigned char* out, const float xyz[3], std::int16_t residual_word,
                        const std::string& source) {
  const Processor pr = layout.processor;
  const bool missing = residual_word < 0;
  if (layout.is_float) {
    for (int a = 0; a < 3; ++a) put_f32(pr, out + 4 * a, missing ? 0.0f : xyz[a]);
    put_f32(pr, out + 12, static_cast<float>(residual_word));
    return;
  }
  const float scale = std::fabs(layout.scale);
  for (int a = 0; a < 3; ++a) {
    std::int16_t v = 0;
    if (!missing) {
      const double q = std::nearbyint(static_cast<double>(xyz[a]) / static_cast<double>(scale));
      if (!(scale > 0.0f) || !(std::fabs(q) <= 32767.0)) {
        throw DataError("coordinate " + std::to_string(xyz[a]) +
                            " does not fit the file's 16-bit integer storage at POINT:SCALE " +
                            std::to_string(layout.scale),
                        source);
      }
      v = static_cast<std::int16_t>(q);
    }
    put_i16(pr, out + 2 * a, v);
  }
  put_i16(pr, out + 6, residual_word);
}

}  // namespace ban::io::c3d
