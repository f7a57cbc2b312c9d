#include "ferro/app/rig_run.hpp"

#include <optional>

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "ferro/app/controllers.hpp"
#include "ferro/app/metric_text.hpp"
#include "ferro/app/output_paths.hpp"
#include "ferro/app/run_recorder.hpp"
#include "ferro/app/run_setup.hpp"
#include "ferro/estimation/estimator.hpp"
#include "ferro/hardware/camera_tracker.hpp"
#include "ferro/hardware/loop_clock.hpp"
#include "ferro/hardware/thread_priority.hpp"
#include "ferro/hardware/video_camera.hpp"
#include "ferro/model/input_error.hpp"

namespace ferro::app {

std::string describeRigLoop(const nlohmann::json& s) {
  const nlohmann::json& stages = s["stage_ms"];
  const nlohmann::json& link = s["link"];
  const bool scheduled = s.contains("provenance") && s["provenance"].contains("loop_scheduling");
  std::string text =
      fmt::format("loop ({}): {} cycles, {} deadlines skipped, {} overruns; cycle p50 {} / p99 {} ms; p99",
                  scheduled ? s["provenance"]["loop_scheduling"].get<std::string>() : std::string("SCHED_OTHER"),
                  s["cycles"].get<int>(), s["skipped_cycles"].get<int>(), s["deadline_misses"].get<int>(),
                  metricText(s["cycle_ms"]["p50"], 2), metricText(s["cycle_ms"]["p99"], 2));
  for (const char* stage : {"grab", "track", "estimate", "solve", "send"}) {
    text += fmt::format(" {} {}", stage, metricText(stages[stage]["p99"], 2));
  }
  text += fmt::format(
      " ms; {} frames dropped, {} too old; link {} commands, {} replies, {} missing, {} late, {} corrupt",
      s["dropped_frames"].get<std::int64_t>(), s["late_frames"].get<int>(), link["commands"].get<std::int64_t>(),
      link["replies"].get<std::int64_t>(), link["missing_replies"].get<std::int64_t>(),
      link["late_replies"].get<std::int64_t>(), link["corrupt_replies"].get<std::int64_t>());
  return text;
}

int RigOutcome::exitCode() const {
  const bool camera_failed = result.reason == hardware::StopReason::kCameraEnded && live_camera;
  const bool incomplete = summary.value("stop", "") == kIncompleteStop;
  return result.faulted() || camera_failed || incomplete ? 1 : 0;
}

RigOutcome runRig(const Scenario& scenario, const RigOptions& options) {
  const Rig& rig = scenario.rig;
  ControllerBundle bundle = makeController(options.controller, scenario, options.settings);
  // Where the run writes is checked before the camera is opened or the port touched.
  prepareOutputDir(options.out_dir, "--out");
  if (!options.dry_run && options.confirm) {
    const std::string what =
        fmt::format("drive the coils on {} at up to {:.3f} A for {:.1f} s ({} with {})", options.port,
                    rig.coils.max_current_a, scenario.duration_s, scenario.name, options.controller);
    if (!options.confirm(what)) throw std::runtime_error("not confirmed: nothing was opened and no current was sent");
  }
  // Raised before the camera opens: a live camera's reader thread inherits the priority, being a
  // link of the loop's chain; a recording's decoder and the console's threads put themselves
  // back under the normal policy (hardware::VideoCameraSettings::recording_reader_nice).
  const hardware::ThreadScheduling scheduling = hardware::runAtRealtimePriority(options.loop_priority);
  if (!scheduling.problem.empty()) {
    fmt::print(stderr,
               "warning: the loop runs at normal priority ({}): other programs on this machine can delay its cycles\n",
               scheduling.problem);
  }

  // A recording stands in for the camera: it is played as the camera would deliver it.
  hardware::VideoCameraSettings camera_settings;
  camera_settings.recording_in_real_time = true;
  camera_settings.device_size = cv::Size(rig.camera.width_px, rig.camera.height_px);
  camera_settings.device_fps = rig.camera.fps;
  hardware::VideoCamera camera(options.camera, rig.camera.fps, camera_settings);
  requireRigFrameSize(camera.announcedSize(), options.camera, rig);
  hardware::SerialCoilDriver driver(options.port, rig.coils.max_current_a, options.driver);

  const long cycles = std::llround(scenario.duration_s / rig.cycle_s);
  RecorderOptions recorder_options;
  recorder_options.out_dir = options.out_dir;
  recorder_options.dry_run = options.dry_run;
  RunRecorder recorder(scenario, bundle.controller->name(), cycles, recorder_options);
  recorder.watchTask(bundle.task);

  hardware::CameraTracker source(camera, rig);
  estimation::EstimatorSettings estimator_settings;
  estimator_settings.adaptation = options.settings.adaptation;
  estimation::Estimator estimator(rig, *bundle.map, estimator_settings);
  hardware::RealTimeClock clock(rig.cycle_s);
  hardware::RigLoopSettings loop_settings = options.loop;
  applyScenarioInterlocks(scenario, loop_settings);
  loop_settings.dry_run = options.dry_run;
  const hardware::RigParts parts{clock, source, driver, nullptr};
  std::optional<ConsoleSession> console;
  if (options.console.enabled) {
    console.emplace(scenario, options.settings, options.controller, *bundle.map, std::move(bundle.controller),
                    options.console, options.out_dir, driver, recorder, options.stop);
  }
  control::Controller& controller = console ? console->controller() : *bundle.controller;
  hardware::RigLoop loop(rig, parts, estimator, controller, loop_settings);

  RigOutcome outcome;
  outcome.live_camera = camera.live();
  nlohmann::json provenance = startProvenance(scenario, options.settings, options.provenance);
  provenance["loop_scheduling"] = scheduling.describe();
  outcome.result = loop.run(cycles, console ? console->observer() : recorder, console ? console->stop() : options.stop);
  finishProvenance(provenance);
  outcome.summary = recorder.finish(outcome.result, budgetJson(options.settings), provenance);
  return outcome;
}

}  // namespace ferro::app
