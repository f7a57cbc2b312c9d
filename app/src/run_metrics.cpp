#include "ferro/app/run_metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ferro::app {
namespace {

using nlohmann::json;

double rms(const std::vector<double>& v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  double s = 0.0;
  for (double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}

double maxOf(const std::vector<double>& v) {
  return v.empty() ? std::numeric_limits<double>::quiet_NaN() : *std::max_element(v.begin(), v.end());
}

json errorStats(const std::vector<double>& v, bool applies) {
  if (!applies || v.empty()) return json{{"rms", nullptr}, {"p95", nullptr}, {"max", nullptr}};
  return json{{"rms", orNull(rms(v))}, {"p95", orNull(percentile(v, 0.95))}, {"max", orNull(maxOf(v))}};
}

json timingStats(const std::vector<double>& v) {
  return json{{"p50", orNull(percentile(v, 0.5))}, {"p99", orNull(percentile(v, 0.99))}, {"max", orNull(maxOf(v))}};
}

}  // namespace

json orNull(double value) { return std::isfinite(value) ? json(value) : json(nullptr); }

double percentile(std::vector<double> values, double q) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double pos = q * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  return values[lo] + (pos - static_cast<double>(lo)) * (values[hi] - values[lo]);
}

RunMetrics::RunMetrics(const RunInfo& info, int expected_cycles) : info_(info) {
  const auto n = static_cast<std::size_t>(std::max(expected_cycles, 0));
  for (auto* v : {&droplet_error_mm_, &angle_error_deg_, &ball_error_mm_, &solve_ms_, &cycle_ms_, &grab_ms_, &track_ms_,
                  &estimate_ms_, &step_ms_, &send_ms_}) {
    v->reserve(n);
  }
}

void RunMetrics::addCycle(const Currents& currents, double power_w, double solve_ms, double cycle_ms, bool fallback,
                          bool deadline_miss, bool tracker_lost) {
  ++cycles_;
  max_abs_current_a_ = std::max(max_abs_current_a_, currents.cwiseAbs().maxCoeff());
  power_sum_w_ += power_w;
  max_power_w_ = std::max(max_power_w_, power_w);
  solve_ms_.push_back(solve_ms);
  cycle_ms_.push_back(cycle_ms);
  fallbacks_ += fallback ? 1 : 0;
  deadline_misses_ += deadline_miss ? 1 : 0;
  tracker_lost_cycles_ += tracker_lost ? 1 : 0;
}

void RunMetrics::addStages(const hardware::StageTimes& stages) {
  grab_ms_.push_back(stages.grab_ms);
  track_ms_.push_back(stages.track_ms);
  estimate_ms_.push_back(stages.estimate_ms);
  step_ms_.push_back(stages.solve_ms);
  send_ms_.push_back(stages.send_ms);
}

void RunMetrics::addDropletError(const Vec2& error_m) {
  droplet_error_mm_.push_back(error_m.norm() * 1e3);
  droplet_axis_max_mm_ = std::max(droplet_axis_max_mm_, error_m.cwiseAbs().maxCoeff() * 1e3);
}
void RunMetrics::addAngleError(double error_rad) { angle_error_deg_.push_back(std::abs(error_rad) * 180.0 / M_PI); }
void RunMetrics::addToleranceCheck(bool violated) { tolerance_violations_ += violated ? 1 : 0; }
void RunMetrics::addBallError(double error_m) { ball_error_mm_.push_back(error_m * 1e3); }

void RunMetrics::setBallOutcome(double progress, bool completed, double time_to_complete_s, double speed_m_s) {
  has_ball_outcome_ = true;
  ball_progress_ = progress;
  completed_ = completed;
  time_to_complete_s_ = time_to_complete_s;
  ball_speed_m_s_ = speed_m_s;
}

json RunMetrics::summary() const {
  json s;
  s["scenario"] = info_.scenario;
  s["controller"] = info_.controller;
  s["seed"] = info_.seed;
  s["duration_s"] = info_.duration_s;
  s["cycles"] = cycles_;
  s["droplet_error_mm"] = errorStats(droplet_error_mm_, true);
  s["droplet_error_mm"]["axis_max"] = droplet_error_mm_.empty() ? json(nullptr) : json(droplet_axis_max_mm_);
  json angle = errorStats(angle_error_deg_, info_.has_angle_reference);
  angle.erase("p95");
  s["angle_error_deg"] = angle;
  s["tolerance_violation_s"] = info_.has_angle_reference ? json(tolerance_violations_ * info_.cycle_s) : json(nullptr);
  s["ball_error_mm"] = errorStats(ball_error_mm_, info_.transport);
  const bool ball = info_.transport && has_ball_outcome_;
  s["ball_progress"] = ball ? json(ball_progress_) : json(nullptr);
  s["completed"] = ball ? json(completed_) : json(nullptr);
  s["time_to_complete_s"] = ball && completed_ ? json(time_to_complete_s_) : json(nullptr);
  s["ball_speed_mm_s"] = ball ? orNull(ball_speed_m_s_ * 1e3) : json(nullptr);
  s["max_abs_current_a"] = max_abs_current_a_;
  s["mean_power_w"] = cycles_ > 0 ? power_sum_w_ / cycles_ : 0.0;
  s["max_power_w"] = max_power_w_;
  s["solve_ms"] = timingStats(solve_ms_);
  s["cycle_ms"] = timingStats(cycle_ms_);
  s["deadline_misses"] = deadline_misses_;
  s["fallbacks"] = fallbacks_;
  s["tracker_lost_cycles"] = tracker_lost_cycles_;
  s["stage_ms"] = json{{"grab", timingStats(grab_ms_)},
                       {"track", timingStats(track_ms_)},
                       {"estimate", timingStats(estimate_ms_)},
                       {"solve", timingStats(step_ms_)},
                       {"send", timingStats(send_ms_)}};
  return s;
}

}  // namespace ferro::app
