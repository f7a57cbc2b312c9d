#pragma once
// Small scenes for the task layer's tests, on the paper rig.

#include <string>
#include <vector>

#include "ferro/model/rig.hpp"
#include "ferro/model/scene.hpp"
#include "ferro/tasks/task_goals.hpp"

namespace ferro::tasks::test {

inline Vec2 mm(double x, double y) { return Vec2(x, y) * 1e-3; }

inline SceneObject object(const Rig& rig, const std::string& id, ObjectColour colour, double diameter_mm,
                          ObjectShape shape = ObjectShape::kBall) {
  SceneObject o = sizedObject(rig, shape, diameter_mm * 1e-3);
  o.id = id;
  o.colour = colour;
  return o;
}

inline Obstacle wall(Vec2 from, Vec2 to, double thickness_mm) {
  Obstacle w;
  w.kind = Obstacle::Kind::kWall;
  w.from = from;
  w.to = to;
  w.radius_m = thickness_mm * 1e-3 / 2.0;
  return w;
}

inline Obstacle post(Vec2 at, double diameter_mm) {
  Obstacle p;
  p.kind = Obstacle::Kind::kPost;
  p.from = p.to = at;
  p.radius_m = diameter_mm * 1e-3 / 2.0;
  return p;
}

/// r1 between two posts, and a disc n1 of 3 mm beside them.
inline Scene discBehindBetweenPosts(const Rig& rig) {
  Scene scene;
  scene.objects = {object(rig, "r1", ObjectColour::kRed, 2.0),
                   object(rig, "n1", ObjectColour::kWhite, 3.0, ObjectShape::kDisc)};
  scene.obstacles = {post(Vec2(1.5e-3, 5e-3), 3.0), post(Vec2(1.5e-3, -5e-3), 3.0)};
  return scene;
}

inline ObjectPositions positions(const std::vector<Vec2>& at) {
  ObjectPositions p{};
  for (std::size_t i = 0; i < at.size(); ++i) p[i] = at[i];
  return p;
}

inline std::array<bool, kMaxObjects> allSeen(int n) {
  std::array<bool, kMaxObjects> seen{};
  for (int i = 0; i < n; ++i) seen[static_cast<size_t>(i)] = true;
  return seen;
}

}  // namespace ferro::tasks::test
