#pragma once
// What a manipulation task asks (issue 15; the paper's IV.C and Fig. 7, done there by hand):
// which objects of the scene end where. The scenario file's `task:` section is read into this
// by the app (docs/tasks.md has the schema); the task layer plans and runs it.
//   sort:     every object that matches a goal's selector ends inside that goal's region (the
//             first goal it matches);
//   arrange:  each named object ends within tolerance_m of its target;
//   separate: the named objects, which start touching, end at least min_gap_m apart.

#include <array>
#include <optional>
#include <vector>

#include "ferro/model/scene.hpp"
#include "ferro/model/types.hpp"

namespace ferro::tasks {

struct Region {
  Vec2 center = Vec2::Zero();
  double radius_m = 0.0;
  /// The point lies inside the region (on its edge counts).
  bool contains(const Vec2& p) const { return (p - center).norm() <= radius_m; }
};

/// Which objects a sort goal takes: every given criterion must hold; none given takes all.
struct ObjectSelector {
  std::optional<ObjectColour> colour;
  std::optional<ObjectShape> shape;
  /// Inclusive range of diameters [m].
  std::optional<std::array<double, 2>> diameter_m;

  bool matches(const SceneObject& object) const;
};

struct SortGoal {
  Region region;
  ObjectSelector select;
};

struct ArrangeTarget {
  /// Index into Scene::objects.
  int object = -1;
  Vec2 to = Vec2::Zero();
};

enum class ManipulationKind { kSort, kArrange, kSeparate };
const char* toString(ManipulationKind kind);

struct ManipulationTask {
  ManipulationKind kind = ManipulationKind::kSort;
  /// kSort.
  std::vector<SortGoal> goals;
  /// kArrange, and how close counts as there [m].
  std::vector<ArrangeTarget> targets;
  double tolerance_m = 0.3e-3;
  /// kSeparate: indices into Scene::objects, and the gap between surfaces they should end with [m].
  std::vector<int> separate;
  double min_gap_m = 2e-3;
  /// The pace objects are pushed and the droplet is moved at [m/s].
  double speed_m_s = 2e-3;
};

}  // namespace ferro::tasks
