#pragma once
// Reading an input file whole, once its kind and size are known to be sane: a directory, a
// device such as /dev/zero, a FIFO or an oversized file is refused before a byte is read, and
// text must be valid UTF-8 (it ends up in JSON, CSV and messages).

#include <cstddef>
#include <string>

namespace ferro {

/// The file's contents. Throws ConfigError naming the file when it is not a readable regular
/// file of at most `max_bytes`, or is not valid UTF-8 (naming the line).
std::string readInputFile(const std::string& file, std::size_t max_bytes);

/// Throws ConfigError naming the file and the line when `contents` is not valid UTF-8 or holds
/// a control character other than tab, newline and carriage return.
void requireTextFile(const std::string& contents, const std::string& file);

/// Throws ConfigError(label, key, ...) when `text` is not valid UTF-8 or holds a control
/// character other than tab, newline and carriage return.
void requireCleanText(const std::string& text, const std::string& label, const std::string& key);

/// `text` for a message: quoted, control characters and invalid bytes escaped (\xNN), and cut
/// after bounds::kMaxQuotedChars with the full length said.
std::string quoteExcerpt(const std::string& text);

}  // namespace ferro
