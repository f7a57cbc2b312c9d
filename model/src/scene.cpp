#include "ferro/model/scene.hpp"

#include <algorithm>
#include <cmath>

namespace ferro {

const char* colourName(ObjectColour colour) {
  switch (colour) {
    case ObjectColour::kRed:
      return "red";
    case ObjectColour::kGreen:
      return "green";
    case ObjectColour::kBlue:
      return "blue";
    case ObjectColour::kYellow:
      return "yellow";
    case ObjectColour::kWhite:
      return "white";
  }
  return "red";
}

const char* shapeName(ObjectShape shape) { return shape == ObjectShape::kDisc ? "disc" : "ball"; }

Vec2 Obstacle::nearestAxisPoint(const Vec2& p) const {
  const Vec2 along = to - from;
  const double length2 = along.squaredNorm();
  if (length2 <= 0.0) return from;
  const double t = std::clamp((p - from).dot(along) / length2, 0.0, 1.0);
  return from + t * along;
}

int Scene::indexOf(const std::string& id) const {
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (objects[i].id == id) return static_cast<int>(i);
  }
  return -1;
}

Scene oneBallScene(const Rig& rig) {
  Scene scene;
  SceneObject ball;
  ball.id = "ball";
  ball.shape = ObjectShape::kBall;
  ball.colour = ObjectColour::kRed;
  ball.diameter_m = rig.ball.diameter_m;
  ball.drag_n_s_per_m = rig.ball.drag_n_s_per_m;
  ball.friction_n = rig.ball.friction_n;
  scene.objects.push_back(ball);
  return scene;
}

SceneObject sizedObject(const Rig& rig, ObjectShape shape, double diameter_m) {
  SceneObject object;
  object.shape = shape;
  object.diameter_m = diameter_m;
  object.drag_n_s_per_m = rig.ball.drag_n_s_per_m * diameter_m / rig.ball.diameter_m;
  object.friction_n = rig.ball.friction_n * weightRelativeToRigBall(rig, shape, diameter_m);
  return object;
}

double weightRelativeToRigBall(const Rig& rig, ObjectShape shape, double diameter_m) {
  const double scale = diameter_m / rig.ball.diameter_m;
  return shape == ObjectShape::kBall ? scale * scale * scale : scale * scale;
}

}  // namespace ferro
