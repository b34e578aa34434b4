#include "ban/train/checkpoint_file.hpp"

#include <cstring>
#include <filesystem>
#include <fstream>

#include "ban/error.hpp"
#include "ban/util/atomic_file.hpp"

namespace ban {

namespace {

constexpr char kMagic[8] = {'B', 'A', 'N', 'C', 'K', 'P', 'T', '\0'};

void put_u32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
void put_u64(std::string& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

class Reader {
 public:
  Reader(std::string_view bytes, const std::string& source) : bytes_(bytes), source_(source) {}
  std::uint64_t get(int width, const char* what) {
    need(static_cast<std::size_t>(width), what);
    std::uint64_t v = 0;
    for (int i = 0; i < width; ++i)
      v |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes_[pos_ + static_cast<std::size_t>(i)]))
           << (8 * i);
    pos_ += static_cast<std::size_t>(width);
    return v;
  }
  std::string_view take(std::size_t n, const char* what) {
    need(n, what);
    std::string_view s = bytes_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  std::size_t pos() const { return pos_; }
  std::size_t left() const { return bytes_.size() - pos_; }

 private:
  void need(std::size_t n, const char* what) {
    if (n > left()) throw CheckpointError(std::string("model file is truncated (while reading ") + what + ")", source_);
  }
  std::string_view bytes_;
  const std::string& source_;
  std::size_t pos_ = 0;
};

// The header's format version and section count, as both readers check them.
void check_version(std::uint64_t version, const std::string& source) {
  if (version == kCheckpointFormatVersion) return;
  throw CheckpointError("model file format version " + std::to_string(version) +
                            " is not supported (this libban reads version " + std::to_string(kCheckpointFormatVersion) +
                            ")",
                        source);
}
void check_section_count(std::uint64_t count, const std::string& source) {
  if (count > kCheckpointMaxSections) throw CheckpointError("model file declares too many sections", source);
}

}  // namespace

void CheckpointSections::set(const std::string& name, std::string payload) {
  for (auto& [n, p] : sections_) {
    if (n == name) {
      p = std::move(payload);
      return;
    }
  }
  sections_.emplace_back(name, std::move(payload));
}

const std::string* CheckpointSections::find(std::string_view name) const {
  for (const auto& [n, p] : sections_)
    if (n == name) return &p;
  return nullptr;
}

const std::string& CheckpointSections::at(std::string_view name, const std::string& source) const {
  if (const std::string* p = find(name)) return *p;
  throw CheckpointError("model file has no '" + std::string(name) + "' section", source);
}

std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t state) noexcept {
  for (unsigned char c : bytes) {
    state ^= c;
    state *= 1099511628211ULL;
  }
  return state;
}

std::string serialize_checkpoint(const CheckpointSections& sections) {
  if (sections.all().size() > kCheckpointMaxSections) throw ArgumentError("too many checkpoint sections");
  std::string out(kMagic, sizeof kMagic);
  put_u32(out, kCheckpointFormatVersion);
  put_u32(out, static_cast<std::uint32_t>(sections.all().size()));
  for (const auto& [name, payload] : sections.all()) {
    put_u32(out, static_cast<std::uint32_t>(name.size()));
    out += name;
    put_u64(out, payload.size());
    out += payload;
  }
  put_u64(out, fnv1a64(out));
  return out;
}

