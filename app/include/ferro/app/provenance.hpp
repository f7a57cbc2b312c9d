#pragma once
// The small facts a result is traced back to: the program's version, content hashes of the
// files it read, the machine's load.

#include <string>

namespace ferro::app {

/// `git describe` of the source tree at build time, or the project version when it was built
/// outside git.
const char* ferroVersion();

/// SHA-256 of the bytes, in lower-case hex.
std::string sha256Hex(const std::string& bytes);
/// SHA-256 of a file's contents. Throws std::runtime_error naming the file when it cannot be read.
std::string fileSha256(const std::string& path);

/// The 1-minute load average (/proc/loadavg); NaN where it cannot be read.
double loadAverage1m();

}  // namespace ferro::app
