#include "ban/io/c3d/processor.hpp"

#include <cstring>

namespace ban::io::c3d {

const char* to_string(Processor p) noexcept {
  switch (p) {
    case Processor::Intel:
      return "Intel";
    case Processor::Dec:
      return "DEC";
    case Processor::Mips:
      return "MIPS";
  }
  return "?";
}

std::uint16_t get_u16(Processor proc, const unsigned char* p) noexcept {
  if (proc == Processor::Mips) return static_cast<std::uint16_t>((p[0] << 8) | p[1]);
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}

void put_u16(Processor proc, unsigned char* p, std::uint16_t v) noexcept {
  if (proc == Processor::Mips) {
    p[0] = static_cast<unsigned char>(v >> 8);
    p[1] = static_cast<unsigned char>(v & 0xff);
  } else {
    p[0] = static_cast<unsigned char>(v & 0xff);
    p[1] = static_cast<unsigned char>(v >> 8);
  }
}

namespace {

float from_bits(std::uint32_t bits) noexcept {
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

std::uint32_t to_bits(float f) noexcept {
  std::uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  return bits;
}

}  // namespace

float get_f32(Processor proc, const unsigned char* p) noexcept {
  switch (proc) {
    case Processor::Intel:
      return from_bits(static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
                       (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24));
    case Processor::Mips:
      return from_bits(static_cast<std::uint32_t>(p[3]) | (static_cast<std::uint32_t>(p[2]) << 8) |
                       (static_cast<std::uint32_t>(p[1]) << 16) | (static_cast<std::uint32_t>(p[0]) << 24));
    case Processor::Dec: {
      // VAX F-float: sign, 8-bit exponent (bias 128) and fraction with hidden 0.1 bit, as two
      // little-endian 16-bit words, the high word first. With the words swapped the bits read
      // as an IEEE float four times too large. Exponent 0 is zero (or "reserved": read as 0).
      const std::uint32_t bits = static_cast<std::uint32_t>(p[2]) | (static_cast<std::uint32_t>(p[3]) << 8) |
                                 (static_cast<std::uint32_t>(p[0]) << 16) | (static_cast<std::uint32_t>(p[1]) << 24);
      if (((bits >> 23) & 0xffu) == 0) return 0.0f;
      return from_bits(bits) / 4.0f;
    }
  }
  return 0.0f;
}

void put_f32(Processor proc, unsigned char* p, float v) noexcept {
  switch (proc) {
    case Processor::Intel: {
      const std::uint32_t b = to_bits(v);
      for (int i = 0; i < 4; ++i) p[i] = static_cast<unsigned char>((b >> (8 * i)) & 0xffu);
      return;
    }
    case Processor::Mips: {
      const std::uint32_t b = to_bits(v);
      for (int i = 0; i < 4; ++i) p[3 - i] = static_cast<unsigned char>((b >> (8 * i)) & 0xffu);
      return;
    }
    case Processor::Dec: {
      const float scaled = v * 4.0f;
      std::uint32_t b = to_bits(scaled);
      if (v == 0.0f || ((b >> 23) & 0xffu) == 0) b = 0;  // zero, or too small for a VAX float
      p[0] = static_cast<unsigned char>((b >> 16) & 0xffu);
      p[1] = static_cast<unsigned char>((b >> 24) & 0xffu);
      p[2] = static_cast<unsigned char>(b & 0xffu);
      p[3] = static_cast<unsigned char>((b >> 8) & 0xffu);
      return;
    }
  }
}

}  // namespace ban::io::c3d
