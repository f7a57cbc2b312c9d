#pragma once
// `ferro identify LOG.csv`: the droplet's drag and force coefficient from a run's log (app/identify.hpp).

#include "command_list.hpp"

namespace ferro::app::cli {

void addIdentifyCommand(CLI::App& app, CommandList& commands);

}  // namespace ferro::app::cli
