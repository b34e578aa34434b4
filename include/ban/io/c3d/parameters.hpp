// The C3D parameter section: groups of typed, multi-dimensional parameters (C3D.ORG "C3D File
// Format User Guide", "The parameter section"). Every group and parameter is kept, including
// its locked flag, description and raw data bytes, so that they can be read by name and written
// back unchanged. Torch-free.
#pragma once

#include "ban/export.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ban/io/c3d/processor.hpp"

namespace ban::io::c3d {

enum class DataType : std::int8_t { Char = -1, Byte = 1, Int16 = 2, Float = 4 };

struct BAN_API Parameter {
  std::string name;
  int group_id = 0;  // the (positive) id of the group it belongs to
  bool locked = false;
  DataType type = DataType::Int16;
  std::vector<std::uint8_t> dimensions;  // empty: a scalar
  std::vector<unsigned char> data;       // raw bytes in the file's processor encoding
  std::string description;
  std::size_t offset = 0;       // where the parameter's record starts in the file (0: built)
  std::size_t data_offset = 0;  // where its data starts in the file (0: built)

  // Number of elements (product of the dimensions; 1 for a scalar).
  std::size_t count() const noexcept;
  // Element `i` as a number (Byte is unsigned, Int16 signed, Float per processor). Char: the
  // byte. Callers check i < count().
  double number(Processor proc, std::size_t i) const noexcept;
  std::vector<double> numbers(Processor proc) const;
  // Character data as strings: the first dimension is the length of each string, the others
  // count them (a scalar or 1-D array is one string). Trailing blanks and NULs are removed.
  std::vector<std::string> strings() const;

  // Builders (numbers encoded for `proc`); at most 255 values (ArgumentError).
  static Parameter make_ints(std::string name, const std::vector<std::int16_t>& values, Processor proc,
                             bool scalar = true, std::string description = {});
  static Parameter make_floats(std::string name, const std::vector<float>& values, Processor proc, bool scalar = true,
                               std::string description = {});
  // Strings padded with blanks to the longest (at least `min_length`, at most 255).
  static Parameter make_strings(std::string name, const std::vector<std::string>& values, std::size_t min_length = 1,
                                std::string description = {});
};

struct BAN_API Group {
  std::string name;
  int id = 0;  // positive; the file stores it negated
  bool locked = false;
  std::string description;
  std::vector<Parameter> parameters;
  std::size_t offset = 0;
};

struct BAN_API Parameters {
  std::uint8_t first_byte = 1;  // byte 1 of the section (the block number of the first parameter block)
  std::uint8_t key = 0x50;      // byte 2
  std::uint8_t blocks = 1;      // byte 3: number of 512-byte parameter blocks
  Processor processor = Processor::Intel;
  std::vector<Group> groups;

  // Case-insensitive lookup by group and parameter name (only the names as written are
  // compared, with blanks at their ends ignored).
  const Group* find_group(std::string_view group) const;
  Group* find_group(std::string_view group);
  const Parameter* find(std::string_view group, std::string_view name) const;
  Parameter* find(std::string_view group, std::string_view name);
  // Replaces or adds `p` in `group` (creating the group, with the next free id, when absent).
  void set(std::string_view group, Parameter p);

  // Parses the section that starts at byte `start` of `bytes`. ParseError naming `source` and the
  // byte offset of the fault: a section or record past the end of the file, an unknown processor
  // type or data type, an offset to the next record that points backwards or into the record, a
  // parameter of a group that does not exist, a name repeated within its group.
  static Parameters parse(std::string_view bytes, std::size_t start, const std::string& source);
  // The section as bytes (records in group order, each group followed by its parameters),
  // padded with zeros to whole blocks; `blocks` is updated. DataError when a record is larger
  // than a 16-bit offset can skip.
  std::string encode();
};

}  // namespace ban::io::c3d
