#include "ban/io/c3d/parameters.hpp"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <map>

#include "ban/error.hpp"
#include "../text.hpp"

namespace ban::io::c3d {

namespace {

std::string_view trim_name(std::string_view s) {
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.remove_suffix(1);
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  return s;
}

bool same_name(std::string_view a, std::string_view b) { return detail::iequals(trim_name(a), trim_name(b)); }

[[noreturn]] void fail(std::size_t at, const std::string& what, const std::string& source) {
  throw ParseError("at byte " + std::to_string(at) + ": " + what, source);
}

std::size_t type_bytes(DataType t) { return t == DataType::Char ? 1 : static_cast<std::size_t>(t); }

// Reads the parameter section: its 4-byte start, the group and parameter records, then files
// each parameter under its group. Errors are ParseErrors at the byte they are about.
class ParameterReader {
 public:
  ParameterReader(std::string_view bytes, const std::string& source)
      : b_(reinterpret_cast<const unsigned char*>(bytes.data())), size_(bytes.size()), source_(source) {}
  Parameters read(std::size_t start);

 private:
  void read_start(std::size_t start);
  bool read_record();
  void need(std::size_t n, const char* what) const;
  void read_group(std::string name, int id, bool locked);
  void read_parameter(std::string name, int id, bool locked);
  std::size_t next_record(std::int16_t next, std::size_t offset_at, std::size_t end_of_record, bool parameter);
  void file_parameters();

