#pragma once
// `ferro check-rig`: the bring-up check of the coils' numbering and polarity
// (hardware::CoilCheck) inside the rig loop, on the real rig (VideoCamera and the tracker,
// SerialCoilDriver, the monotonic clock) or on the simulated rig of a scenario (whose plant may
// have swapped or reversed coils: plant.swapped_coils, plant.inverted_coils).

#include <string>

#include "ferro/app/scenario.hpp"
#include "ferro/hardware/coil_check.hpp"
#include "ferro/hardware/rig_loop.hpp"
#include "ferro/hardware/serial_coil_driver.hpp"
#include "ferro/hardware/stop_request.hpp"

namespace ferro::app {

struct CheckRigOptions {
  hardware::CoilCheckSettings check;
  /// The interlocks (the real rig: watchdog_s should be the DSP's).
  hardware::RigLoopSettings loop;
  /// The real rig's camera (anything cv::VideoCapture opens) and DSP port.
  std::string camera;
  std::string port;
  hardware::SerialCoilDriverSettings driver;
  /// Ends the check early, coils zeroed, when it fires; null for none.
  const hardware::StopRequest* stop = nullptr;
};

struct CheckRigOutcome {
  hardware::CoilCheckReport report;
  hardware::RigLoopResult result;
  /// 0 when the check ran to its end and found the rig as its file says; 1 otherwise.
  int exitCode() const;
};

/// What the check will do, in a line: pulses, current, how long.
std::string describeCheck(const Rig& rig, const hardware::CoilCheckSettings& check);

/// The check on the simulated rig of `scenario` (its rig, plant, camera noise, latency and
/// initial droplet; its task and duration are not used). Throws std::invalid_argument for
/// settings that cannot work.
CheckRigOutcome checkSimulatedRig(const Scenario& scenario, const CheckRigOptions& options);

/// The check on the real rig. Throws std::invalid_argument (a bad camera, frame size or port)
/// and std::runtime_error (a DSP that does not answer) before any current is sent.
CheckRigOutcome checkRealRig(const Rig& rig, const CheckRigOptions& options);

}  // namespace ferro::app
