#pragma once
// The registration function of each sub-command (design §8), one file each: it adds the
// sub-command with its options, defaults and help to `app` and returns it with its run
// function. `command_line` is the command line as typed, for summary.json's provenance; it
// must outlive the returned command.

#include <string>

#include "cli/command.hpp"

namespace ferro::cli {

Command addSimCommand(CLI::App& app, const std::string& command_line);
Command addTrackCommand(CLI::App& app);
Command addCalibrateCommand(CLI::App& app);
Command addMeasureFieldCommand(CLI::App& app);
Command addRigCommand(CLI::App& app, const std::string& command_line);
Command addDspEmulatorCommand(CLI::App& app);
Command addBenchCommand(CLI::App& app);
Command addStudyCommand(CLI::App& app, const std::string& command_line);
Command addCalibrateCameraCommand(CLI::App& app);
Command addIdentifyCommand(CLI::App& app);

}  // namespace ferro::cli
