#include "text.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "ban/error.hpp"

namespace ban::io::detail {

std::ifstream open_for_reading(const std::string& path, std::size_t& size) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (std::filesystem::is_directory(status)) throw IoError("is a directory, not a file", path);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError("cannot open file for reading", path);
  size = 0;
  // Pipes and devices have no size: they are read as streams (still bounded).
  if (!std::filesystem::is_regular_file(status)) return in;
  in.seekg(0, std::ios::end);
  const std::streamoff end = in.tellg();
  in.seekg(0, std::ios::beg);
  if (end < 0) return in;
  if (static_cast<std::size_t>(end) > kMaxFileBytes) throw LimitError("file is larger than the 2 GiB limit", path);
  size = static_cast<std::size_t>(end);
  return in;
}

std::string read_file_bytes(const std::string& path) {
  std::size_t size = 0;
  std::ifstream in = open_for_reading(path, size);
  if (size == 0) return read_stream_bytes(in, path);
  std::string bytes(size, '\0');
  if (!in.read(bytes.data(), static_cast<std::streamsize>(size))) throw IoError("read failed", path);
  return bytes;
}

std::string read_stream_bytes(std::istream& in, const std::string& source) {
  std::string bytes;
  char buf[1 << 16];
  while (in) {
    in.read(buf, sizeof buf);
    const std::streamsize n = in.gcount();
    if (n <= 0) break;
    if (bytes.size() + static_cast<std::size_t>(n) > kMaxFileBytes) {
      throw LimitError("input is larger than the 2 GiB limit", source);
    }
    bytes.append(buf, static_cast<std::size_t>(n));
  }
  if (in.bad()) throw IoError("read failed", source);
  return bytes;
}

std::size_t line_end(const char* p, std::size_t n) noexcept {
  const void* lf = std::memchr(p, '\n', n);
  const std::size_t nl = lf ? static_cast<std::size_t>(static_cast<const char*>(lf) - p) : n;
  const void* cr = std::memchr(p, '\r', nl);
  return cr ? static_cast<std::size_t>(static_cast<const char*>(cr) - p) : nl;
}

bool LineCursor::next(std::string_view& line) {
  if (pos_ == 0 && text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;
  if (pos_ >= text_.size()) return false;
  // A line ends at "\r\n", "\n" or a lone "\r", whichever comes first.
  const std::size_t end = pos_ + line_end(text_.data() + pos_, text_.size() - pos_);
  ++line_no_;
  if (end - pos_ > kMaxLineBytes) {
    throw LimitError("line is longer than the 1 MiB limit", source_, line_no_);
  }
  line = text_.substr(pos_, end - pos_);
  pos_ = end + 1;
  if (end < text_.size() && text_[end] == '\r' && pos_ < text_.size() && text_[pos_] == '\n') ++pos_;
  return true;
}

StreamLines::StreamLines(std::istream& in, const std::string& source)
    : in_(in), source_(source), buf_(kChunkBytes, '\0') {}

void StreamLines::fill() {
  if (pos_ > 0) {
    std::memmove(buf_.data(), buf_.data() + pos_, end_ - pos_);
    end_ -= pos_;
    pos_ = 0;
  }
  if (end_ == buf_.size()) buf_.resize(buf_.size() * 2);
  in_.read(buf_.data() + end_, static_cast<std::streamsize>(buf_.size() - end_));
  const auto got = static_cast<std::size_t>(in_.gcount());
  if (in_.bad()) throw IoError("read failed", source_);
  end_ += got;
  total_ += got;
  if (total_ > kMaxFileBytes) throw LimitError("input is larger than the 2 GiB limit", source_);
  if (got == 0) eof_ = true;
}

void StreamLines::skip_byte_order_mark() {
  started_ = true;
  while (!eof_ && end_ < 3) fill();
  if (std::string_view(buf_.data(), end_).substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;
}

// Hands out buf_[pos_, end) as the next line and steps over its ending.
void StreamLines::emit(std::size_t end, std::string_view& line) {
  ++line_no_;
  if (end - pos_ > kMaxLineBytes) throw LimitError("line is longer than the 1 MiB limit", source_, line_no_);
  line = std::string_view(buf_.data() + pos_, end - pos_);
  pos_ = end + 1;
  if (end < end_ && buf_[end] == '\r' && pos_ < end_ && buf_[pos_] == '\n') ++pos_;
  pos_ = std::min(pos_, end_);
}

bool StreamLines::next(std::string_view& line) {
  if (!started_) skip_byte_order_mark();
  while (true) {
    const std::size_t end = pos_ + line_end(buf_.data() + pos_, end_ - pos_);
    // A '\r' that ends the buffer may be the first half of "\r\n": read on before deciding.
    const bool open = end == end_ || (buf_[end] == '\r' && end + 1 == end_);
    if (!open || (eof_ && pos_ < end_)) {
      emit(end, line);
      return true;
    }
    if (eof_) return false;
    if (end - pos_ > kMaxLineBytes) {
      throw LimitError("line is longer than the 1 MiB limit", source_, line_no_ + 1);
    }
    fill();
  }
}

bool is_utf8(std::string_view s) {
  std::size_t i = 0;
  const std::size_t n = s.size();
  while (i < n) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t len = 0;
    std::uint32_t cp = 0, min = 0;
    if ((c & 0xE0) == 0xC0) {
      len = 2;
      cp = c & 0x1F;
      min = 0x80;
    } else if ((c & 0xF0) == 0xE0) {
      len = 3;
      cp = c & 0x0F;
      min = 0x800;
    } else if ((c & 0xF8) == 0xF0) {
      len = 4;
      cp = c & 0x07;
      min = 0x10000;
    } else
      return false;
    if (n - i < len) return false;
    for (std::size_t k = 1; k < len; ++k) {
      const auto d = static_cast<unsigned char>(s[i + k]);
      if ((d & 0xC0) != 0x80) return false;
      cp = (cp << 6) | (d & 0x3F);
    }
    if (cp < min || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return false;
    i += len;
  }
  return true;
}

std::string utf8_name(std::string_view name) {
  if (is_utf8(name)) return std::string(name);
  std::string out;
  out.reserve(name.size() * 2);
  for (char c : name) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x80) {
      out += c;
    } else {  // Latin-1 byte = code point U+0080..U+00FF, two UTF-8 bytes
      out += static_cast<char>(0xC0 | (u >> 6));
      out += static_cast<char>(0x80 | (u & 0x3F));
    }
  }
  return out;
}

