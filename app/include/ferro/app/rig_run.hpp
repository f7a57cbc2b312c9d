#pragma once
// `ferro rig`: the closed loop on the real rig, hardware::RigLoop over a VideoCamera (device,
// recording or pipeline), the Tracker, the Estimator, the controller and the serial DSP
// (SerialCoilDriver), on the monotonic clock. Writes the same DIR/log.csv, DIR/tracks.csv and
// DIR/summary.json as `ferro sim`; with no plant to look at, the camera's view stands in for
// the true state.

#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "ferro/app/console_session.hpp"
#include "ferro/app/controller_settings.hpp"
#include "ferro/app/run_setup.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/hardware/rig_loop.hpp"
#include "ferro/hardware/serial_coil_driver.hpp"
#include "ferro/hardware/stop_signal.hpp"

namespace ferro::app {

/// Above every normal thread, just below the interrupt threads of a PREEMPT_RT kernel (50), so
/// that the camera's and the serial port's interrupts are still served while the loop computes.
constexpr int kDefaultLoopPriority = 49;

struct RigOptions {
  std::string controller = "nmpc";
  ControllerSettings settings;
  /// Anything cv::VideoCapture opens: a device number, a file, a pipeline.
  std::string camera;
  /// The DSP's serial port, e.g. /dev/ttyUSB0 or the path `ferro dsp-emulator` prints.
  std::string port;
  hardware::SerialCoilDriverSettings driver;
  /// The interlocks; watchdog_s should be the DSP's watchdog.
  hardware::RigLoopSettings loop;
  /// Output directory; created when missing.
  std::string out_dir;
  /// How the run was asked for, for summary.json's provenance.
  ProvenanceInputs provenance;
  /// Ends the run early, coils zeroed, when it fires; null for none.
  const hardware::StopRequest* stop = nullptr;
  /// The operator console while the run goes.
  ConsoleOptions console;
  /// Camera, tracker, estimator and controller as usual, but zero currents sent
  /// (RigLoopSettings::dry_run).
  bool dry_run = false;
  /// Unless a dry run: asked, once every input has been checked and before the camera or the
  /// port is opened, whether to drive the real coils as `what` says; false ends the run with
  /// nothing opened or sent. Null: no question (the operator said --yes).
  std::function<bool(const std::string& what)> confirm;
  /// The loop's thread runs under SCHED_FIFO at this priority (hardware/thread_priority.hpp);
  /// 0 for normal scheduling. Refused (not root, no CAP_SYS_NICE), the run goes on at normal
  /// priority with a warning, and summary.json's provenance says which it was.
  int loop_priority = kDefaultLoopPriority;
};

struct RigOutcome {
  nlohmann::json summary;
  hardware::RigLoopResult result;
  bool live_camera = false;
  /// 0 when the run reached its end (or its recording's); 1 for a fault, a signal, or a live
  /// camera that stopped.
  int exitCode() const;
};

/// The loop's account of a run, from its summary.json: its thread's scheduling, cycles run and
/// skipped, overruns, the cycle time and each stage's p99, dropped frames, and the link's counts.
std::string describeRigLoop(const nlohmann::json& summary);

/// Runs the scenario's reference on the rig until its duration, the end of a recording or a
/// stop. Throws InputError (a bad controller, camera, frame size or port) and
/// std::runtime_error (a DSP that does not answer, a run not confirmed) before writing anything.
RigOutcome runRig(const Scenario& scenario, const RigOptions& options);

}  // namespace ferro::app
