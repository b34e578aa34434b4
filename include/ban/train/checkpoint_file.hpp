// The container every libban model file uses: named binary sections, a format version and a
// checksum over the whole file. Torch-free; the typed checkpoint (weights, options,
// normalisation, skeleton, ...) is built on it in ban/train/checkpoint.hpp.
//
// Layout (little-endian): "BANCKPT\0", u32 format version, u32 section count, then per section
// u32 name length, name bytes, u64 payload length, payload; finally u64 FNV-1a-64 of every byte
// before it. FNV-1a's per-byte step is a bijection, so any single changed byte changes the sum.
#pragma once

#include "ban/export.hpp"

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ban {

constexpr std::uint32_t kCheckpointFormatVersion = 1;
// Refused beyond these (LimitError is not used: a model file this large is corrupt or foreign).
constexpr std::size_t kCheckpointMaxSections = 64;
constexpr std::size_t kCheckpointMaxBytes = std::size_t{1} << 31;

class BAN_API CheckpointSections {
 public:
  void set(const std::string& name, std::string payload);
  // nullptr when absent.
  const std::string* find(std::string_view name) const;
  // Throws CheckpointError naming the section and `source` when absent.
  const std::string& at(std::string_view name, const std::string& source = {}) const;
  const std::vector<std::pair<std::string, std::string>>& all() const noexcept { return sections_; }

 private:
  std::vector<std::pair<std::string, std::string>> sections_;
};

BAN_API std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t state = 14695981039346656037ULL) noexcept;

BAN_API std::string serialize_checkpoint(const CheckpointSections& sections);
// Throws CheckpointError (naming `source`) on a bad magic, unknown version, truncation,
// trailing bytes, oversize fields or a checksum mismatch.
BAN_API CheckpointSections parse_checkpoint(std::string_view bytes, const std::string& source);

// Writes to "<path>.tmp-<pid>", flushes it to disk, then renames over `path`: a reader (or a
// crash at any moment) sees either the old file or the new one, never a partial file.
BAN_API void write_checkpoint_file(const std::string& path, const CheckpointSections& sections);
BAN_API CheckpointSections read_checkpoint_file(const std::string& path);
// One section's payload, read without reading (or checksumming) the others: to describe a model
// file by its "meta" section without loading it (a corrupt byte elsewhere is found by
// read_checkpoint_file when the model loads). IoError when the file cannot be opened;
// CheckpointError naming it on a bad magic, an unknown version, truncation, a malformed section
// header, or no section of that name.
BAN_API std::string read_checkpoint_section(const std::string& path, std::string_view name);

}  // namespace ban
