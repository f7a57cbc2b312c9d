#include "ferro/app/check_rig.hpp"

#include <stdexcept>

#include <fmt/format.h>

#include "ferro/app/run_setup.hpp"
#include "ferro/estimation/estimator.hpp"
#include "ferro/hardware/camera_tracker.hpp"
#include "ferro/hardware/loop_clock.hpp"
#include "ferro/hardware/video_camera.hpp"
#include "ferro/model/controller_field_map.hpp"
#include "ferro/sim/sim_rig.hpp"

namespace ferro::app {
namespace {

/// The loop around the check: the interlocks given, and the dish's usable radius.
CheckRigOutcome runCheck(const Rig& rig, const hardware::RigParts& parts, hardware::RigLoopSettings loop,
                         const CheckRigOptions& options) {
  const std::unique_ptr<FieldMap> map = makeControllerFieldMap(rig);
  hardware::CoilCheck check(rig, *map, options.check);
  estimation::Estimator estimator(rig, *map);
  loop.workspace_radius_m = rig.usableDishRadiusM();
  hardware::RigLoop rig_loop(rig, parts, estimator, check, loop);
  CheckRigOutcome outcome;
  outcome.result = rig_loop.run(check.cycles(), check, options.stop);
  outcome.report = check.report();
  return outcome;
}

}  // namespace

int CheckRigOutcome::exitCode() const {
  const bool ran = result.reason == hardware::StopReason::kCompleted;
  return ran && report.passed() ? 0 : 1;
}

std::string describeCheck(const Rig& rig, const hardware::CoilCheckSettings& check) {
  // A throw-away check tells the schedule's length; its map is never evaluated.
  const std::unique_ptr<FieldMap> map = makeControllerFieldMap(rig);
  const hardware::CoilCheck schedule(rig, *map, check);
  return fmt::format(
      "each of the {} channels alone, then {} pairs with equal and opposite signs, each pair after a pulse back towards "
      "the centre; pulses of at most {:.3f} A (back: up to {:.3f} A) in {:.2f} s windows, {:.2f} s rests: {:.1f} s",
      kNumCoils, kNumCoils, check.current_a, rig.coils.max_current_a, check.pulse_s, check.rest_s,
      static_cast<double>(schedule.cycles()) * rig.cycle_s);
}

CheckRigOutcome checkSimulatedRig(const Scenario& scenario, const CheckRigOptions& options) {
  const Rig& rig = scenario.rig;
  const PlantState initial = initialPlantState(scenario);
  sim::SimRigSettings sim_settings;
  sim_settings.camera_noise_m = scenario.camera_noise_m;
  sim_settings.true_rig = scenario.plant_rig;
  sim::SimRig sim(rig, scenario.plant, initial, sim_settings);
  hardware::RigLoopSettings loop = options.loop;
  loop.observation_delay_cycles = scenario.latency_cycles;
  return runCheck(rig, hardware::RigParts{sim, sim.source(), sim.driver(), &sim.state()}, loop, options);
}

CheckRigOutcome checkRealRig(const Rig& rig, const CheckRigOptions& options) {
  hardware::VideoCameraSettings camera_settings;
  camera_settings.recording_in_real_time = true;
  hardware::VideoCamera camera(options.camera, rig.camera.fps, camera_settings);
  requireRigFrameSize(camera.announcedSize(), options.camera, rig);
  hardware::SerialCoilDriver driver(options.port, rig.coils.max_current_a, options.driver);
  hardware::CameraTracker source(camera, rig);
  hardware::RealTimeClock clock(rig.cycle_s);
  return runCheck(rig, hardware::RigParts{clock, source, driver, nullptr}, options.loop, options);
}

}  // namespace ferro::app
