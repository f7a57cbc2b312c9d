// ferro: the command-line program (design §8). Each sub-command is registered by its own
// function in cli/; this file parses, picks the one asked for and applies the exit-code policy
// (cli/run_command.hpp): bad input exits 2 with one message naming the file, key and what was
// expected; runtime faults exit 1; a broken precondition is an internal error, not bad input.

#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "cli/run_command.hpp"
#include "ferro/app/provenance.hpp"
#include "ferro/hardware/video_camera.hpp"

namespace {

/// The command line as typed, for summary.json's provenance.
std::string commandLine(int argc, char** argv) {
  std::string line = "ferro";
  for (int i = 1; i < argc; ++i) line += std::string(" ") + argv[i];
  return line;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ferro::cli;
  ferro::hardware::quietVideoLibraries();
  CLI::App app{"ferro: control of a ferrofluid droplet robot with five planar electromagnets"};
  app.require_subcommand(1);
  app.set_version_flag("--version", ferro::app::ferroVersion(), "Print the version (git describe at build time)");

  const std::string command_line = commandLine(argc, argv);
  const std::vector<Command> commands{addSimCommand(app, command_line),
                                      addTrackCommand(app),
                                      addCalibrateCommand(app),
                                      addMeasureFieldCommand(app),
                                      addRigCommand(app, command_line),
                                      addDspEmulatorCommand(app),
                                      addBenchCommand(app),
                                      addStudyCommand(app, command_line),
                                      addCalibrateCameraCommand(app),
                                      addIdentifyCommand(app),
                                      addCoilsCommand(app),
                                      addCheckRigCommand(app)};
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }
  for (const Command& command : commands) {
    if (command.app->parsed()) return runCommand(command.run, std::cerr);
  }
  return kExitBadInput;
}
