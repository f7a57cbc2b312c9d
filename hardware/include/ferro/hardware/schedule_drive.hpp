#pragma once
// Plays a CurrentSchedule on a coil driver at the rig's cycle (`ferro coils`): one command per
// cycle with the schedule's currents at that cycle's time, the driver's measured currents handed
// to an observer, and zero currents with the coils disabled at the end and on every early stop
// (a stop signal, a driver fault, an exception).

#include <string>

#include "ferro/hardware/coil_driver.hpp"
#include "ferro/hardware/current_schedule.hpp"
#include "ferro/hardware/loop_clock.hpp"
#include "ferro/hardware/rig_loop.hpp"
#include "ferro/hardware/stop_request.hpp"

namespace ferro::hardware {

/// One cycle: what was sent, and what the driver measured after it.
struct DriveCycle {
  long cycle = 0;
  double t_s = 0.0;
  /// The schedule's step in force (0-based).
  int step = 0;
  Currents sent = Currents::Zero();
  Currents measured = Currents::Zero();
};

class DriveObserver {
 public:
  virtual ~DriveObserver() = default;
  /// Called after each command has been answered.
  virtual void onCycle(const DriveCycle& cycle) = 0;
};

struct DriveResult {
  /// kCompleted, kSignal, kLinkDead, kWatchdog, kDriverFault or kError.
  StopReason reason = StopReason::kNone;
  std::string message;
  long cycles = 0;
  DriverStatus driver;
};

/// Runs until the schedule's end (on the cycle grid: the command of the last cycle before the
/// end holds for its period) or an early stop; `stop` (may be null) is looked at before every
/// command. Always leaves the driver in its safe state (zero currents, coils disabled). Never
/// throws.
DriveResult driveSchedule(const CurrentSchedule& schedule, CoilDriver& driver, LoopClock& clock,
                          DriveObserver& observer, const StopRequest* stop);

}  // namespace ferro::hardware