std::string_view trim(std::string_view s) {
  std::size_t b = 0;
  while (b < s.size() && is_space(s[b])) ++b;
  std::size_t e = s.size();
  while (e > b && is_space(s[e - 1])) --e;
  return s.substr(b, e - b);
}

void split_blanks(std::string_view s, std::vector<std::string_view>& out) {
  out.clear();
  for (std::string_view t = next_token(s); !t.empty(); t = next_token(s)) out.push_back(t);
}

std::string_view next_token(std::string_view& s) {
  std::size_t b = 0;
  while (b < s.size() && is_space(s[b])) ++b;
  std::size_t e = b;
  while (e < s.size() && !is_space(s[e])) ++e;
  std::string_view tok = s.substr(b, e - b);
  s.remove_prefix(e);
  return tok;
}

bool parse_double(std::string_view text, double& value) {
  // from_chars refuses a leading '+'; accept one, but not "+-1".
  if (!text.empty() && text.front() == '+') {
    text.remove_prefix(1);
    if (!text.empty() && text.front() == '-') return false;
  }
  if (text.empty()) return false;
  const char* first = text.data();
  const char* last = first + text.size();
  auto [ptr, ec] = std::from_chars(first, last, value, std::chars_format::general);
  if (ec == std::errc::result_out_of_range) return false;  // e.g. 1e999
  return ec == std::errc() && ptr == last;
}

bool parse_long(std::string_view text, long& value) {
  if (!text.empty() && text.front() == '+') {
    text.remove_prefix(1);
    if (!text.empty() && text.front() == '-') return false;
  }
  if (text.empty()) return false;
  const char* last = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), last, value);
  return ec == std::errc() && ptr == last;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool parse_unit_name(std::string_view text, Unit& unit) {
  const std::string u = lower(trim(text));
  if (u == "mm" || u == "millimeters" || u == "millimetres")
    unit = Unit::Millimetre;
  else if (u == "cm" || u == "centimeters" || u == "centimetres")
    unit = Unit::Centimetre;
  else if (u == "m" || u == "meters" || u == "metres")
    unit = Unit::Metre;
  else if (u == "in" || u == "inch" || u == "inches")
    unit = Unit::Inch;
  else
    return false;
  return true;
}

bool iequals(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) != std::tolower(static_cast<unsigned char>(b[i]))) return false;
  }
  return true;
}

std::string quote(std::string_view token) {
  constexpr std::size_t kMax = 60;
  const bool cut = token.size() > kMax;
  if (cut) {
    token = token.substr(0, kMax);
    // Do not cut a UTF-8 sequence in half.
    while (!token.empty() && (static_cast<unsigned char>(token.back()) & 0xC0) == 0x80) token.remove_suffix(1);
    if (!token.empty() && static_cast<unsigned char>(token.back()) >= 0xC0) token.remove_suffix(1);
  }
  // Control characters and bytes that are not UTF-8 are shown as \xNN, so that messages are text.
  const bool text = is_utf8(token);
  std::string out = "'";
  for (char c : token) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f || (u >= 0x80 && !text)) {
      static const char kDigits[] = "0123456789abcdef";
      out += "\\x";
      out += kDigits[u >> 4];
      out += kDigits[u & 15];
    } else {
      out += c;
    }
  }
  out += cut ? "...'" : "'";
  return out;
}

void split_at(std::string_view line, char sep, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t at = line.find(sep, start);
    if (at == std::string_view::npos) {
      out.push_back(trim(line.substr(start)));
      return;
    }
    out.push_back(trim(line.substr(start, at - start)));
    start = at + 1;
  }
}

void append_double(std::string& out, double v) {
  char buf[64];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  if (ec != std::errc()) throw InternalError("to_chars failed");
  out.append(buf, ptr);
}

}  // namespace ban::io::detail
