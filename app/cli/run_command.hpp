#pragma once
// The exception policy at the top of `ferro` (docs/architecture.md, "Errors"): what a
// sub-command throws becomes one line on the error stream and an exit code.

#include <functional>
#include <iosfwd>

namespace ferro::cli {

/// Runs `command` and returns its exit code. When it throws: an InputError (bad file, key,
/// value or argument) exits kExitBadInput with its message; a std::logic_error (a broken
/// precondition inside Ferro: std::invalid_argument, std::out_of_range, ...) is a bug, said
/// as "internal error" and exits kExitRuntimeFault; any other exception is a runtime fault
/// and exits kExitRuntimeFault. Each message is one line on `errors`, after "ferro: ".
int runCommand(const std::function<int()>& command, std::ostream& errors);

}  // namespace ferro::cli
