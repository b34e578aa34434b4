// C3D processor types (the parameter section's fourth byte) and the number encodings they imply:
// Intel = little-endian IEEE floats; DEC (VAX) = little-endian integers and VAX F-floats
// (the 16-bit halves swapped relative to IEEE, a value four times the IEEE reading of its bits);
// MIPS (SGI) = big-endian IEEE. Torch-free. See docs/formats.md ("C3D").
#pragma once

#include "ban/export.hpp"

#include <cstdint>
#include <string>

namespace ban::io::c3d {

enum class Processor : std::uint8_t { Intel = 84, Dec = 85, Mips = 86 };

BAN_API const char* to_string(Processor p) noexcept;

// Decoding and encoding of 16-bit words and 32-bit floats at `p` (no bounds checks: callers
// check the range first).
BAN_API std::uint16_t get_u16(Processor proc, const unsigned char* p) noexcept;
inline std::int16_t get_i16(Processor proc, const unsigned char* p) noexcept {
  return static_cast<std::int16_t>(get_u16(proc, p));
}
BAN_API float get_f32(Processor proc, const unsigned char* p) noexcept;
BAN_API void put_u16(Processor proc, unsigned char* p, std::uint16_t v) noexcept;
inline void put_i16(Processor proc, unsigned char* p, std::int16_t v) noexcept {
  put_u16(proc, p, static_cast<std::uint16_t>(v));
}
// DEC cannot hold values below 2^-128 (written as 0) or, like IEEE single, above ~1.7e38 (the
// caller must check finiteness and range).
BAN_API void put_f32(Processor proc, unsigned char* p, float v) noexcept;

}  // namespace ban::io::c3d
