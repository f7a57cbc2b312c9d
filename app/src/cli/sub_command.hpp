#pragma once
// A sub-command of `ferro` as its registration function leaves it: the CLI11 node (parsed when
// the command line chose it) and what runs it afterwards.

#include <functional>

#include <CLI/CLI.hpp>

namespace ferro::app::cli {

struct SubCommand {
  CLI::App* cli = nullptr;
  /// Runs it once the command line is parsed; returns the exit code. Input errors throw
  /// (ConfigError, std::invalid_argument: exit 2), runtime faults too (exit 1).
  std::function<int()> run;

  bool chosen() const { return cli->parsed(); }
};

}  // namespace ferro::app::cli
