#include "ferro/app/rig_run.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "ferro/app/controllers.hpp"
#include "ferro/app/output_paths.hpp"
#include "ferro/app/run_recorder.hpp"
#include "ferro/app/run_setup.hpp"
#include "ferro/estimation/estimator.hpp"
#include "ferro/hardware/camera_tracker.hpp"
#include "ferro/hardware/loop_clock.hpp"
#include "ferro/hardware/video_camera.hpp"

namespace ferro::app {

namespace {

std::string milliseconds(const nlohmann::json& value) {
  if (!value.is_number()) return "n/a";
  char text[32];
  std::snprintf(text, sizeof text, "%.2f", value.get<double>());
  return text;
}

}  // namespace

std::string describeRigLoop(const nlohmann::json& s) {
  const nlohmann::json& stages = s["stage_ms"];
  const nlohmann::json& link = s["link"];
  std::string text = "loop: " + std::to_string(s["cycles"].get<int>()) + " cycles, " +
                     std::to_string(s["skipped_cycles"].get<int>()) + " deadlines skipped, " +
                     std::to_string(s["deadline_misses"].get<int>()) + " overruns; cycle p50 " +
                     milliseconds(s["cycle_ms"]["p50"]) + " / p99 " + milliseconds(s["cycle_ms"]["p99"]) + " ms; p99";
  for (const char* stage : {"grab", "track", "estimate", "solve", "send"}) {
    text += std::string(" ") + stage + " " + milliseconds(stages[stage]["p99"]);
  }
  text += " ms; " + std::to_string(s["dropped_frames"].get<std::int64_t>()) + " frames dropped, " +
          std::to_string(s["late_frames"].get<int>()) + " too old; link " +
          std::to_string(link["commands"].get<std::int64_t>()) + " commands, " +
          std::to_string(link["replies"].get<std::int64_t>()) + " replies, " +
          std::to_string(link["missing_replies"].get<std::int64_t>()) + " missing, " +
          std::to_string(link["late_replies"].get<std::int64_t>()) + " late, " +
          std::to_string(link["corrupt_replies"].get<std::int64_t>()) + " corrupt";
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

  // A recording stands in for the camera: it is played as the camera would deliver it.
  hardware::VideoCameraSettings camera_settings;
  camera_settings.recording_in_real_time = true;
  camera_settings.device_size = cv::Size(rig.camera.width_px, rig.camera.height_px);
  camera_settings.device_fps = rig.camera.fps;
  hardware::VideoCamera camera(options.camera, rig.camera.fps, camera_settings);
  const cv::Size announced = camera.announcedSize();
  const cv::Size expected(rig.camera.width_px, rig.camera.height_px);
  if (!announced.empty() && announced != expected) {
    throw std::invalid_argument(options.camera + ": the camera delivers " + std::to_string(announced.width) + "x" +
                                std::to_string(announced.height) + " frames, the rig's camera is " +
                                std::to_string(expected.width) + "x" + std::to_string(expected.height));
  }
  hardware::SerialCoilDriver driver(options.port, rig.coils.max_current_a, options.driver);

  const long cycles = std::llround(scenario.duration_s / rig.cycle_s);
  RecorderOptions recorder_options;
  recorder_options.out_dir = options.out_dir;
  RunRecorder recorder(scenario, bundle.controller->name(), cycles, recorder_options);

  hardware::CameraTracker source(camera, rig);
  estimation::Estimator estimator(rig, *bundle.map);
  hardware::RealTimeClock clock(rig.cycle_s);
  hardware::RigLoopSettings loop_settings = options.loop;
  applyScenarioInterlocks(scenario, loop_settings);
  const control::Reference reference = scenario.reference();
  const hardware::RigParts parts{clock, source, driver, nullptr,
                                 scenario.task == TaskKind::kTrack ? &reference : nullptr};
  hardware::RigLoop loop(rig, parts, estimator, *bundle.controller, loop_settings);

  RigOutcome outcome;
  outcome.live_camera = camera.live();
  nlohmann::json provenance = startProvenance(scenario, options.settings, options.provenance);
  outcome.result = loop.run(cycles, recorder, options.stop);
  finishProvenance(provenance);
  outcome.summary = recorder.finish(outcome.result, budgetJson(options.settings), provenance);
  return outcome;
}

}  // namespace ferro::app
