#pragma once
// What the controllers know about the world at one cycle: the output of estimation::Estimator,
// predicted to the time the next currents take effect.

#include <array>

#include "ferro/model/scene.hpp"
#include "ferro/model/types.hpp"

namespace ferro {

/// One object's estimated state, indexed like the scene's objects (Scene::objects, whose ids
/// name them).
struct ObjectEstimate {
  /// The object has been seen: its track has started.
  bool tracked = false;
  /// Not seen for too long; position and velocity are predictions from the last sighting.
  bool lost = false;
  Vec2 position = Vec2::Zero();
  Vec2 velocity = Vec2::Zero();
};

struct Estimate {
  /// The time the state describes [s].
  double t_s = 0.0;
  Vec2 droplet_position = Vec2::Zero();
  /// Covariance of droplet_position [m²] (zero when unknown).
  Mat2 droplet_position_covariance = Mat2::Zero();
  Vec2 droplet_velocity = Vec2::Zero();
  /// Estimated force on the droplet that the actuation model does not explain [N] (zero when
  /// the estimator does not estimate it); model-based controllers add it to their prediction.
  Vec2 disturbance_force = Vec2::Zero();
  /// The droplet's mobility (force over drag) and drag as multiples of the rig file's,
  /// identified online (1 while not excited, or without adaptation); model-based controllers
  /// plan with the force coefficient times mobility_gain * drag_gain and the drag times drag_gain.
  double mobility_gain = 1.0;
  double drag_gain = 1.0;
  /// Each coil's field as a multiple of the calibration's, identified online from the
  /// droplet's axis (1 while not excited); the controllers' map is scaled by them.
  Currents coil_gains = Currents::Ones();
  double droplet_sigma = 1.0;
  /// Unit long axis (axial).
  Vec2 droplet_axis = Vec2::UnitX();
  bool has_ball = false;
  Vec2 ball_position = Vec2::Zero();
  Vec2 ball_velocity = Vec2::Zero();
  /// Every object of the scene the tracker watches; has_ball and the ball_ fields mirror
  /// object 0 (objects[0].tracked, .position, .velocity).
  int object_count = 0;
  std::array<ObjectEstimate, kMaxObjects> objects{};
  /// The droplet has not been seen for too long (or not yet); the values are predictions from
  /// the last sighting.
  bool lost = false;
};

}  // namespace ferro
