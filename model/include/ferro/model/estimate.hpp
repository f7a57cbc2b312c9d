#pragma once
// What the controllers know about the world at one cycle: the output of estimation (or, on the
// simulated rig without a camera, of the noisy delayed measurement).

#include "ferro/model/types.hpp"

namespace ferro {

struct Estimate {
  double t_s = 0.0;
  Vec2 droplet_position = Vec2::Zero();
  Vec2 droplet_velocity = Vec2::Zero();
  double droplet_sigma = 1.0;
  /// Unit long axis (axial).
  Vec2 droplet_axis = Vec2::UnitX();
  bool has_ball = false;
  Vec2 ball_position = Vec2::Zero();
  Vec2 ball_velocity = Vec2::Zero();
  /// The droplet could not be seen this cycle; the values are the last known ones.
  bool lost = false;
};

}  // namespace ferro
