#pragma once
// The small facts a result is traced back to: the program's version and the machine's load
// (the content hashes of the files it read are in sha256.hpp).

namespace ferro::app {

/// `git describe` of the source tree at build time, or the project version when it was built
/// outside git.
const char* ferroVersion();

/// The 1-minute load average (/proc/loadavg); NaN where it cannot be read.
double loadAverage1m();

}  // namespace ferro::app
