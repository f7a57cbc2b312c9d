#pragma once
// The fixed-period loop that runs the rig (design §7), real or simulated, at the rig's cycle:
//
//   wait for the cycle's deadline -> grab -> track -> estimate -> solve -> send -> report
//
// Deadlines are absolute (LoopClock); a cycle that ends after the next deadline is an
// overrun, and deadlines already past are skipped rather than run back to back. Each stage is
// timed. After each cycle the loop hands a CycleReport to a CycleObserver, which records it
// (log.csv, summary.json: the app) before the next cycle begins.
//
// Safety interlocks, checked every cycle before anything is sent: the droplet lost (or seen
// only in frames too old to tell where it is now) for too long; the estimated droplet further
// than max_tracking_error_m from its reference for too long (track tasks), or outside the
// dish's usable radius; the controller giving non-finite or out-of-limit currents, or no usable command for
// too long; too long since the last command (the DSP's watchdog has then zeroed the coils);
// a stop signal. Every cycle, too, the driver's measured currents are compared with the
// command before: a coil found dead is taken out of the controllers' field map and the run goes
// on without it (CoilHealth). The driver's own faults (dead link, DSP fault, the DSP's watchdog) end the
// loop too. A dry run sends zero currents every cycle (RigLoopSettings::dry_run). Any stop commands zero currents, and
// every stop but the planned end is reported as one last cycle whose currents are those zeros. An exception anywhere in
// a cycle is a stop as well: the loop never leaves the coils driven.

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "ferro/estimation/estimator.hpp"
#include "ferro/estimation/observation.hpp"
#include "ferro/hardware/coil_driver.hpp"
#include "ferro/hardware/coil_health.hpp"
#include "ferro/hardware/loop_clock.hpp"
#include "ferro/hardware/observation_source.hpp"
#include "ferro/hardware/stop_request.hpp"
#include "ferro/model/estimate.hpp"
#include "ferro/model/plant.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/control/controller.hpp"

