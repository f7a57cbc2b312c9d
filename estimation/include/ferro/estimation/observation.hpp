#pragma once
// What one camera frame shows, in world SI units: the tracker's output, the estimator's input.

#include <array>

#include "ferro/model/scene.hpp"
#include "ferro/model/types.hpp"

namespace ferro::estimation {

struct ObjectObservation {
  bool found = false;
  Vec2 position = Vec2::Zero();
};

struct Observation {
  /// When the frame was taken [s].
  double t_s = 0.0;
  /// The droplet was not found in this frame; the droplet fields are then meaningless.
  bool lost = true;
  /// 0..1: how well the blob matched the expected droplet (its area, how much of it is in view).
  double confidence = 0.0;
  Vec2 droplet_position = Vec2::Zero();
  /// Aspect ratio a/b >= 1.
  double droplet_sigma = 1.0;
  /// Unit long axis (axial: n and -n are the same shape).
  Vec2 droplet_axis = Vec2::UnitX();
  bool ball_found = false;
  Vec2 ball_position = Vec2::Zero();
  /// The scene's objects, indexed like Scene::objects, when the tracker knows the scene (0
  /// otherwise: then only the ball_ fields speak of a ball). ball_found and ball_position
  /// mirror object 0.
  int object_count = 0;
  std::array<ObjectObservation, kMaxObjects> objects{};
};

}  // namespace ferro::estimation
