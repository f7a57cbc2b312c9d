#include "ferro/hardware/rig_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace ferro::hardware {
namespace {

using Clock = std::chrono::steady_clock;

/// Lets a limit that is a whole number of cycles trip at that cycle despite rounding [s].
constexpr double kTimeSlackS = 1e-9;
/// Currents this far beyond the limit are rounding, not a controller fault [A].
constexpr double kCurrentSlackA = 1e-9;
/// Observation delays beyond this are a mistake, not a camera [cycles].
constexpr int kMaxObservationDelayCycles = 1000;
/// What a dry run sends.
const Currents kNoCurrents = Currents::Zero();

/// Milliseconds since `lap`, which moves on to now.
double lapMs(Clock::time_point& lap) {
  const Clock::time_point now = Clock::now();
  const double ms = std::chrono::duration<double, std::milli>(now - lap).count();
  lap = now;
  return ms;
}

/// A command the controller stands behind: not a safe stop, and not a failed solve that fell
/// back to nothing.
bool usable(const control::Command& command) {
  switch (command.status) {
    case control::SolveStatus::kOk:
    case control::SolveStatus::kSaturated:
    case control::SolveStatus::kPartial:
    case control::SolveStatus::kBraking:
      return true;
    case control::SolveStatus::kTimeout:
    case control::SolveStatus::kFailed:
      return command.fallback;
    case control::SolveStatus::kSafeStop:
      return false;
  }
  return false;
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("RigLoopSettings: " + what);
}

const RigLoopSettings& validated(const RigLoopSettings& s) {
  require(s.lost_droplet_limit_s > 0.0, "lost_droplet_limit_s must be positive");
  require(s.max_lost_view_fraction > 0.0 && s.max_lost_view_fraction <= 1.0,
          "max_lost_view_fraction must lie in (0, 1]");
  require(s.lost_view_window_s > 0.0, "lost_view_window_s must be positive");
  require(s.max_frame_age_s > 0.0, "max_frame_age_s must be positive");
  require(s.controller_fault_limit_s > 0.0, "controller_fault_limit_s must be positive");
  require(s.watchdog_s > 0.0, "watchdog_s must be positive");
  require(s.max_tracking_error_m > 0.0, "max_tracking_error_m must be positive");
  require(s.tracking_error_limit_s > 0.0, "tracking_error_limit_s must be positive");
  require(s.workspace_radius_m > 0.0, "workspace_radius_m must be positive");
  require(s.observation_delay_cycles >= 0 && s.observation_delay_cycles <= kMaxObservationDelayCycles,
          "observation_delay_cycles must lie in 0..1000");
  return s;
}

}  // namespace

const char* toString(StopReason reason) {
  switch (reason) {
    case StopReason::kNone:
      return "";
    case StopReason::kCompleted:
      return "completed";
    case StopReason::kSignal:
      return "signal";
    case StopReason::kOperator:
      return "operator";
    case StopReason::kCameraEnded:
      return "camera_ended";
    case StopReason::kDropletLost:
      return "droplet_lost";
    case StopReason::kTrackingLost:
      return "tracking_lost";
    case StopReason::kWorkspace:
      return "workspace";
    case StopReason::kControllerFault:
      return "controller_fault";
    case StopReason::kWatchdog:
      return "watchdog";
    case StopReason::kLinkDead:
      return "link_dead";
    case StopReason::kDriverFault:
      return "driver_fault";
    case StopReason::kError:
      return "error";
  }
  // Only reachable through a value cast from outside the enumeration.
  return "unknown";
}

RigLoop::RigLoop(const Rig& rig, const RigParts& parts, estimation::Estimator& estimator,
                 control::Controller& controller, const RigLoopSettings& settings)
    : max_current_a_(rig.coils.max_current_a),
      parts_(parts),
      estimator_(estimator),
      controller_(controller),
      settings_(validated(settings)),
      health_(settings.coil_health),
      in_flight_(static_cast<std::size_t>(settings.observation_delay_cycles) + 1),
      lost_window_(static_cast<std::size_t>(std::max(1.0, std::round(settings.lost_view_window_s / rig.cycle_s)))) {
  stop_command_.status = control::SolveStatus::kSafeStop;
}

