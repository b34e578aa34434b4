// The C3D header section: the first 512-byte block (C3D.ORG "C3D File Format User Guide",
// "The header section"). All of it is kept (`raw`) so that a rewrite changes nothing it does
// not have to. Torch-free.
#pragma once

#include "ban/export.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "ban/io/c3d/processor.hpp"

namespace ban::io::c3d {

struct BAN_API Header {
  static constexpr std::size_t kBytes = 512;

  std::uint8_t parameter_block = 2;         // word 1, byte 1: first block of the parameter section (1-based)
  std::uint8_t key = 0x50;                  // word 1, byte 2: always 0x50 in a C3D file
  std::uint16_t points = 0;                 // word 2: 3D points per frame
  std::uint16_t analog_per_frame = 0;       // word 3: analog values per 3D frame (channels x samples)
  std::uint16_t first_frame = 1;            // word 4 (1-based)
  std::uint16_t last_frame = 0;             // word 5 (65535 at most: see TRIAL:ACTUAL_END_FIELD)
  std::uint16_t max_gap = 0;                // word 6: maximum interpolation gap
  float scale = -1.0f;                      // words 7-8: point scale; negative = float storage
  std::uint16_t data_start = 0;             // word 9: first block of the data section (1-based)
  std::uint16_t analog_samples = 0;         // word 10: analog samples per channel per 3D frame
  float rate = 0.0f;                        // words 11-12: 3D frame rate (Hz)
  std::array<unsigned char, kBytes> raw{};  // the whole block as read (or as built)

  // Decodes the first 512 bytes of `bytes` with processor `proc`. ParseError (naming `source` and
  // the byte offset) when the file is shorter than a block or word 1 is not a C3D key.
  static Header parse(std::string_view bytes, Processor proc, const std::string& source);
  // `raw` with the fields above encoded into it with `proc` (words 13-256 are kept as they are).
  std::array<unsigned char, kBytes> encode(Processor proc) const;
};

}  // namespace ban::io::c3d
