#pragma once
// One sub-command of `ferro`: its CLI11 sub-app, and what it does once its arguments are
// parsed. Each is made by its own registration function (commands.hpp), which owns the
// arguments' storage through the run function.

#include <functional>

#include <CLI/CLI.hpp>

namespace ferro::cli {

struct Command {
  CLI::App* app = nullptr;
  /// Returns the exit code; may throw (run it through runCommand).
  std::function<int()> run;
};

}  // namespace ferro::cli
