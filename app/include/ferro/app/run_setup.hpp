#pragma once
// What `ferro sim` and `ferro rig` set up alike from a scenario around the rig loop: the
// interlocks that depend on the task (the droplet's reference and the dish), and the run's
// record of how it was made (summary.json's `budget` and `provenance`).

#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "ferro/app/controller_settings.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/hardware/rig_loop.hpp"

namespace ferro::app {

/// Throws InputError, naming `camera`, when a camera announces frames of another size
/// than the rig's camera (an empty size: it does not say, and frames are checked as they come).
void requireRigFrameSize(const cv::Size& announced, const std::string& camera, const Rig& rig);

/// The scenario's tracking-error limits and the dish's usable radius written into `loop`.
void applyScenarioInterlocks(const Scenario& scenario, hardware::RigLoopSettings& loop);

/// summary.json's `budget`: {mode, time_budget_ms, cold_time_budget_ms, transport_time_budget_ms}
/// and, for the virtual budget, the work costs it counts (work_cost_us, transport_work_cost_us).
nlohmann::json budgetJson(const ControllerSettings& settings);

/// How a run was asked for; the rest of `provenance` is read from the files it names.
struct ProvenanceInputs {
  /// The command line, as typed.
  std::string command;
  /// The controller settings file; empty for the built-in defaults.
  std::string settings_file;
};

/// summary.json's `provenance` as the run starts: ferro_version, command, scenario_file,
/// scenario_sha256, rig (the scenario's rig value), rig_sha256 (of the rig file or the
/// built-in rig's text), settings_file, settings_sha256 (of the file, or of the built-in
/// defaults' text), field_map (`analytic` or the calibrated map's file) and field_map_sha256,
/// budget, load_average_start. finishProvenance adds load_average_end.
nlohmann::json startProvenance(const Scenario& scenario, const ControllerSettings& settings,
                               const ProvenanceInputs& inputs);
void finishProvenance(nlohmann::json& provenance);

}  // namespace ferro::app