namespace ferro::hardware {

struct RigLoopSettings {
  /// The droplet may go unseen for this long before the loop stops [s]. The estimator
  /// predicts through 5 lost frames (0.1 s) and the controllers then command zero; a droplet
  /// hidden a little longer (a glare, the ball passing over it) is found again, one that has
  /// left the view or the dish is not searched for with the coils on.
  double lost_droplet_limit_s = 0.5;
  /// Over the last lost_view_window_s, the droplet may go unseen in at most this fraction of
  /// the cycles. Short losses that come back again and again (a damaged recording, a flickering
  /// light) never trip lost_droplet_limit_s, yet leave the controller steering on predictions:
  /// half the frames lost for a whole second is a view that cannot be trusted.
  double max_lost_view_fraction = 0.5;
  double lost_view_window_s = 1.0;
  /// A frame older than this when it is tracked shows where the droplet was, not where it is
  /// [s]: it counts as a frame without the droplet (the estimator predicts instead of being
  /// corrected, and lost_droplet_limit_s applies). The estimator's own horizon: it predicts
  /// through 5 lost frames (0.1 s). A live camera's frames are a period or two old; a
  /// recording played on a machine that decodes it slower than its frame rate falls further
  /// behind with every frame.
  double max_frame_age_s = 0.1;
  /// The controller may give no usable command (a safe stop, or a failed solve without a
  /// fallback) for this long before the loop stops [s].
  double controller_fault_limit_s = 0.5;
  /// Longest time from one command to the next [s]: the DSP's watchdog timeout
  /// (docs/protocol.md). Past it the DSP has zeroed the coils and the plan is stale.
  double watchdog_s = 0.1;
  /// Cycles from a frame being taken to the estimator seeing it: the simulated camera's
  /// pipeline latency (a scenario's latency_cycles). 0 on the real rig, whose frames carry
  /// the time they were taken and arrive as they arrive.
  int observation_delay_cycles = 0;
  /// The estimated droplet may stay further than this from its reference (Controller::reference)
  /// for tracking_error_limit_s before the run stops with tracking_lost [m], [s]: a run that
  /// has lost its reference is not one that completed.
  double max_tracking_error_m = 5e-3;
  double tracking_error_limit_s = 1.0;
  /// The estimated droplet centre must stay within this distance of the dish centre [m]
  /// (stop: workspace); infinite for no check. The app sets the dish's radius less the
  /// droplet's longest reach: beyond it the droplet touches the dish wall.
  double workspace_radius_m = std::numeric_limits<double>::infinity();
  /// When a coil counts as dead from the driver's measurements.
  CoilHealthSettings coil_health;
  /// A dry run (`ferro rig --dry-run`): camera, tracker, estimator and controller run as
  /// usual, but the driver is sent zero currents whatever the controller commands; the report's
  /// command is what it commanded, `sent` the zeros. The interlocks that need current flowing
  /// are off: the dead-coil check (a coil sent nothing tells nothing) and the tracking error (a
  /// droplet the coils do not move cannot follow its reference). Every other one still holds.
  bool dry_run = false;
};

/// Why the loop stopped. The strings of toString() are the `stop` column of log.csv and the
/// `stop` key of summary.json.
enum class StopReason {
  /// Still running.
  kNone,
  /// Ran all its cycles.
  kCompleted,
  kSignal,
  /// The operator pressed STOP (the console).
  kOperator,
  /// The camera delivered no more frames (the end of a recording, or a device that stopped).
  kCameraEnded,
  kDropletLost,
  /// The droplet stayed too far from its reference for too long.
  kTrackingLost,
  /// The droplet left the dish's usable radius.
  kWorkspace,
  kControllerFault,
  kWatchdog,
  kLinkDead,
  kDriverFault,
  /// An exception (see RigLoopResult::message).
  kError,
};
const char* toString(StopReason reason);
/// The stop a driver's fault means: kLinkDead, kWatchdog or kDriverFault.
StopReason stopFor(DriverFault fault);

struct StageTimes {
  double grab_ms = 0.0;
  double track_ms = 0.0;
  double estimate_ms = 0.0;
  double solve_ms = 0.0;
  double send_ms = 0.0;
  /// The time from a frame in hand to its currents sent: track + estimate + solve + send.
  /// Grab is left out: on the real rig it mostly waits for the camera's exposure, on the
  /// simulated rig it renders.
  double cycle_ms = 0.0;
};

struct CycleReport {
  /// The cycle's index on the schedule (deadline k periods after the start).
  long cycle = 0;
  /// The cycle's time on the loop's clock [s]: when its frame was in hand.
  double t_s = 0.0;
  /// The plant's true state on the simulated rig; null on the real rig.
  const PlantState* truth = nullptr;
  /// The frame grabbed this cycle; null without images or on a stop outside a cycle.
  const Frame* frame = nullptr;
  /// What the tracker saw in this cycle's frame, and what reached the estimator.
  const estimation::Observation& seen;
  const estimation::Observation& used;
  const Estimate& estimate;
  /// The controller's command (on a stop outside a cycle, a safe stop).
  const control::Command& command;
  /// What was sent to the coils: zero on a stop.
  Currents sent = Currents::Zero();
  StageTimes stages;
  bool overrun = false;
  /// kNone except on the last report of a run stopped before its end.
  StopReason stop = StopReason::kNone;
  /// The reference the controller followed this cycle (Controller::reference), or null.
  const control::Reference* reference = nullptr;
  /// The coils found dead so far (CoilHealth), by index.
  std::array<bool, kNumCoils> coil_dead{};
};

class CycleObserver {
 public:
  virtual ~CycleObserver() = default;
  /// Called once per cycle, after its currents are sent, before the next deadline.
  virtual void onCycle(const CycleReport& report) = 0;
};

struct RigLoopResult {
  StopReason reason = StopReason::kNone;
  /// What happened, for people: names the interlock or fault and its numbers.
  std::string message;
  /// Reports made (cycles run, and the stop report if any).
  int cycles = 0;
  int overruns = 0;
  /// Frames older than max_frame_age_s when they were tracked.
  int late_frames = 0;
  /// Deadlines that passed without a cycle because earlier ones overran.
  int skipped_cycles = 0;
  std::int64_t dropped_frames = 0;
  /// When each coil was found dead [s]; negative for the coils that were not.
  std::array<double, kNumCoils> coil_dead_at_s{};
  DriverStatus driver;
  /// The run stopped for a fault or a signal rather than reaching its end (or its video's).
  bool faulted() const {
    return reason != StopReason::kCompleted && reason != StopReason::kCameraEnded && reason != StopReason::kOperator &&
           reason != StopReason::kNone;
  }
};

/// What the loop runs on. All must outlive the loop.
struct RigParts {
  LoopClock& clock;
  ObservationSource& source;
  CoilDriver& driver;
  /// The plant's true state (the simulated rig) or null.
  const PlantState* truth = nullptr;
};

class RigLoop {
 public:
  /// The estimator and controller must outlive the loop. Throws std::invalid_argument for
  /// settings that cannot work.
  RigLoop(const Rig& rig, const RigParts& parts, estimation::Estimator& estimator, control::Controller& controller,
          const RigLoopSettings& settings = RigLoopSettings{});

