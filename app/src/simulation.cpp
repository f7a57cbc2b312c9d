#include "ferro/app/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <utility>

#include "ferro/app/controllers.hpp"
#include "ferro/app/output_paths.hpp"
#include "ferro/app/run_recorder.hpp"
#include "ferro/app/run_setup.hpp"
#include "ferro/estimation/estimator.hpp"
#include "ferro/hardware/paced_clock.hpp"
#include "ferro/hardware/rig_loop.hpp"
#include "ferro/sim/sim_rig.hpp"
#include "ferro/hardware/video_recorder.hpp"
#include "ferro/model/input_error.hpp"

namespace ferro::app {
namespace {

/// Without camera noise the estimator still needs a measurement variance: a micrometre.
constexpr double kMinPositionNoiseM = 1e-6;

void checkOutputs(const SimulationOptions& options) {
  const std::pair<const char*, const std::string*> videos[] = {{"--video", &options.video_path},
                                                               {"--overlay", &options.overlay_path}};
  for (const auto& [option, path] : videos) {
    if (path->empty()) continue;
    if (!options.camera) throw InputError(*path + ": videos need the camera in the loop (drop --no-camera)");
    hardware::VideoRecorder::checkPath(*path);
    requireWritableFile(*path, option);
  }
  if (!options.snapshots.empty() && !options.camera) {
    throw InputError(options.snapshots.front().path + ": snapshots need the camera in the loop (drop --no-camera)");
  }
  checkFrameSnapshots(options.snapshots);
  const std::filesystem::path dir(options.out_dir);
  std::vector<NamedPath> outputs{{"--video", options.video_path},
                                 {"--overlay", options.overlay_path},
                                 {"--out's log", (dir / "log.csv").string()},
                                 {"--out's tracks", (dir / "tracks.csv").string()},
                                 {"--out's summary", (dir / "summary.json").string()}};
  for (const FrameSnapshot& s : options.snapshots) outputs.push_back({s.option(), s.path});
  requireDistinctPaths(outputs);
}

}  // namespace

SimulationResult runSimulation(const Scenario& scenario, const SimulationOptions& options) {
  checkOutputs(options);
  requireBuildablePlant(scenario);
  ControllerBundle bundle = makeController(options.controller, scenario, options.settings);
  const Rig& rig = scenario.rig;
  const long cycles = std::llround(scenario.duration_s / rig.cycle_s);

  RecorderOptions recorder_options;
  recorder_options.out_dir = options.out_dir;
  recorder_options.camera = options.camera;
  recorder_options.video_path = options.video_path;
  recorder_options.overlay_path = options.overlay_path;
  recorder_options.snapshots = options.snapshots;
  RunRecorder recorder(scenario, bundle.controller->name(), cycles, recorder_options);
  recorder.watchTask(bundle.task);

  const PlantState initial = initialPlantState(scenario);
  sim::SimRigSettings sim_settings;
  sim_settings.camera = options.camera;
  sim_settings.camera_noise_m = scenario.camera_noise_m;
  sim_settings.camera_settings = scenario.camera;
  sim_settings.true_rig = scenario.plant_rig;
  sim::SimRig sim(rig, scenario.plant, initial, sim_settings, scenario.plant_scene);

  estimation::EstimatorSettings estimator_settings;
  estimator_settings.adaptation = options.settings.adaptation;
  estimator_settings.position_noise_m =
      options.camera ? scenario.tracker_noise_m : std::max(scenario.camera_noise_m, kMinPositionNoiseM);
  estimation::Estimator estimator(rig, *bundle.map, estimator_settings);

  hardware::RigLoopSettings loop_settings;
  loop_settings.observation_delay_cycles = scenario.latency_cycles;
  applyScenarioInterlocks(scenario, loop_settings);
  hardware::PacedClock paced(sim);
  hardware::LoopClock& clock = options.realtime ? static_cast<hardware::LoopClock&>(paced) : sim;
  const hardware::RigParts parts{clock, sim.source(), sim.driver(), &sim.state()};
  std::optional<ConsoleSession> console;
  if (options.console.enabled) {
    console.emplace(scenario, options.settings, options.controller, *bundle.map, std::move(bundle.controller),
                    options.console, options.out_dir, sim.driver(), recorder, options.stop);
  }
  control::Controller& controller = console ? console->controller() : *bundle.controller;
  hardware::CycleObserver& observer = console ? console->observer() : recorder;
  const hardware::StopRequest* stop = console ? console->stop() : options.stop;
  hardware::RigLoop loop(rig, parts, estimator, controller, loop_settings);
  nlohmann::json provenance = startProvenance(scenario, options.settings, options.provenance);
  provenance["plant_profile"] = toString(scenario.profile);
  const hardware::RigLoopResult result = loop.run(cycles, observer, stop);
  finishProvenance(provenance);
  nlohmann::json summary = recorder.finish(result, budgetJson(options.settings), provenance);
  return {std::move(summary), recorder.timings()};
}

}  // namespace ferro::app
