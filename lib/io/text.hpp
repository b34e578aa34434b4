// Private helpers shared by the text readers in lib/io: whole-file reading with a size limit,
// a line cursor that tracks 1-based line numbers (LF, CRLF and CR line ends), and fast number parsing
// (std::from_chars, no streams, no locale). Not installed.
#pragma once

#include <cstddef>
#include <fstream>
#include <istream>
#include <string>

#include "ban/motion.hpp"
#include <string_view>
#include <vector>

namespace ban::io::detail {

// Documented in docs/formats.md ("Limits").
inline constexpr std::size_t kMaxLineBytes = std::size_t{1} << 20;  // 1 MiB
inline constexpr std::size_t kMaxFileBytes = std::size_t{2} << 30;  // 2 GiB
inline constexpr std::size_t kMaxJoints = 1024;
inline constexpr std::size_t kMaxFrames = 10'000'000;
inline constexpr std::size_t kMaxDepth = 256;
inline constexpr std::size_t kMaxFrameJointValues = std::size_t{200'000'000};  // frames * joints

// Whole file / stream as bytes. IoError when unreadable, LimitError beyond kMaxFileBytes.
std::string read_file_bytes(const std::string& path);
std::string read_stream_bytes(std::istream& in, const std::string& source);
// A file opened for reading, with the checks read_file_bytes makes first: IoError for a
// directory or an unreadable path, LimitError for a regular file beyond kMaxFileBytes. `size` is
// the regular file's size in bytes (0 for pipes and devices).
std::ifstream open_for_reading(const std::string& path, std::size_t& size);

// Where the line starting at `p` ends: the offset of its first '\n' or '\r', or `n` if none.
std::size_t line_end(const char* p, std::size_t n) noexcept;

// Iterates the lines of a buffer. A leading UTF-8 byte-order mark is skipped. A line ends at
// "\r\n", "\n" or a lone "\r" (CRLF, LF and CR-only "classic Mac" files, also mixed in one
// file); the ending is not part of the line. LimitError when a line exceeds kMaxLineBytes.
class LineCursor {
 public:
  LineCursor(std::string_view text, const std::string& source) : text_(text), source_(source) {}
  // False at end of input. `line` is valid until the buffer dies.
  bool next(std::string_view& line);
  std::size_t line_number() const noexcept { return line_no_; }
  const std::string& source() const noexcept { return source_; }
  bool at_end() const noexcept { return pos_ >= text_.size(); }

 private:
  std::string_view text_;
  const std::string& source_;
  std::size_t pos_ = 0;
  std::size_t line_no_ = 0;
};

// The lines of a stream, read through one reused buffer of kChunkBytes (grown for a longer line),
// so that a large file is never held whole: the same line rules, byte-order mark and limits as
// LineCursor, and LimitError once the stream passes kMaxFileBytes. For readers that use each
// line before asking for the next (CSV); the whole-file buffer's page faults were a fifth of
// `ban info`'s time on an 11 MB CSV. 64 KiB: below malloc's mmap threshold, so that parsing many
// small inputs reuses the memory (a 1 MiB buffer made the CSV fuzzer 27x slower).
class StreamLines {
 public:
  static constexpr std::size_t kChunkBytes = std::size_t{1} << 16;
  StreamLines(std::istream& in, const std::string& source);
  // False at end of input. `line` is valid until the next call.
  bool next(std::string_view& line);
  std::size_t line_number() const noexcept { return line_no_; }
  const std::string& source() const noexcept { return source_; }
  std::size_t bytes_read() const noexcept { return total_; }

 private:
  void fill();  // keeps the unread bytes, reads more behind them; sets eof_ when none came
  void skip_byte_order_mark();
  void emit(std::size_t end, std::string_view& line);

  std::istream& in_;
  const std::string& source_;
  std::string buf_;
  std::size_t pos_ = 0, end_ = 0;  // unread bytes: buf_[pos_, end_)
  std::size_t line_no_ = 0, total_ = 0;
  bool eof_ = false, started_ = false;
};

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }
std::string_view trim(std::string_view s);
// Splits a line at every `sep` (no quoting); cells are trimmed. `out` is cleared first.
void split_at(std::string_view line, char sep, std::vector<std::string_view>& out);
// Appends the shortest text that reads back to exactly v (std::to_chars).
void append_double(std::string& out, double v);
// Splits on runs of blanks (spaces/tabs).
void split_blanks(std::string_view s, std::vector<std::string_view>& out);
// Next blank-separated token from `s` (advanced past it); empty when none left.
std::string_view next_token(std::string_view& s);

// Parses the whole of `text` as a double (optional leading '+'). False on anything else,
// including trailing characters. inf/nan spellings parse (callers decide whether to accept).
bool parse_double(std::string_view text, double& value);
bool parse_long(std::string_view text, long& value);

// True when `s` is well-formed UTF-8 (no overlong forms, surrogates or code points > U+10FFFF).
bool is_utf8(std::string_view s);
// `name` (a joint / bone name) as UTF-8 text: unchanged when it is well-formed UTF-8, else read
// as Latin-1 (each byte is the code point of that value), so names that go into JSON model files
// and messages are always valid text. Never fails.
std::string utf8_name(std::string_view name);

std::string lower(std::string_view s);
bool iequals(std::string_view a, std::string_view b);
// A length unit as marker files spell it (mm, millimeters, cm, m, metres, in, inches, ...; case and
// edge blanks ignored). False for anything else.
bool parse_unit_name(std::string_view text, Unit& unit);

// For messages: the token in quotes, shortened if long.
std::string quote(std::string_view token);

}  // namespace ban::io::detail
