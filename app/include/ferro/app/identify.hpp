#pragma once
// `ferro identify LOG.csv --rig RIG --out RIG_OUT.yaml [--report REPORT.json]`: fits the droplet's
// drag k_d and force coefficient k to the motion a run's log.csv shows under the currents it
// sent (model/motion_fit.hpp; docs/calibration.md "Identifying the droplet"), reports the fit,
// its uncertainty and residual, and writes the rig file with them.

#include <ostream>
#include <string>

#include <nlohmann/json.hpp>

#include "ferro/model/motion_fit.hpp"

namespace ferro::app {

struct IdentifyOptions {
  std::string log;
  /// The rig the log was made on: its field map, the droplet's mass, and the base of the output.
  std::string rig = "paper";
  /// The rig file to write; empty for none (the fit is only reported).
  std::string out;
  std::string report;
  /// Only the log's rows from this time on [s] (a run's start-up, before the droplet settles).
  double from_s = 0.0;
  MotionFitSettings fit;
  /// A time constant known worse than this (relative) does not separate k_d from k: the rig's
  /// k_d is kept and k set to the fitted k / k_d times it.
  double max_time_constant_error = 0.1;
};

/// Runs the fit, prints it to `out`, writes the rig file and report when asked; returns the
/// report. Throws ConfigError / std::invalid_argument for bad input (nothing written), and
/// std::runtime_error when the fitted k is beyond what any susceptibility gives.
nlohmann::json identify(const IdentifyOptions& options, std::ostream& out);

}  // namespace ferro::app
