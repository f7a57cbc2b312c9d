#pragma once
// log.csv (design §8): one row per cycle, written and flushed as soon as the cycle ends so that
// a crash or a kill loses nothing already recorded. After the columns of the design come the
// rig loop's: the stage timings, overruns, lost frames and, in the last row of a run stopped
// early, why (docs/rig-loop.md); then the solver's work, and what the controller commanded
// (cmd_i1_a .. cmd_i5_a: equal to i1_a .. i5_a but in a dry run and on a stop), and the
// droplet's mobility and drag gains and each coil's gain the estimator identified (1 without
// adaptation). A scene of
// more than one object adds, after those, each object's true and estimated position
// (docs/scenes.md, "log.csv with many objects").

#include <array>
#include <cstdio>
#include <string>
#include <vector>

#include "ferro/model/scene.hpp"
#include "ferro/model/types.hpp"

namespace ferro::app {

struct CycleRecord {
  double t_s = 0.0;
  // The plant's true state (on the real rig what the camera saw; empty when it saw nothing).
  bool has_droplet = true;
  Vec2 droplet = Vec2::Zero();
  double droplet_angle_rad = 0.0;
  double droplet_sigma = 1.0;
  Vec2 estimate = Vec2::Zero();
  /// The gains the estimator handed to the controllers.
  double mobility_gain = 1.0;
  double drag_gain = 1.0;
  Currents coil_gains = Currents::Ones();
  bool has_ball = false;
  Vec2 ball = Vec2::Zero();
  Vec2 reference = Vec2::Zero();
  /// What was sent to the coils (zero in a dry run and on a stop).
  Currents currents = Currents::Zero();
  /// What the controller commanded.
  Currents commanded = Currents::Zero();
  double power_w = 0.0;
  double solve_ms = 0.0;
  const char* status = "";
  int iterations = 0;
  int trial_points = 0;
  int regularized = 0;
  double virtual_ms = 0.0;
  double ref_angle_deg = 0.0;
  bool has_ref_angle = false;
  double grab_ms = 0.0;
  double track_ms = 0.0;
  double estimate_ms = 0.0;
  double send_ms = 0.0;
  double cycle_ms = 0.0;
  bool overrun = false;
  /// The tracker did not find the droplet in this cycle's frame.
  bool lost = false;
  /// Empty, or why the run stopped (the last row).
  const char* stop = "";
  /// Each object's true (or, on the real rig, seen) and estimated position, indexed like the
  /// scene's objects; written only for a log of more than one object.
  std::array<bool, kMaxObjects> has_object{};
  std::array<Vec2, kMaxObjects> objects{};
  std::array<bool, kMaxObjects> has_object_estimate{};
  std::array<Vec2, kMaxObjects> object_estimates{};
};

class RunLog {
 public:
  /// Opens (truncates) the file and writes the header; throws std::runtime_error on failure.
  /// `object_ids`: the scene's objects; more than one adds their columns at the end.
  explicit RunLog(const std::string& path, const std::vector<std::string>& object_ids = {});
  ~RunLog();
  RunLog(const RunLog&) = delete;
  RunLog& operator=(const RunLog&) = delete;

  void write(const CycleRecord& record);

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
  /// Objects with columns of their own (0 unless the scene holds more than one).
  int object_columns_ = 0;
};

}  // namespace ferro::app
