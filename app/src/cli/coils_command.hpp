#pragma once
// `ferro coils`: drive the coils by hand (app/coils_run.hpp).

#include <CLI/CLI.hpp>

#include "sub_command.hpp"

namespace ferro::app::cli {

SubCommand addCoilsCommand(CLI::App& app);

}  // namespace ferro::app::cli
