#include "ban/io/c3d/header.hpp"

#include <cstdio>
#include <cstring>

#include "ban/error.hpp"

namespace ban::io::c3d {

Header Header::parse(std::string_view bytes, Processor proc, const std::string& source) {
  if (bytes.size() < kBytes) {
    throw ParseError("at byte " + std::to_string(bytes.size()) + ": the file ends inside the 512-byte C3D header (" +
                         std::to_string(bytes.size()) + " bytes)",
                     source);
  }
  Header h;
  std::memcpy(h.raw.data(), bytes.data(), kBytes);
  const unsigned char* p = h.raw.data();
  h.parameter_block = p[0];
  h.key = p[1];
  if (h.key != 0x50) {
    char buf[8];
    std::snprintf(buf, sizeof buf, "0x%02x", h.key);
    throw ParseError(std::string("at byte 1: not a C3D file (header key ") + buf + ", expected 0x50)", source);
  }
  h.points = get_u16(proc, p + 2);
  h.analog_per_frame = get_u16(proc, p + 4);
  h.first_frame = get_u16(proc, p + 6);
  h.last_frame = get_u16(proc, p + 8);
  h.max_gap = get_u16(proc, p + 10);
  h.scale = get_f32(proc, p + 12);
  h.data_start = get_u16(proc, p + 16);
  h.analog_samples = get_u16(proc, p + 18);
  h.rate = get_f32(proc, p + 20);
  return h;
}

std::array<unsigned char, Header::kBytes> Header::encode(Processor proc) const {
  std::array<unsigned char, kBytes> out = raw;
  unsigned char* p = out.data();
  p[0] = parameter_block;
  p[1] = key;
  put_u16(proc, p + 2, points);
  put_u16(proc, p + 4, analog_per_frame);
  put_u16(proc, p + 6, first_frame);
  put_u16(proc, p + 8, last_frame);
  put_u16(proc, p + 10, max_gap);
  put_f32(proc, p + 12, scale);
  put_u16(proc, p + 16, data_start);
  put_u16(proc, p + 18, analog_samples);
  put_f32(proc, p + 20, rate);
  return out;
}

}  // namespace ban::io::c3d
