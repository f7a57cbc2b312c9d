#pragma once
// `ferro`'s exit codes (design §3): 0 done, 1 a runtime fault (or a bug: an internal error),
// 2 bad input (a file, key, value or argument), before any work.

namespace ferro::cli {

constexpr int kExitOk = 0;
constexpr int kExitRuntimeFault = 1;
constexpr int kExitBadInput = 2;

}  // namespace ferro::cli
