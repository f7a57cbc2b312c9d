#pragma once
// Coil currents over time for driving the coils by hand (`ferro coils`): a list of steps, each
// reached from the one before by a linear ramp (or at once) and held until the next begins,
// then zero at the end. Checked once when built: every current finite and within the rig's
// limit, the steps in time order. The plain data of a schedule; driveSchedule() plays it.

#include <string>
#include <vector>

#include "ferro/model/types.hpp"

namespace ferro::hardware {

struct CurrentStep {
  /// When the step begins [s from the start].
  double start_s = 0.0;
  /// Reached linearly from the step before (zero before the first) over this long [s]; 0: at
  /// once.
  double ramp_s = 0.0;
  /// Coil 1 first [A].
  Currents currents = Currents::Zero();
};

class CurrentSchedule {
 public:
  /// Throws std::invalid_argument naming the step (1-based) for a current that is not finite or
  /// beyond ±max_current_a, steps out of time order or overlapping ramps, an end before the
  /// last step has been reached, or no steps.
  CurrentSchedule(std::vector<CurrentStep> steps, double end_s, double max_current_a);

  /// `currents` held for hold_s, reached from zero over ramp_s and brought back to zero over
  /// ramp_s at the end (`ferro coils --set`).
  static CurrentSchedule hold(const Currents& currents, double hold_s, double ramp_s, double max_current_a);
  /// One coil (0-based) at current_a for pulse_s, at once (`ferro coils --pulse`).
  static CurrentSchedule pulse(int coil, double current_a, double pulse_s, double max_current_a);

  /// The currents at t_s: zero before the first step and from end_s on.
  Currents at(double t_s) const;
  /// The step in force at t_s (0-based; ramping towards it counts), or -1 before the first and
  /// from end_s on.
  int stepAt(double t_s) const;
  double endS() const { return end_s_; }
  const std::vector<CurrentStep>& steps() const { return steps_; }
  /// When step `index` stops: the next step's start, or the end.
  double stepEndS(int index) const;

 private:
  std::vector<CurrentStep> steps_;
  double end_s_;
};

}  // namespace ferro::hardware
