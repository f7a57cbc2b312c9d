#pragma once
// `--console [HOST:]PORT` and `--console-token TOKEN` on `ferro sim` and `ferro rig`, and
// `--realtime` on `ferro sim`.

#include <CLI/CLI.hpp>

#include "ferro/app/console_session.hpp"

namespace ferro::cli {

void addConsoleOptions(CLI::App* command, app::ConsoleOptions& options);
void addRealtimeOption(CLI::App* command, bool& realtime);

}  // namespace ferro::cli
