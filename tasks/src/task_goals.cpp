#include "ferro/tasks/task_goals.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

namespace ferro::tasks {
namespace {

void requireObject(const Scene& scene, int object, const char* what) {
  if (object < 0 || object >= static_cast<int>(scene.objects.size())) {
    throw std::invalid_argument(
        fmt::format("TaskGoals: {} names object {}, the scene has {}", what, object, scene.objects.size()));
  }
}

}  // namespace

TaskGoals::TaskGoals(const Scene& scene, const ManipulationTask& task)
    : task_(task), object_count_(static_cast<int>(scene.objects.size())) {
  if (object_count_ > kMaxObjects) throw std::invalid_argument("TaskGoals: more objects than kMaxObjects");
  sort_goal_.fill(-1);
  target_.fill(-1);
  for (int i = 0; i < object_count_; ++i)
    radius_[static_cast<size_t>(i)] = scene.objects[static_cast<size_t>(i)].diameter_m / 2.0;
  switch (task.kind) {
    case ManipulationKind::kSort:
      for (const SortGoal& goal : task.goals) {
        if (!(goal.region.radius_m > 0.0)) throw std::invalid_argument("TaskGoals: a sort region needs a radius > 0");
      }
      for (int i = 0; i < object_count_; ++i) {
        for (std::size_t g = 0; g < task.goals.size(); ++g) {
          if (task.goals[g].select.matches(scene.objects[static_cast<size_t>(i)])) {
            sort_goal_[static_cast<size_t>(i)] = static_cast<int>(g);
            concerned_[static_cast<size_t>(i)] = true;
            break;
          }
        }
      }
      break;
    case ManipulationKind::kArrange:
      if (!(task.tolerance_m > 0.0)) throw std::invalid_argument("TaskGoals: the tolerance must be > 0");
      for (std::size_t t = 0; t < task.targets.size(); ++t) {
        const int object = task.targets[t].object;
        requireObject(scene, object, "a target");
        if (concerned_[static_cast<size_t>(object)])
          throw std::invalid_argument("TaskGoals: an object has two targets");
        concerned_[static_cast<size_t>(object)] = true;
        target_[static_cast<size_t>(object)] = static_cast<int>(t);
      }
      break;
    case ManipulationKind::kSeparate:
      if (!(task.min_gap_m > 0.0)) throw std::invalid_argument("TaskGoals: the gap must be > 0");
      if (task.separate.size() < 2) throw std::invalid_argument("TaskGoals: separating needs two objects or more");
      for (int object : task.separate) {
        requireObject(scene, object, "separate");
        if (concerned_[static_cast<size_t>(object)]) throw std::invalid_argument("TaskGoals: an object named twice");
        concerned_[static_cast<size_t>(object)] = true;
      }
      break;
  }
  if (objectsTotal() == 0) throw std::invalid_argument("TaskGoals: the task concerns no object of the scene");
}

int TaskGoals::objectsTotal() const {
  return static_cast<int>(std::count(concerned_.begin(), concerned_.begin() + object_count_, true));
}

double TaskGoals::gap(int i, int j, const ObjectPositions& at) const {
  const std::size_t a = static_cast<size_t>(i), b = static_cast<size_t>(j);
  return (at[a] - at[b]).norm() - radius_[a] - radius_[b];
}

double TaskGoals::error(int object, const ObjectPositions& at) const {
  const std::size_t i = static_cast<size_t>(object);
  if (!concerned_[i]) return 0.0;
  const Vec2& p = at[i];
  switch (task_.kind) {
    case ManipulationKind::kSort: {
      const Region& region = task_.goals[static_cast<size_t>(sort_goal_[i])].region;
      return std::max(0.0, (p - region.center).norm() - region.radius_m);
    }
    case ManipulationKind::kArrange:
      return (p - task_.targets[static_cast<size_t>(target_[i])].to).norm();
    case ManipulationKind::kSeparate: {
      double lacking = 0.0;
      for (int other : task_.separate) {
        if (other == object) continue;
        lacking = std::max(lacking, task_.min_gap_m - gap(object, other, at));
      }
      return lacking;
    }
  }
  return 0.0;
}

bool TaskGoals::inGoal(int object, const ObjectPositions& at) const {
  const double e = error(object, at);
  return task_.kind == ManipulationKind::kArrange ? e <= task_.tolerance_m : e <= 0.0;
}

bool TaskGoals::complete(const ObjectPositions& at) const {
  for (int i = 0; i < object_count_; ++i) {
    if (concerned_[static_cast<size_t>(i)] && !inGoal(i, at)) return false;
  }
  return true;
}

}  // namespace ferro::tasks
