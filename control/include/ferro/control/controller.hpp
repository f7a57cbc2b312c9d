#pragma once
// The interface every controller implements: from the current estimate to coil currents.

#include <chrono>
#include <string>
#include <vector>

#include "ferro/control/reference.hpp"
#include "ferro/model/estimate.hpp"
#include "ferro/model/types.hpp"

namespace ferro::control {

/// kPartial: the solve stopped early (out of time, or failed) after moving on from its start, and
/// the iterate it reached is used as the plan: as it is when it is consistent with the model, else
/// its controls rolled out through the model when that plan costs less than the start; kTimeout
/// and kFailed: this cycle's solve ran out of time or failed (see Command::fallback for what was
/// sent instead); kSafeStop: zero currents, nothing better was known.
/// kBraking: no solve; zero currents because the droplet runs faster than it was asked to
/// (NmpcSettings::brake_speed_m_s).
enum class SolveStatus { kOk, kSaturated, kPartial, kTimeout, kFailed, kSafeStop, kBraking };
const char* toString(SolveStatus status);

/// Where a ball transport is in the paper's state machine (III.B): A approach (round the ball to
/// the staging point behind it), B adjust (turn and shift for the push; the PID's, the NMPC
/// chooses angle and shift within its push), C push, and done; kNone for a task that is not a
/// transport.
enum class TaskPhase { kNone, kApproach, kAdjust, kPush, kDone };
/// "" for kNone, else "approach", "adjust", "push", "done".
const char* toString(TaskPhase phase);

struct Command {
  /// Currents to apply, always within the rig limit.
  Currents currents = Currents::Zero();
  SolveStatus status = SolveStatus::kOk;
  /// The currents come from an earlier plan because this cycle's solve failed or timed out.
  bool fallback = false;
  /// Wall-clock time of the step [ms].
  double solve_ms = 0.0;
  int iterations = 0;
  /// The solve's work: line-search trial points, regularised iterations, and its modelled time
  /// on the reference machine (WorkCost; the virtual budget's clock) [ms]. Zero for controllers
  /// that do not solve.
  int trial_points = 0;
  int regularized = 0;
  double virtual_ms = 0.0;
  /// Predicted droplet positions over the horizon (empty for controllers that do not predict).
  std::vector<Vec2> predicted;
  /// Predicted ball positions over the same horizon, x_0 first (empty for controllers that do
  /// not predict a ball).
  std::vector<Vec2> predicted_ball;
  TaskPhase phase = TaskPhase::kNone;
};

/// Wall time since `since` [ms], for Command::solve_ms.
inline double elapsedMs(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since).count();
}

class Controller {
 public:
  virtual ~Controller() = default;
  /// Computes the currents that will take effect at `t_s` from the estimate.
  virtual const Command& step(const Estimate& estimate, double t_s) = 0;
  /// Forgets all internal state (integrators, warm starts).
  virtual void reset() = 0;
  /// The rig loop found coil `coil` (0-based) dead: its current moves nothing from now on. A
  /// controller that plans on a model of the field takes the coil out of it; by default a
  /// controller keeps planning over all coils (the paper's PID, docs/rig-loop.md).
  virtual void takeOutCoil(int coil) { static_cast<void>(coil); }
  virtual std::string name() const = 0;
  /// The time-parameterised reference the droplet follows, for the rig loop's tracking-error
  /// interlock; null for a task without one (a transport steers the droplet by the ball).
  virtual const Reference* reference() const { return nullptr; }
};

}  // namespace ferro::control
