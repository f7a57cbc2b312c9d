#pragma once
// The closed loop on the simulated rig: hardware::RigLoop over sim::SimRig at the rig's
// cycle, plant -> SimCamera frame -> Tracker -> Estimator -> controller -> SimCoilDriver, the
// frame reaching the estimator latency_cycles late. Without the camera the observation is the
// plant's state plus the scenario's camera noise, still through the Estimator. Writes
// DIR/log.csv every cycle and DIR/summary.json (RunRecorder); with the camera also
// DIR/tracks.csv (what the tracker saw in each frame) and, if asked, the videos. The loop's
// interlocks apply as on the real rig: a run may stop early (summary.json `stop`).

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ferro/app/console_session.hpp"
#include "ferro/app/controller_settings.hpp"
#include "ferro/app/frame_snapshots.hpp"
#include "ferro/app/run_setup.hpp"
#include "ferro/app/run_timings.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/hardware/stop_signal.hpp"

namespace ferro::app {

struct SimulationOptions {
  std::string controller = "nmpc";
  ControllerSettings settings;
  /// Output directory; created when missing.
  std::string out_dir;
  /// Close the loop through rendered frames and the tracker.
  bool camera = true;
  /// The raw camera frames, losslessly (.avi or .mkv); empty for none. Needs the camera.
  std::string video_path;
  /// The annotated frames (see Overlay); empty for none. Needs the camera.
  std::string overlay_path;
  /// Single frames as PNG images. Need the camera.
  std::vector<FrameSnapshot> snapshots;
  /// How the run was asked for, for summary.json's provenance.
  ProvenanceInputs provenance;
  /// Ends the run early, coils zeroed, when it fires; null for none.
  const hardware::StopRequest* stop = nullptr;
  /// The operator console while the run goes.
  ConsoleOptions console;
  /// Pace the simulated rig at the wall clock (for a person at the console).
  bool realtime = false;
};

/// What a run leaves in memory besides its files.
struct SimulationResult {
  /// As written to out_dir/summary.json; `stop` says how the run ended.
  nlohmann::json summary;
  /// Every cycle's timing, as the log has it unrounded.
  RunTimings timings;
};

/// Runs the scenario to its end or a stop. Throws InputError, before writing anything, for
/// video options or outputs that cannot work, or a plant its seed cannot build
/// (requireBuildablePlant).
SimulationResult runSimulation(const Scenario& scenario, const SimulationOptions& options);

}  // namespace ferro::app
