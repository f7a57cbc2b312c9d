#pragma once
// `ferro check-rig`: the bring-up check of the coils' numbering and polarity (app/check_rig.hpp).

#include <CLI/CLI.hpp>

#include "sub_command.hpp"

namespace ferro::app::cli {

SubCommand addCheckRigCommand(CLI::App& app);

}  // namespace ferro::app::cli
