#pragma once
// `ferro dsp-emulator`: sim::DspEmulator on a pseudo-terminal until SIGINT, SIGTERM or
// SIGHUP. The terminal's path is the first line of output, so that a script can read it and
// pass it to `ferro rig --port`; a line of counts follows when it stops.

#include <cstdio>
#include <string>

#include "ferro/sim/dsp_emulator.hpp"

namespace ferro::app {

struct DspEmulatorOptions {
  sim::DspEmulatorSettings settings;
  /// Every command applied, as CSV (t_s, seq, enable, i1_ma .. i5_ma), flushed per line;
  /// empty for none.
  std::string command_log;
};

/// Serves until a stop signal; returns the exit code (0). Throws InputError for a log path
/// that cannot be written, std::invalid_argument for settings that cannot work (a caller's
/// bug: the command line checks them), std::runtime_error without a pseudo-terminal.
int serveDspEmulator(const DspEmulatorOptions& options, std::FILE* out);

}  // namespace ferro::app
