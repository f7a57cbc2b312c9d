#pragma once
// How a manipulation task went (summary.json, docs/tasks.md): whether every object the task is
// about ended in its goal and when that first held for good, each object's final error, which
// objects were disturbed — moved more than disturbed_m while no step was meant to move them —,
// and each push's cross-track error (the pushed object's distance from the push's path, from
// its first move on). Fed every cycle with the objects' positions (the plant's true ones on the
// simulated rig) and the step under way.

#include <array>
#include <string>
#include <vector>

#include "ferro/model/scene.hpp"
#include "ferro/tasks/task_goals.hpp"
#include "ferro/tasks/task_planner.hpp"

namespace ferro::tasks {

struct PushRecord {
  int step = 0;
  StepKind kind = StepKind::kPush;
  int object = -1;
  double start_s = 0.0;
  double end_s = 0.0;
  /// Over the samples after the object first moved (none: samples 0, both 0).
  double cross_track_rms_m = 0.0;
  double cross_track_max_m = 0.0;
  int samples = 0;
  double sum_squares_m2 = 0.0;
};

struct ObjectResult {
  std::string id;
  /// The task is about it.
  bool concerned = false;
  bool in_goal = false;
  double final_error_m = 0.0;
  bool disturbed = false;
};

class TaskOutcome {
 public:
  /// The object counts as moved once this far from where it was when it was first seen [m].
  static constexpr double kFirstMoveM = 0.2e-3;

  /// `goals` must outlive the outcome.
  TaskOutcome(const Scene& scene, const TaskGoals& goals, double disturbed_m = 0.5e-3);

  /// The objects at t; `step` the step under way (null for none) and `step_number` its number
  /// (TaskController::stepsStarted()).
  void observe(double t_s, const ObjectPositions& at, const TaskStep* step, int step_number);

  bool completed() const { return complete_; }
  /// When the task last became complete (and stayed so to the end) [s]; NaN when it is not.
  double timeToComplete() const;
  int objectsTotal() const { return goals_.objectsTotal(); }
  int objectsDone() const;
  int disturbed() const;
  std::vector<ObjectResult> objects() const;
  /// The pushes and sweeps, in order.
  const std::vector<PushRecord>& pushes() const { return pushes_; }

 private:
  const TaskGoals& goals_;
  std::vector<std::string> ids_;
  double disturbed_m_;
  bool started_ = false;
  bool complete_ = false;
  double complete_since_s_ = 0.0;
  ObjectPositions at_{};
  /// Where each object was when no step last meant to move it.
  ObjectPositions anchor_{};
  std::array<bool, kMaxObjects> disturbed_{};
  std::vector<PushRecord> pushes_;
  int last_step_ = 0;
  Vec2 push_start_ = Vec2::Zero();
  bool push_moved_ = false;
  std::vector<Vec2> push_path_;
};

}  // namespace ferro::tasks