  /// Runs cycles 0 .. cycles - 1 of the schedule, or until a stop. `stop` (may be null) is
  /// looked at before every cycle and before every send. Does not throw: a fault ends the
  /// run and is described in the result. Allocates nothing per cycle.
  RigLoopResult run(long cycles, CycleObserver& observer, const StopRequest* stop);

 private:
  /// The interlock that trips on this cycle's observation and command, or kNone; fills
  /// message_ when one does.
  StopReason checkInterlocks(const estimation::Observation& seen, double frame_age_s, const Estimate& estimate,
                             const control::Command& command, double t_s, const StopRequest* stop);
  /// The tracking-error and workspace interlocks on the estimate; fills message_ when one trips.
  StopReason checkTracking(const Estimate& estimate, double t_s);
  /// The stop for the driver's fault; fills message_.
  StopReason driverStop();
  /// Commands zero and reports a stop outside a cycle (a signal while waiting, the camera
  /// ending, an error) with the last cycle's values.
  void reportStop(long cycle, StopReason reason, CycleObserver& observer, RigLoopResult& result);

  /// Finds the coils dead in the driver's last reply and takes them out of the controller map.
  void checkCoils(double t_s);
  std::array<bool, kNumCoils> deadCoils() const;

  double max_current_a_;
  RigParts parts_;
  estimation::Estimator& estimator_;
  control::Controller& controller_;
  RigLoopSettings settings_;
  CoilHealth health_;
  /// Observations on their way to the estimator (observation_delay_cycles + 1).
  std::vector<estimation::Observation> in_flight_;
  estimation::Observation last_seen_;
  estimation::Observation last_used_;
  Estimate last_estimate_;
  control::Command stop_command_;
  bool have_sent_ = false;
  double last_send_s_ = 0.0;
  /// A frame taken too long ago, passed to the estimator as one without the droplet.
  estimation::Observation too_old_;
  /// When the current streaks of lost frames and unusable commands began; negative: none.
  double lost_since_s_ = -1.0;
  /// Whether the droplet was unseen in each of the last cycles (a ring), and how many were.
  std::vector<bool> lost_window_;
  std::size_t lost_window_next_ = 0;
  int lost_in_window_ = 0;
  double no_command_since_s_ = -1.0;
  double off_reference_since_s_ = -1.0;
  std::string message_;
};

}  // namespace ferro::hardware
