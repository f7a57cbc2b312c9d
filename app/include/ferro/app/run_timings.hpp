#pragma once
// The timing of one run as RunRecorder saw it, cycle by cycle: what `ferro bench` pools over
// its runs (design §9). The same numbers go to log.csv's solve_ms, cycle_ms, iterations,
// trial_points, regularized and virtual_ms columns, there rounded for the file.

#include <vector>

namespace ferro::app {

/// One solve: its wall time and its work (Command's counts).
struct SolveSample {
  double wall_ms = 0.0;
  int iterations = 0;
  int trial_points = 0;
  int regularized = 0;
  double virtual_ms = 0.0;
};

struct RunTimings {
  /// Every cycle's wall time, a stop's last cycle included [ms].
  std::vector<double> cycle_ms;
  /// Every cycle whose controller solved (all but the safe stops).
  std::vector<SolveSample> solves;
  /// Per solve, the cycle's time outside it (grab, track, estimate, send) [ms].
  std::vector<double> rest_ms;
};

}  // namespace ferro::app
