#pragma once
// The closed loop on the simulated rig at the rig's cycle: plant -> measurement (camera noise
// and latency) -> controller -> currents. Writes DIR/log.csv every cycle and DIR/summary.json.

#include <string>

#include <nlohmann/json.hpp>

#include "ferro/app/controller_settings.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/mpc/controller.hpp"

namespace ferro::app {

struct SimulationOptions {
  std::string controller = "pid";
  ControllerSettings settings;
  /// Output directory; created when missing.
  std::string out_dir;
};

/// Runs the scenario to its end; returns the summary (also written to out_dir/summary.json).
nlohmann::json runSimulation(const Scenario& scenario, const SimulationOptions& options);

}  // namespace ferro::app
