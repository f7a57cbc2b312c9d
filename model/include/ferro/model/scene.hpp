#pragma once
// What lies in the dish besides the droplet (issue 15): up to kMaxObjects movable objects
// (balls and discs of their own size, colour, drag and friction, each with an id) and static
// obstacles (walls and posts). The Scene is the immutable description; where each object is
// and how fast it moves is state (ObjectState in PlantState, estimation::Observation and
// Estimate), kept in fixed-capacity arrays indexed like Scene::objects so that the hot path
// never allocates. An object's index is its identity in the loop; its id names it in files.

#include <array>
#include <string>
#include <vector>

#include "ferro/model/rig.hpp"
#include "ferro/model/types.hpp"

namespace ferro {

/// The most objects a scene holds: the paper's sorting task (Fig. 7(f), (g)) has about eight.
inline constexpr int kMaxObjects = 10;
/// The most obstacles: every one is checked against every body at each plant sub-step.
inline constexpr int kMaxObstacles = 20;

enum class ObjectShape { kBall, kDisc };
enum class ObjectColour { kRed, kGreen, kBlue, kYellow, kWhite };

/// The name of a colour or shape as scenario files spell it.
const char* colourName(ObjectColour colour);
const char* shapeName(ObjectShape shape);

struct SceneObject {
  std::string id;
  ObjectShape shape = ObjectShape::kBall;
  ObjectColour colour = ObjectColour::kRed;
  double diameter_m = 2e-3;
  /// Over-damped translational drag on the dish floor [N s/m].
  double drag_n_s_per_m = 2e-4;
  /// Friction force a push must overcome [N].
  double friction_n = 5e-9;
};

/// A static obstacle: the set of points within `radius_m` of the segment from..to. A wall is a
/// segment with thickness 2 radius_m (its ends rounded); a post is a disc (from == to).
struct Obstacle {
  enum class Kind { kWall, kPost };
  Kind kind = Kind::kPost;
  Vec2 from = Vec2::Zero();
  Vec2 to = Vec2::Zero();
  double radius_m = 0.0;

  /// The obstacle's point nearest to p (on its centre segment).
  Vec2 nearestAxisPoint(const Vec2& p) const;
};

struct Scene {
  std::vector<SceneObject> objects;
  std::vector<Obstacle> obstacles;

  /// The index of the object with this id, -1 when there is none.
  int indexOf(const std::string& id) const;
  bool empty() const { return objects.empty() && obstacles.empty(); }
};

/// The scene of the one-ball tasks: the rig's ball, red, with id "ball".
Scene oneBallScene(const Rig& rig);

/// The drag and friction of an object of this shape and diameter, scaled from the rig's ball
/// (docs/plant.md): drag with the diameter (Stokes), friction with the weight — the diameter
/// cubed for a ball, squared for a disc (a disc of any diameter is as thin as the ball's).
SceneObject sizedObject(const Rig& rig, ObjectShape shape, double diameter_m);

/// The weight (less buoyancy) of an object of this shape and diameter as a multiple of the rig's
/// ball's, by the same law: what its friction and the floor's slopes scale with.
double weightRelativeToRigBall(const Rig& rig, ObjectShape shape, double diameter_m);

/// Where one object is and how it moves (SI), indexed like Scene::objects.
struct ObjectState {
  Vec2 position = Vec2::Zero();
  Vec2 velocity = Vec2::Zero();
  /// Contact force of the droplet on the object at the end of the last step [N].
  Vec2 contact_force = Vec2::Zero();
};

using ObjectStates = std::array<ObjectState, kMaxObjects>;

}  // namespace ferro