  const unsigned char* b_;
  std::size_t size_;
  const std::string& source_;
  Parameters out_;
  std::map<int, std::size_t> group_index_;  // id -> index in out_.groups
  std::vector<Parameter> params_;
  std::size_t pos_ = 0;
  std::size_t record_ = 0;  // where the record being read starts
};

Parameters ParameterReader::read(std::size_t start) {
  read_start(start);
  pos_ = start + 4;
  // The records end at a zero name length or group id, a zero offset, or the end of the file
  // (some writers leave the rest of the last block unterminated).
  bool more = true;
  while (more && pos_ + 2 <= size_) more = read_record();
  file_parameters();
  return std::move(out_);
}

// Bytes 1 to 4: first block, key, number of blocks, processor type.
void ParameterReader::read_start(std::size_t start) {
  if (start > size_ || size_ - start < 4) {
    fail(start, "the parameter section starts past the end of the file (" + std::to_string(size_) + " bytes)", source_);
  }
  out_.first_byte = b_[start];
  out_.key = b_[start + 1];
  out_.blocks = b_[start + 2];
  const unsigned char proc = b_[start + 3];
  if (proc < 84 || proc > 86) {
    fail(start + 3, "unknown processor type " + std::to_string(proc) + " (84 Intel, 85 DEC, 86 MIPS)", source_);
  }
  out_.processor = static_cast<Processor>(proc);
}

// The record at pos_; false when the records end (here, or with this one).
bool ParameterReader::read_record() {
  record_ = pos_;
  const auto name_len_signed = static_cast<std::int8_t>(b_[pos_]);
  const auto id = static_cast<std::int8_t>(b_[pos_ + 1]);
  if (name_len_signed == 0 || id == 0) return false;
  const bool locked = name_len_signed < 0;
  const std::size_t name_len = static_cast<std::size_t>(locked ? -static_cast<int>(name_len_signed) : name_len_signed);
  pos_ += 2;
  need(name_len + 2, "the name");
  std::string name(reinterpret_cast<const char*>(b_ + pos_), name_len);
  pos_ += name_len;
  const std::size_t offset_at = pos_;
  const std::int16_t next = get_i16(out_.processor, b_ + pos_);
  pos_ += 2;
  if (id < 0) {
    read_group(std::move(name), -static_cast<int>(id), locked);
  } else {
    read_parameter(std::move(name), id, locked);
  }
  if (next == 0) return false;  // the last record
  pos_ = next_record(next, offset_at, pos_, id > 0);
  return true;
}

// A ParseError unless n more bytes follow pos_.
void ParameterReader::need(std::size_t n, const char* what) const {
  if (size_ - pos_ < n) {
    fail(pos_,
         std::string("the parameter section ends inside ") + what + " of the record at byte " +
             std::to_string(record_) + " (the file has " + std::to_string(size_) + " bytes)",
         source_);
  }
}

// The rest of a group record: description length and description.
void ParameterReader::read_group(std::string name, int id, bool locked) {
  Group g;
  g.name = std::move(name);
  g.id = id;
  g.locked = locked;
  g.offset = record_;
  need(1, "the description length");
  const std::size_t dlen = b_[pos_++];
  need(dlen, "the description");
  g.description.assign(reinterpret_cast<const char*>(b_ + pos_), dlen);
  pos_ += dlen;
  if (group_index_.count(g.id)) {
    fail(record_, "group id " + std::to_string(g.id) + " (" + detail::quote(g.name) + ") is defined twice", source_);
  }
  for (const Group& other : out_.groups) {
    if (same_name(other.name, g.name)) fail(record_, "group " + detail::quote(g.name) + " is defined twice", source_);
  }
  group_index_[g.id] = out_.groups.size();
  out_.groups.push_back(std::move(g));
}

// The rest of a parameter record: type, dimensions, data, description.
void ParameterReader::read_parameter(std::string name, int id, bool locked) {
  Parameter p;
  p.name = std::move(name);
  p.group_id = id;
  p.locked = locked;
  p.offset = record_;
  need(2, "the type and dimensions");
  const auto type = static_cast<std::int8_t>(b_[pos_]);
  if (type != -1 && type != 1 && type != 2 && type != 4) {
    fail(pos_,
         "parameter " + detail::quote(p.name) + " has unknown data type " + std::to_string(type) + " (-1, 1, 2 or 4)",
         source_);
  }
  p.type = static_cast<DataType>(type);
  const std::size_t ndims = b_[pos_ + 1];
  pos_ += 2;
  if (ndims > 7) {
    fail(pos_ - 1, "parameter " + detail::quote(p.name) + " has " + std::to_string(ndims) + " dimensions (7 at most)",
         source_);
  }
  need(ndims, "the dimensions");
  p.dimensions.assign(b_ + pos_, b_ + pos_ + ndims);
  pos_ += ndims;
  const std::size_t n = p.count() * type_bytes(p.type);
  need(n, "the data");
  p.data_offset = pos_;
  p.data.assign(b_ + pos_, b_ + pos_ + n);
  pos_ += n;
  // Some writers end the last record without a description length byte.
  if (pos_ < size_) {
    const std::size_t dlen = b_[pos_++];
    need(dlen, "the description");
    p.description.assign(reinterpret_cast<const char*>(b_ + pos_), dlen);
    pos_ += dlen;
  }
  params_.push_back(std::move(p));
}

// Where the next record starts: `next` bytes from offset_at, checked against this record (which
// ends at end_of_record) and the end of the file.
std::size_t ParameterReader::next_record(std::int16_t next, std::size_t offset_at, std::size_t end_of_record,
                                         bool parameter) {
  if (next < 0) {
    fail(offset_at, "the offset to the next parameter record is negative (" + std::to_string(next) + ")", source_);
  }
  const std::size_t next_pos = offset_at + static_cast<std::size_t>(next);
  if (next_pos < end_of_record) {
    // Some writers' offsets skip the description; pointing into the name, type, dimensions
    // or data is an overlap.
    const Parameter* last = (parameter && !params_.empty()) ? &params_.back() : nullptr;
    const std::size_t minimum = last ? last->data_offset + last->data.size() : offset_at + 2;
    if (next_pos < minimum) {
      fail(offset_at,
           "the offset to the next parameter record (" + std::to_string(next) +
               ") points into this record, which ends at byte " + std::to_string(end_of_record),
           source_);
    }
    if (last)
      params_.back().description.clear();
    else
      out_.groups.back().description.clear();
  }
  if (next_pos > size_) {
    fail(offset_at,
         "the offset to the next parameter record (" + std::to_string(next) + ") points past the end of the file (" +
             std::to_string(size_) + " bytes)",
         source_);
  }
  return next_pos;
}

// Each parameter into its group, in file order.
void ParameterReader::file_parameters() {
  for (Parameter& p : params_) {
    auto it = group_index_.find(p.group_id);
    if (it == group_index_.end()) {
      fail(p.offset,
           "parameter " + detail::quote(p.name) + " belongs to group id " + std::to_string(p.group_id) +
               ", which is not defined",
           source_);
    }
    Group& g = out_.groups[it->second];
    for (const Parameter& other : g.parameters) {
      if (same_name(other.name, p.name)) {
        fail(p.offset, "parameter " + detail::quote(g.name + ":" + p.name) + " is defined twice", source_);
      }
    }
    g.parameters.push_back(std::move(p));
  }
}

}  // namespace

std::size_t Parameter::count() const noexcept {
  std::size_t n = 1;
  for (std::uint8_t d : dimensions) n *= d;
  return n;
}

double Parameter::number(Processor proc, std::size_t i) const noexcept {
  switch (type) {
    case DataType::Char:
    case DataType::Byte:
      return data[i];
    case DataType::Int16:
      return get_i16(proc, data.data() + 2 * i);
    case DataType::Float:
      return get_f32(proc, data.data() + 4 * i);
  }
  return 0.0;
}

std::vector<double> Parameter::numbers(Processor proc) const {
  std::vector<double> out;
  if (type == DataType::Char) return out;
  const std::size_t n = count();
  out.reserve(n);
  for (std::size_t i = 0; i < n; ++i) out.push_back(number(proc, i));
  return out;
}

std::vector<std::string> Parameter::strings() const {
  std::vector<std::string> out;
  if (type != DataType::Char) return out;
  const std::size_t len = dimensions.empty() ? data.size() : dimensions[0];
  if (len == 0) return out;
  const std::size_t n = data.size() / len;
  for (std::size_t i = 0; i < n; ++i) {
    std::string_view s(reinterpret_cast<const char*>(data.data()) + i * len, len);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.remove_suffix(1);
    out.emplace_back(s);
  }
  return out;
}

Parameter Parameter::make_ints(std::string name, const std::vector<std::int16_t>& values, Processor proc, bool scalar,
                               std::string description) {
  if (values.size() > 255) throw ArgumentError("a built C3D parameter holds at most 255 values");
  Parameter p;
  p.name = std::move(name);
  p.type = DataType::Int16;
  if (!scalar || values.size() != 1) p.dimensions = {static_cast<std::uint8_t>(values.size())};
  p.data.resize(values.size() * 2);
  for (std::size_t i = 0; i < values.size(); ++i) put_i16(proc, p.data.data() + 2 * i, values[i]);
  p.description = std::move(description);
  return p;
}

Parameter Parameter::make_floats(std::string name, const std::vector<float>& values, Processor proc, bool scalar,
                                 std::string description) {
  if (values.size() > 255) throw ArgumentError("a built C3D parameter holds at most 255 values");
  Parameter p;
  p.name = std::move(name);
  p.type = DataType::Float;
  if (!scalar || values.size() != 1) p.dimensions = {static_cast<std::uint8_t>(values.size())};
  p.data.resize(values.size() * 4);
  for (std::size_t i = 0; i < values.size(); ++i) put_f32(proc, p.data.data() + 4 * i, values[i]);
  p.description = std::move(description);
  return p;
}

Parameter Parameter::make_strings(std::string name, const std::vector<std::string>& values, std::size_t min_length,
                                  std::string description) {
  if (values.size() > 255) throw ArgumentError("a built C3D parameter holds at most 255 strings");
  Parameter p;
  p.name = std::move(name);
  p.type = DataType::Char;
  std::size_t len = min_length;
  for (const std::string& v : values) len = std::max(len, v.size());
  len = std::min<std::size_t>(len, 255);
  p.dimensions = {static_cast<std::uint8_t>(len), static_cast<std::uint8_t>(values.size())};
  p.data.assign(len * values.size(), ' ');
  for (std::size_t i = 0; i < values.size(); ++i) {
    std::memcpy(p.data.data() + i * len, values[i].data(), std::min(len, values[i].size()));
  }
  p.description = std::move(description);
  return p;
}

const Group* Parameters::find_group(std::string_view group) const {
  for (const Group& g : groups) {
    if (same_name(g.name, group)) return &g;
  }
  return nullptr;
}

Group* Parameters::find_group(std::string_view group) {
  return const_cast<Group*>(static_cast<const Parameters*>(this)->find_group(group));
}

const Parameter* Parameters::find(std::string_view group, std::string_view name) const {
  const Group* g = find_group(group);
  if (!g) return nullptr;
  for (const Parameter& p : g->parameters) {
    if (same_name(p.name, name)) return &p;
  }
  return nullptr;
}

Parameter* Parameters::find(std::string_view group, std::string_view name) {
  return const_cast<Parameter*>(static_cast<const Parameters*>(this)->find(group, name));
}

void Parameters::set(std::string_view group, Parameter p) {
  Group* g = find_group(group);
  if (!g) {
    int id = 1;
    for (const Group& other : groups) id = std::max(id, other.id + 1);
    groups.push_back(Group{std::string(group), id, false, {}, {}, 0});
    g = &groups.back();
  }
  p.group_id = g->id;
  for (Parameter& old : g->parameters) {
    if (same_name(old.name, p.name)) {
      old = std::move(p);
      return;
    }
  }
  g->parameters.push_back(std::move(p));
}

Parameters Parameters::parse(std::string_view bytes, std::size_t start, const std::string& source) {
  return ParameterReader(bytes, source).read(start);
}

std::string Parameters::encode() {
  std::string out(4, '\0');
  const Processor pr = processor;
  auto put16 = [&](std::size_t at, std::int16_t v) { put_i16(pr, reinterpret_cast<unsigned char*>(&out[at]), v); };
  auto record = [&](const std::string& name, int signed_id, bool locked, const std::vector<unsigned char>& body,
                    bool last) {
    const std::size_t n = std::min<std::size_t>(name.size(), 127);
    out.push_back(static_cast<char>(locked ? -static_cast<int>(n) : static_cast<int>(n)));
    out.push_back(static_cast<char>(static_cast<std::int8_t>(signed_id)));
    out.append(name, 0, n);
    const std::size_t off_at = out.size();
    out.append(2, '\0');
    if (2 + body.size() > 32767) {
      throw DataError("C3D parameter " + detail::quote(name) + " is too large for a parameter record (" +
                      std::to_string(body.size()) + " bytes)");
    }
    out.append(reinterpret_cast<const char*>(body.data()), body.size());
    put16(off_at, last ? 0 : static_cast<std::int16_t>(2 + body.size()));
  };
  std::size_t total = 0;
  for (const Group& g : groups) total += 1 + g.parameters.size();
  std::size_t written = 0;
  for (const Group& g : groups) {
    std::vector<unsigned char> body;
    body.push_back(static_cast<unsigned char>(std::min<std::size_t>(g.description.size(), 255)));
    body.insert(body.end(), g.description.begin(), g.description.begin() + body[0]);
    record(g.name, -g.id, g.locked, body, ++written == total);
    for (const Parameter& p : g.parameters) {
      body.clear();
      body.push_back(static_cast<unsigned char>(static_cast<std::int8_t>(p.type)));
      body.push_back(static_cast<unsigned char>(p.dimensions.size()));
      body.insert(body.end(), p.dimensions.begin(), p.dimensions.end());
      body.insert(body.end(), p.data.begin(), p.data.end());
      const std::size_t dlen = std::min<std::size_t>(p.description.size(), 255);
      body.push_back(static_cast<unsigned char>(dlen));
      body.insert(body.end(), p.description.begin(), p.description.begin() + static_cast<std::ptrdiff_t>(dlen));
      record(p.name, g.id, p.locked, body, ++written == total);
    }
  }
  out.append(2, '\0');  // an explicit end
  const std::size_t nblocks = (out.size() + 511) / 512;
  out.resize(nblocks * 512, '\0');
  blocks = static_cast<std::uint8_t>(nblocks);
  out[0] = static_cast<char>(first_byte);
  out[1] = static_cast<char>(key);
  out[2] = static_cast<char>(blocks);
  out[3] = static_cast<char>(static_cast<std::uint8_t>(processor));
  return out;
}

}  // namespace ban::io::c3d