std::array<bool, kNumCoils> RigLoop::deadCoils() const {
  std::array<bool, kNumCoils> dead{};
  for (int c = 0; c < kNumCoils; ++c) dead[static_cast<size_t>(c)] = health_.dead(c);
  return dead;
}

void RigLoop::checkCoils(double t_s) {
  if (!have_sent_ || settings_.dry_run) return;
  const DriverStatus& status = parts_.driver.status();
  const std::array<bool, kNumCoils>& found = health_.update(status.sent, status.measured, t_s);
  for (int c = 0; c < kNumCoils; ++c) {
    if (!found[static_cast<size_t>(c)]) continue;
    estimator_.takeOutCoil(c);
    controller_.takeOutCoil(c);
  }
}

StopReason RigLoop::checkTracking(const Estimate& estimate, double t_s) {
  const Vec2& p = estimate.droplet_position;
  if (!p.allFinite()) return StopReason::kNone;  // the lost-droplet interlock's case
  if (p.norm() > settings_.workspace_radius_m) {
    message_ = fmt::format("the droplet is {:.2f} mm from the dish centre, beyond the usable {:.2f} mm", p.norm() * 1e3,
                           settings_.workspace_radius_m * 1e3);
    return StopReason::kWorkspace;
  }
  const control::Reference* reference = controller_.reference();
  if (reference == nullptr || settings_.dry_run) return StopReason::kNone;
  const double error_m = (p - reference->sample(t_s).path.position).norm();
  if (error_m <= settings_.max_tracking_error_m) {
    off_reference_since_s_ = -1.0;
    return StopReason::kNone;
  }
  if (off_reference_since_s_ < 0.0) off_reference_since_s_ = t_s;
  if (t_s - off_reference_since_s_ < settings_.tracking_error_limit_s - kTimeSlackS) return StopReason::kNone;
  message_ = fmt::format(
      "the droplet has been more than {:.2f} mm from its reference for {:.3f} s (limit {:.3f} s; now {:.2f} mm)",
      settings_.max_tracking_error_m * 1e3, t_s - off_reference_since_s_, settings_.tracking_error_limit_s,
      error_m * 1e3);
  return StopReason::kTrackingLost;
}

StopReason RigLoop::checkInterlocks(const estimation::Observation& seen, double frame_age_s, const Estimate& estimate,
                                    const control::Command& command, double t_s, const StopRequest* stop) {
  if (stop != nullptr && stop->requested()) {
    message_ = fmt::format("stopped by {}", stop->who());
    return stop->reason();
  }
  int working = 0;
  for (int c = 0; c < kNumCoils; ++c) working += health_.dead(c) ? 0 : 1;
  if (working < kMinLiveCoils) {
    message_ = fmt::format("only {} of the {} coils work (the others were found dead); at least {} are needed to steer",
                           working, kNumCoils, kMinLiveCoils);
    return StopReason::kControllerFault;
  }
  if (!command.currents.allFinite()) {
    message_ = "the controller commanded currents that are not finite";
    return StopReason::kControllerFault;
  }
  const double peak = command.currents.cwiseAbs().maxCoeff();
  if (peak > max_current_a_ + kCurrentSlackA) {
    message_ = fmt::format("the controller commanded {:.4f} A, beyond the rig's {:.3f} A limit", peak, max_current_a_);
    return StopReason::kControllerFault;
  }
  const bool too_old = frame_age_s > settings_.max_frame_age_s;
  const bool unseen = seen.lost || too_old;
  lost_in_window_ += (unseen ? 1 : 0) - (lost_window_[lost_window_next_] ? 1 : 0);
  lost_window_[lost_window_next_] = unseen;
  lost_window_next_ = (lost_window_next_ + 1) % lost_window_.size();
  const double window_s = static_cast<double>(lost_window_.size()) * parts_.clock.period();
  if (lost_in_window_ > settings_.max_lost_view_fraction * static_cast<double>(lost_window_.size())) {
    message_ = fmt::format("the droplet was unseen in {} of the last {} cycles ({:.1f} s; at most {:.0f} % may be)",
                           lost_in_window_, lost_window_.size(), window_s, settings_.max_lost_view_fraction * 100.0);
    return StopReason::kDropletLost;
  }
  if (!unseen) {
    lost_since_s_ = -1.0;
  } else {
    if (lost_since_s_ < 0.0) lost_since_s_ = t_s;
    if (t_s - lost_since_s_ >= settings_.lost_droplet_limit_s - kTimeSlackS) {
      message_ = too_old && !seen.lost
                     ? fmt::format(
                           "the droplet has not been seen in time for {:.3f} s (limit {:.3f} s): the camera's "
                           "frames are {:.0f} ms old when they arrive (limit {:.0f} ms)",
                           t_s - lost_since_s_, settings_.lost_droplet_limit_s, frame_age_s * 1e3,
                           settings_.max_frame_age_s * 1e3)
                     : fmt::format("the droplet has not been seen for {:.3f} s (limit {:.3f} s)", t_s - lost_since_s_,
                                   settings_.lost_droplet_limit_s);
      return StopReason::kDropletLost;
    }
  }
  if (usable(command)) {
    no_command_since_s_ = -1.0;
  } else {
    if (no_command_since_s_ < 0.0) no_command_since_s_ = t_s;
    if (t_s - no_command_since_s_ >= settings_.controller_fault_limit_s - kTimeSlackS) {
      message_ =
          fmt::format("the controller has given no usable command for {:.3f} s (status {}; limit {:.3f} s)",
                      t_s - no_command_since_s_, control::toString(command.status), settings_.controller_fault_limit_s);
      return StopReason::kControllerFault;
    }
  }
  if (!seen.lost) {
    const StopReason tracking = checkTracking(estimate, t_s);
    if (tracking != StopReason::kNone) return tracking;
  }
  const double since_send_s = parts_.clock.now() - last_send_s_;
  if (have_sent_ && since_send_s > settings_.watchdog_s) {
    message_ =
        fmt::format("{:.1f} ms since the last command, beyond the {:.1f} ms watchdog: the coils are no longer driven",
                    since_send_s * 1e3, settings_.watchdog_s * 1e3);
    return StopReason::kWatchdog;
  }
  return StopReason::kNone;
}