CheckpointSections parse_checkpoint(std::string_view bytes, const std::string& source) {
  if (bytes.size() > kCheckpointMaxBytes) throw CheckpointError("model file is implausibly large", source);
  if (bytes.size() < sizeof kMagic || std::memcmp(bytes.data(), kMagic, sizeof kMagic) != 0) {
    throw CheckpointError("not a libban model file (bad magic bytes)", source);
  }
  if (bytes.size() < sizeof kMagic + 16) throw CheckpointError("model file is truncated", source);
  // Verify the checksum first, so every later complaint is about a file that is intact.
  const std::string_view body = bytes.substr(0, bytes.size() - 8);
  Reader tail(bytes.substr(bytes.size() - 8), source);
  const std::uint64_t stored = tail.get(8, "checksum");
  Reader r(body, source);
  r.take(sizeof kMagic, "magic");
  const auto version = static_cast<std::uint32_t>(r.get(4, "format version"));
  if (fnv1a64(body) != stored) {
    throw CheckpointError("model file is corrupt or truncated (checksum mismatch)", source);
  }
  check_version(version, source);
  const std::uint64_t count = r.get(4, "section count");
  check_section_count(count, source);
  CheckpointSections out;
  for (std::uint64_t i = 0; i < count; ++i) {
    const std::uint64_t name_len = r.get(4, "section name length");
    if (name_len == 0 || name_len > 256) throw CheckpointError("model file has a malformed section name", source);
    std::string name(r.take(static_cast<std::size_t>(name_len), "section name"));
    const std::uint64_t size = r.get(8, "section length");
    if (size > r.left()) throw CheckpointError("model file is truncated (section '" + name + "')", source);
    if (out.find(name)) throw CheckpointError("model file repeats section '" + name + "'", source);
    out.set(name, std::string(r.take(static_cast<std::size_t>(size), "section payload")));
  }
  if (r.left() != 0) throw CheckpointError("model file has trailing bytes after its sections", source);
  return out;
}

void write_checkpoint_file(const std::string& path, const CheckpointSections& sections) {
  write_file_atomic(path, serialize_checkpoint(sections));
}

CheckpointSections read_checkpoint_file(const std::string& path) {
  return parse_checkpoint(read_file(path, kCheckpointMaxBytes), path);
}

namespace {

// The header fields and section headers of a model file read in order from a stream, each
// checked against the file's size (payloads end 8 bytes before it, at the checksum).
class SectionStream {
 public:
  SectionStream(const std::string& path) : in_(path, std::ios::binary), path_(path) {
    std::error_code ec;
    if (!in_) throw IoError("cannot open the model file", path);
    total_ = std::filesystem::file_size(path, ec);
    if (ec) throw IoError("cannot read the model file's size", path);
    if (total_ > kCheckpointMaxBytes) throw CheckpointError("model file is implausibly large", path);
  }
  std::string bytes(std::uint64_t n, const char* what) {
    require(n, what);
    std::string b(static_cast<std::size_t>(n), '\0');
    if (!in_.read(b.data(), static_cast<std::streamsize>(n))) throw truncated(what);
    pos_ += n;
    return b;
  }
  std::uint64_t number(int width, const char* what) {
    const std::string b = bytes(static_cast<std::uint64_t>(width), what);
    return Reader(b, path_).get(width, what);
  }
  void skip(std::uint64_t n, const char* what) {
    require(n, what);
    in_.seekg(static_cast<std::streamoff>(n), std::ios::cur);
    pos_ += n;
  }

 private:
  // n more bytes must fit before the checksum.
  void require(std::uint64_t n, const char* what) const {
    if (n > total_ || pos_ + n + 8 > total_) throw truncated(what);
  }
  CheckpointError truncated(const char* what) const {
    return CheckpointError(std::string("model file is truncated (while reading ") + what + ")", path_);
  }
  std::ifstream in_;
  const std::string& path_;
  std::uint64_t total_ = 0, pos_ = 0;
};

}  // namespace

std::string read_checkpoint_section(const std::string& path, std::string_view wanted) {
  SectionStream in(path);
  if (in.bytes(sizeof kMagic, "magic") != std::string_view(kMagic, sizeof kMagic))
    throw CheckpointError("not a libban model file (bad magic bytes)", path);
  const std::uint64_t version = in.number(4, "format version");
  check_version(version, path);
  const std::uint64_t count = in.number(4, "section count");
  check_section_count(count, path);
  for (std::uint64_t i = 0; i < count; ++i) {
    const std::uint64_t name_len = in.number(4, "section name length");
    if (name_len == 0 || name_len > 256) throw CheckpointError("model file has a malformed section name", path);
    const std::string name = in.bytes(name_len, "section name");
    const std::uint64_t size = in.number(8, "section length");
    if (name == wanted) return in.bytes(size, "section payload");
    in.skip(size, "section payload");
  }
  throw CheckpointError("model file has no '" + std::string(wanted) + "' section", path);
}

}  // namespace ban
