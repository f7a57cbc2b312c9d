#pragma once
// The sub-commands whose command-line wiring lives in a file of its own here (one
// add<Name>Command per file): each registers its options with CLI11 and the work to run when it
// is the sub-command given; main() runs that work inside its one error handler (bad input exits
// 2, a runtime fault 1).

#include <functional>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

namespace ferro::app::cli {

class CommandList {
 public:
  /// `run` returns the exit code; it may throw as every command's work does.
  void add(CLI::App* command, std::function<int()> run) { commands_.emplace_back(command, std::move(run)); }

  /// The work of the sub-command that was given, or an empty function when it is none of these.
  std::function<int()> parsed() const {
    for (const auto& [command, run] : commands_) {
      if (command->parsed()) return run;
    }
    return {};
  }

 private:
  std::vector<std::pair<CLI::App*, std::function<int()>>> commands_;
};

}  // namespace ferro::app::cli
