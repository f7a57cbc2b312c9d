#include "ferro/model/input_file.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>

#include <fmt/format.h>

#include <sys/stat.h>

#include "ferro/model/config_error.hpp"
#include "ferro/model/input_bounds.hpp"

namespace ferro {
namespace {

/// Length of the valid UTF-8 sequence at `i`, or 0 when the bytes there are not one
/// (overlong forms, surrogates and code points past U+10FFFF are invalid).
std::size_t utf8Length(const std::string& s, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = byte(i);
  if (c < 0x80) return 1;
  std::size_t n = 0;
  unsigned int lowest_second = 0x80, highest_second = 0xBF;
  if (c >= 0xC2 && c <= 0xDF) {
    n = 2;
  } else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    if (c == 0xE0) lowest_second = 0xA0;
    if (c == 0xED) highest_second = 0x9F;
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    if (c == 0xF0) lowest_second = 0x90;
    if (c == 0xF4) highest_second = 0x8F;
  } else {
    return 0;
  }
  if (i + n > s.size()) return 0;
  if (byte(i + 1) < lowest_second || byte(i + 1) > highest_second) return 0;
  for (std::size_t k = 2; k < n; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
  }
  return n;
}

bool isControl(unsigned char c) { return (c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7F; }

/// Where the first bad byte is, or npos.
std::size_t firstBadByte(const std::string& text) {
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t n = utf8Length(text, i);
    if (n == 0 || (n == 1 && isControl(static_cast<unsigned char>(text[i])))) return i;
    i += n;
  }
  return std::string::npos;
}

std::string hexByte(unsigned char c) { return fmt::format("\\x{:02X}", c); }

}  // namespace

std::string readInputFile(const std::string& file, std::size_t max_bytes) {
  struct stat info {};
  if (::stat(file.c_str(), &info) != 0) {
    throw ConfigError(file, "", std::string("cannot open the file: ") + std::strerror(errno));
  }
  if (S_ISDIR(info.st_mode)) throw ConfigError(file, "", "is a directory; expected a file");
  if (!S_ISREG(info.st_mode)) throw ConfigError(file, "", "is not a regular file (a device, FIFO or socket)");
  if (static_cast<unsigned long long>(info.st_size) > max_bytes) {
    throw ConfigError(file, "", fmt::format("is {} bytes; at most {} are accepted", info.st_size, max_bytes));
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) throw ConfigError(file, "", std::string("cannot open the file: ") + std::strerror(errno));
  // Read at most one chunk past the bound: files in /proc and /sys say size 0 and can be
  // endless, and any file may grow after the stat.
  std::string contents;
  char chunk[1 << 16];
  while (contents.size() <= max_bytes && in.read(chunk, sizeof chunk).gcount() > 0) {
    contents.append(chunk, static_cast<std::size_t>(in.gcount()));
  }
  if (in.bad()) throw ConfigError(file, "", std::string("cannot read the file: ") + std::strerror(errno));
  if (contents.size() > max_bytes) {
    throw ConfigError(file, "", fmt::format("is over {} bytes, the most accepted", max_bytes));
  }
  requireTextFile(contents, file);
  return contents;
}

void requireTextFile(const std::string& contents, const std::string& file) {
  const std::size_t bad = firstBadByte(contents);
  if (bad == std::string::npos) return;
  const long line =
      1 + static_cast<long>(std::count(contents.begin(), contents.begin() + static_cast<long>(bad), '\n'));
  throw ConfigError(file, "",
                    fmt::format("line {}: byte {} is not UTF-8 text (or is a control character)", line,
                                hexByte(static_cast<unsigned char>(contents[bad]))));
}

void requireCleanText(const std::string& text, const std::string& label, const std::string& key) {
  const std::size_t bad = firstBadByte(text);
  if (bad == std::string::npos) return;
  throw ConfigError(label, key,
                    fmt::format("byte {} at position {} is not UTF-8 text (or is a control character)",
                                hexByte(static_cast<unsigned char>(text[bad])), bad));
}

std::string quoteExcerpt(const std::string& text) {
  std::string shown = "'";
  std::size_t chars = 0;
  std::size_t i = 0;
  while (i < text.size() && chars < bounds::kMaxQuotedChars) {
    const std::size_t n = utf8Length(text, i);
    if (n == 0 || (n == 1 && isControl(static_cast<unsigned char>(text[i])))) {
      shown += hexByte(static_cast<unsigned char>(text[i]));
      i += 1;
    } else {
      shown.append(text, i, n);
      i += n;
    }
    ++chars;
  }
  shown += "'";
  if (i < text.size()) shown += fmt::format("... ({} bytes in all)", text.size());
  return shown;
}

}  // namespace ferro
