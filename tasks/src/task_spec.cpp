#include "ferro/tasks/task_spec.hpp"

namespace ferro::tasks {

bool ObjectSelector::matches(const SceneObject& object) const {
  if (colour && object.colour != *colour) return false;
  if (shape && object.shape != *shape) return false;
  if (diameter_m && (object.diameter_m < (*diameter_m)[0] || object.diameter_m > (*diameter_m)[1])) return false;
  return true;
}

const char* toString(ManipulationKind kind) {
  switch (kind) {
    case ManipulationKind::kSort:
      return "sort";
    case ManipulationKind::kArrange:
      return "arrange";
    case ManipulationKind::kSeparate:
      return "separate";
  }
  return "unknown";
}

}  // namespace ferro::tasks