StopReason stopFor(DriverFault fault) {
  switch (fault) {
    case DriverFault::kLinkDead:
      return StopReason::kLinkDead;
    case DriverFault::kWatchdog:
      return StopReason::kWatchdog;
    case DriverFault::kNone:
    case DriverFault::kDspFault:
    case DriverFault::kBadCommand:
      return StopReason::kDriverFault;
  }
  return StopReason::kDriverFault;
}

StopReason RigLoop::driverStop() {
  const DriverStatus& status = parts_.driver.status();
  message_ = fmt::format("coil driver: {}: {}", hardware::toString(status.fault), status.detail);
  return stopFor(status.fault);
}

void RigLoop::reportStop(long cycle, StopReason reason, CycleObserver& observer, RigLoopResult& result) {
  parts_.driver.safeStop();
  const CycleReport report{cycle,
                           parts_.clock.now(),
                           parts_.truth,
                           nullptr,
                           last_seen_,
                           last_used_,
                           last_estimate_,
                           stop_command_,
                           Currents::Zero(),
                           StageTimes{},
                           false,
                           reason,
                           controller_.reference(),
                           deadCoils()};
  ++result.cycles;
  observer.onCycle(report);
}

RigLoopResult RigLoop::run(long cycles, CycleObserver& observer, const StopRequest* stop) {
  RigLoopResult result;
  LoopClock& clock = parts_.clock;
  const double period_s = clock.period();
  const double period_ms = period_s * 1e3;
  const long delay = settings_.observation_delay_cycles;
  const auto slot = [this](long index) { return static_cast<std::size_t>(index) % in_flight_.size(); };
  const auto stopping = [stop] { return stop != nullptr && stop->requested(); };
  have_sent_ = false;
  health_ = CoilHealth(settings_.coil_health);
  lost_since_s_ = -1.0;
  std::fill(lost_window_.begin(), lost_window_.end(), false);
  lost_window_next_ = 0;
  lost_in_window_ = 0;
  no_command_since_s_ = -1.0;
  off_reference_since_s_ = -1.0;
  message_.clear();

  StopReason reason = StopReason::kNone;
  long k = 0;
  long done = 0;
  try {
    while (k < cycles) {
      bool due = clock.waitForCycle(k);
      while (!due && !stopping()) due = clock.waitForCycle(k);
      if (stopping()) {
        reason = stop->reason();
        message_ = fmt::format("stopped by {}", stop->who());
        reportStop(k, reason, observer, result);
        break;
      }

      Clock::time_point lap = Clock::now();
      StageTimes stages;
      if (!parts_.source.grab(clock.now())) {
        reason = StopReason::kCameraEnded;
        message_ = fmt::format("the camera delivered no more frames after {} cycles", done);
        reportStop(k, reason, observer, result);
        break;
      }
      stages.grab_ms = lapMs(lap);
      const double t = clock.now();
      checkCoils(t);
      estimation::Observation& seen = in_flight_[slot(done)];
      seen = parts_.source.track();
      stages.track_ms = lapMs(lap);
      const double frame_age_s = t - seen.t_s;
      const bool too_old = frame_age_s > settings_.max_frame_age_s;
      result.late_frames += too_old ? 1 : 0;

      const long used_index = done - delay;
      const estimation::Observation& used = in_flight_[slot(std::max(used_index, 0L))];
      // The first frame also stands in for the cycles before it arrives; it is folded in once.
      if (used_index > 0 || done == 0) {
        if (too_old) {
          too_old_ = used;
          too_old_.lost = true;
          estimator_.correct(too_old_);
        } else {
          estimator_.correct(used);
        }
      }
      const Estimate& estimate = estimator_.estimate(t);
      stages.estimate_ms = lapMs(lap);

      const control::Command& command = controller_.step(estimate, t);
      stages.solve_ms = lapMs(lap);

      reason = checkInterlocks(seen, frame_age_s, estimate, command, t, stop);
      Currents sent = Currents::Zero();
      if (reason == StopReason::kNone) {
        if (parts_.driver.send(settings_.dry_run ? kNoCurrents : command.currents)) {
          sent = parts_.driver.status().sent;
          estimator_.command(sent, t);
          have_sent_ = true;
          last_send_s_ = clock.now();
        } else {
          reason = driverStop();
        }
      }
      if (reason != StopReason::kNone) parts_.driver.safeStop();
      stages.send_ms = lapMs(lap);
      stages.cycle_ms = stages.track_ms + stages.estimate_ms + stages.solve_ms + stages.send_ms;

      const bool overrun = stages.cycle_ms > period_ms || clock.now() > static_cast<double>(k + 1) * period_s;
      last_seen_ = seen;
      last_used_ = used;
      last_estimate_ = estimate;
      const CycleReport report{
          k,      t,       parts_.truth, parts_.source.frame(),   seen,       used, estimate, command, sent,
          stages, overrun, reason,       controller_.reference(), deadCoils()};
      ++result.cycles;
      result.overruns += overrun ? 1 : 0;
      observer.onCycle(report);
      ++done;
      if (reason != StopReason::kNone) break;
      // Run the latest deadline already passed at once; the ones before it are lost. Deadlines
      // beyond the schedule's end are not the run's to lose.
      const long next = std::min(cycles, std::max(k + 1, static_cast<long>(std::floor(clock.now() / period_s))));
      result.skipped_cycles += static_cast<int>(next - (k + 1));
      k = next;
    }
    if (reason == StopReason::kNone) {
      reason = StopReason::kCompleted;
      message_ = result.skipped_cycles == 0
                     ? fmt::format("ran all {} cycles", cycles)
                     : fmt::format("ran {} of {} cycles; {} deadline{} passed during overruns", result.cycles, cycles,
                                   result.skipped_cycles, result.skipped_cycles == 1 ? "" : "s");
    }
  } catch (const std::exception& e) {
    reason = StopReason::kError;
    message_ = e.what();
  } catch (...) {
    reason = StopReason::kError;
    message_ = "an unknown exception";
  }
  if (reason == StopReason::kError) {
    // The coils first; then the record, which may be what failed.
    parts_.driver.safeStop();
    try {
      reportStop(k, reason, observer, result);
    } catch (...) {
      // The first error is the one reported; this one follows from it.
    }
  }
  parts_.driver.safeStop();
  result.reason = reason;
  result.message = message_;
  result.dropped_frames = parts_.source.droppedFrames();
  result.driver = parts_.driver.status();
  for (int c = 0; c < kNumCoils; ++c) result.coil_dead_at_s[static_cast<size_t>(c)] = health_.deadSince(c);
  return result;
}

}  // namespace ferro::hardware
