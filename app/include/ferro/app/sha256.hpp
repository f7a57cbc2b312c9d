#pragma once
// Content hashes of the files a result was made from (summary.json's provenance), through
// OpenSSL. Its own file so that the scenario reader's fuzz target needs OpenSSL, not the build's
// version stamp.

#include <string>

namespace ferro::app {

/// SHA-256 of the bytes, in lower-case hex.
std::string sha256Hex(const std::string& bytes);
/// SHA-256 of a file's contents. Throws std::runtime_error naming the file when it cannot be read.
std::string fileSha256(const std::string& path);

}  // namespace ferro::app
