#pragma once
// Asking the operator before the real coils are driven (`ferro rig` without --dry-run or --yes).

#include <string>

namespace ferro::cli {

/// Asks on the terminal, as `command`, whether to `what`; true only when the answer is "yes".
/// Throws InputError (exit 2) when standard input is not a terminal, naming `bypass`: nobody is
/// there to answer, and a script that drives coils has to say so.
bool confirmOnTerminal(const std::string& command, const std::string& what, const std::string& bypass);

}  // namespace ferro::cli
