#pragma once
// The summary of one run (design §8 summary.json): errors on the plant's true state, currents,
// power and timing. Every key is always written; null where a metric does not apply.

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ferro/hardware/rig_loop.hpp"
#include "ferro/model/types.hpp"

namespace ferro::app {

/// Linear-interpolated percentile (q in [0, 1]) of unsorted values; NaN when empty.
double percentile(std::vector<double> values, double q);
/// A metric for summary.json: the number, or null when it is not finite (nothing measured).
nlohmann::json orNull(double value);

struct RunInfo {
  std::string scenario;
  std::string controller;
  std::uint64_t seed = 0;
  double duration_s = 0.0;
  double cycle_s = 0.0;
  bool has_angle_reference = false;
  bool transport = false;
};

class RunMetrics {
 public:
  RunMetrics(const RunInfo& info, int expected_cycles);

  void addCycle(const Currents& currents, double power_w, double solve_ms, double cycle_ms, bool fallback,
                bool deadline_miss, bool tracker_lost);
  /// The rig loop's per-stage wall times of one cycle.
  void addStages(const hardware::StageTimes& stages);
  /// Tracking errors are only counted after the settle time.
  /// The droplet's position less its reference's [m].
  void addDropletError(const Vec2& error_m);
  void addAngleError(double error_rad);
  /// One settled cycle with a deformation reference: whether its axis (or σ, where it has a
  /// tolerance) was outside the reference's tolerance; summed into tolerance_violation_s.
  void addToleranceCheck(bool violated);
  void addBallError(double error_m);
  void setBallOutcome(double progress, bool completed, double time_to_complete_s, double speed_m_s);

  nlohmann::json summary() const;
  int cycles() const { return cycles_; }

 private:
  RunInfo info_;
  int cycles_ = 0;
  std::vector<double> droplet_error_mm_, angle_error_deg_, ball_error_mm_, solve_ms_, cycle_ms_;
  std::vector<double> grab_ms_, track_ms_, estimate_ms_, step_ms_, send_ms_;
  /// The largest error along either axis (the paper's Fig. 6 plots the errors per axis) [mm].
  double droplet_axis_max_mm_ = 0.0;
  double max_abs_current_a_ = 0.0;
  double power_sum_w_ = 0.0;
  double max_power_w_ = 0.0;
  int deadline_misses_ = 0;
  int fallbacks_ = 0;
  int tracker_lost_cycles_ = 0;
  int tolerance_violations_ = 0;
  bool has_ball_outcome_ = false;
  double ball_progress_ = 0.0;
  bool completed_ = false;
  double time_to_complete_s_ = 0.0;
  double ball_speed_m_s_ = 0.0;
};

}  // namespace ferro::app
