#pragma once
// What the console shows of one cycle: a copy of the cycle's report made on the loop's thread
// into buffers sized once (the image, the plan), so that publishing allocates nothing.

#include <array>
#include <cstdint>

#include <opencv2/core.hpp>

#include "ferro/control/controller.hpp"
#include "ferro/estimation/observation.hpp"
#include "ferro/hardware/coil_driver.hpp"
#include "ferro/hardware/rig_loop.hpp"
#include "ferro/model/estimate.hpp"
#include "ferro/model/plant.hpp"

namespace ferro::console {

/// Longest plan shown: the NMPC's horizon has far fewer nodes.
constexpr int kMaxPlanPoints = 64;

struct LiveSnapshot {
  long cycle = -1;
  double t_s = 0.0;
  /// The camera image of the cycle (8-bit BGR), when the run has one.
  bool has_frame = false;
  cv::Mat frame;
  estimation::Observation seen;
  Estimate estimate;
  /// The simulated rig's true state; has_truth false on the real rig.
  bool has_truth = false;
  PlantState truth;
  Currents commanded = Currents::Zero();
  Currents sent = Currents::Zero();
  control::SolveStatus status = control::SolveStatus::kOk;
  bool fallback = false;
  int iterations = 0;
  double solve_ms = 0.0;
  double cycle_ms = 0.0;
  bool overrun = false;
  /// The reference point now and whether there is one (a track task's).
  bool has_reference = false;
  Vec2 reference = Vec2::Zero();
  std::array<Vec2, kMaxPlanPoints> planned{};
  int planned_count = 0;
  /// The ball's planned path over the same horizon (a transport NMPC's), x_0 first.
  std::array<Vec2, kMaxPlanPoints> planned_ball{};
  int planned_ball_count = 0;
  /// Where a transport is in the paper's state machine; kNone for other tasks.
  control::TaskPhase phase = control::TaskPhase::kNone;
  /// The coils the loop has found dead.
  std::array<bool, kNumCoils> coil_dead{};
  hardware::DriverStatus link;
  hardware::StopReason stop = hardware::StopReason::kNone;
  /// The operator task in force (0: the run's own task).
  int task_id = 0;
  /// Fallbacks, overruns and dropped frames so far (counted by the publisher: each slot of the
  /// handoff is filled afresh).
  std::int64_t fallbacks = 0;
  std::int64_t overruns = 0;
  std::int64_t dropped_frames = 0;
};

/// An empty snapshot whose image buffer fits frames of the given size.
LiveSnapshot sizedSnapshot(int width_px, int height_px);

/// Copies the report into `out` (reusing its buffers), all but the counts. `task_id` is the task
/// in force.
void fillSnapshot(const hardware::CycleReport& report, const hardware::DriverStatus& link, int task_id,
                  LiveSnapshot& out);

}  // namespace ferro::console
