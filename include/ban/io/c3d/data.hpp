// The C3D data section: per frame, every 3D point (X, Y, Z and the residual word) followed by
// the analog samples, as scaled 16-bit integers (POINT:SCALE > 0) or floats (< 0). Torch-free.
#pragma once

#include "ban/export.hpp"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "ban/io/c3d/processor.hpp"

namespace ban::io::c3d {

struct BAN_API DataLayout {
  std::size_t start = 0;  // byte offset of the first frame
  std::size_t frames = 0;
  std::size_t points = 0;
  std::size_t analog = 0;  // analog values per frame
  bool is_float = true;
  float scale = -1.0f;  // POINT:SCALE (its magnitude scales integer coordinates and residuals)
  Processor processor = Processor::Intel;
  bool analog_unsigned = false;  // ANALOG:FORMAT "UNSIGNED" (integer storage)

  std::size_t word_bytes() const noexcept { return is_float ? 4 : 2; }
  std::size_t frame_bytes() const noexcept { return (points * 4 + analog) * word_bytes(); }
  std::size_t point_offset(std::size_t frame, std::size_t point) const noexcept {
    return start + frame * frame_bytes() + point * 4 * word_bytes();
  }
};

struct BAN_API Data {
  DataLayout layout;
  // frames * points * 3 coordinates in POINT:UNITS (float storage as stored; integers times
  // |scale|). Missing samples hold 0 as written in the file.
  std::vector<float> xyz;
  // frames * points residual words: negative = missing; else the high byte is the camera mask
  // and the low byte the residual in units of |scale|. For float storage, the stored float
  // converted to a 16-bit integer.
  std::vector<std::int16_t> residual_word;
  // frames * analog values as stored (unscaled: apply ANALOG:OFFSET, SCALE and GEN_SCALE to
  // get physical units).
  std::vector<float> analog;

  bool valid(std::size_t frame, std::size_t point) const { return residual_word[frame * layout.points + point] >= 0; }
  float residual(std::size_t frame, std::size_t point) const {
    const std::int16_t w = residual_word[frame * layout.points + point];
    return w < 0 ? -1.0f : static_cast<float>(w & 0xff) * (layout.scale < 0 ? -layout.scale : layout.scale);
  }
  std::uint8_t cameras(std::size_t frame, std::size_t point) const {
    const std::int16_t w = residual_word[frame * layout.points + point];
    return w < 0 ? 0 : static_cast<std::uint8_t>((w >> 8) & 0x7f);
  }

  // Decodes the section described by `layout` from `bytes`. ParseError naming `source` and the
  // byte offset when the file ends before the last frame.
  static Data parse(std::string_view bytes, const DataLayout& layout, const std::string& source);

  // Encodes point (frame, point) into `out` (at layout.point_offset): coordinates and residual
  // word (residual_word < 0 writes the missing pattern: zeros and -1). DataError when a
  // coordinate does not fit a 16-bit integer at the file's scale or a float.
  static void encode_point(const DataLayout& layout, unsigned char* out, const float xyz[3], std::int16_t residual_word,
                           const std::string& source);
};

}  // namespace ban::io::c3d
