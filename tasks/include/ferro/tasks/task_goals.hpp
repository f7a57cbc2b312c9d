#pragma once
// Where the task wants each object of the scene, in one place for the planner (what to aim at,
// what is finished) and for the outcome a run reports (in_goal, final_error_mm): the same
// judgement for both, so a run cannot plan to one goal and be scored against another.

#include <array>

#include "ferro/model/scene.hpp"
#include "ferro/tasks/task_spec.hpp"

namespace ferro::tasks {

/// Positions of the scene's objects, indexed like Scene::objects.
using ObjectPositions = std::array<Vec2, kMaxObjects>;

class TaskGoals {
 public:
  /// Throws std::invalid_argument for a task that names an object outside the scene, names one
  /// twice, has no object to work on, or a region or gap that is not positive.
  TaskGoals(const Scene& scene, const ManipulationTask& task);

  const ManipulationTask& task() const { return task_; }
  int objectCount() const { return object_count_; }
  /// The task is about this object (sort: it matches a goal; arrange: it has a target;
  /// separate: it is named).
  bool concerns(int object) const { return concerned_[static_cast<size_t>(object)]; }
  int objectsTotal() const;
  /// kSort: the goal the object goes to (the first it matches), -1 for none.
  int sortGoalOf(int object) const { return sort_goal_[static_cast<size_t>(object)]; }
  /// kArrange: its target, -1 for none.
  int targetOf(int object) const { return target_[static_cast<size_t>(object)]; }

  /// How far the object is from what the task wants [m], 0 when it is there: outside its
  /// region (sort), from its target (arrange), the gap it lacks to the nearest other named
  /// object (separate). 0 for an object the task is not about.
  double error(int object, const ObjectPositions& at) const;
  /// error() is 0 (arrange: within the tolerance).
  bool inGoal(int object, const ObjectPositions& at) const;
  /// Every object the task is about is in its goal.
  bool complete(const ObjectPositions& at) const;

  double radius(int object) const { return radius_[static_cast<size_t>(object)]; }
  /// The gap between the surfaces of objects i and j [m] (negative where they overlap).
  double gap(int i, int j, const ObjectPositions& at) const;

 private:
  ManipulationTask task_;
  int object_count_ = 0;
  std::array<bool, kMaxObjects> concerned_{};
  std::array<int, kMaxObjects> sort_goal_{};
  std::array<int, kMaxObjects> target_{};
  std::array<double, kMaxObjects> radius_{};
};

}  // namespace ferro::tasks
