#pragma once
// The part of the dish plane the camera sees: the image's rectangle mapped to the world through
// the rig's camera pose (an ideal lens). The droplet and the objects are found only inside it,
// so whatever plans where they go keeps them there (docs/tasks.md, "Where the droplet may go").

#include "ferro/model/types.hpp"

namespace ferro {

struct CameraSettings;

/// A rectangle in the world: its centre, half sides along its own axes, and the angle of its
/// first axis from the world's x axis.
struct ViewRectangle {
  Vec2 centre = Vec2::Zero();
  double half_width_m = 0.0;
  double half_height_m = 0.0;
  double rotation_rad = 0.0;

  /// How far p lies inside (negative: outside) [m].
  double insideDistance(const Vec2& p) const;
  /// The same rectangle with every side moved in by `margin_m` (half sides never below zero).
  ViewRectangle inset(double margin_m) const;
};

/// What the camera of `settings` sees of the dish plane, ignoring the lens's distortion.
ViewRectangle cameraView(const CameraSettings& settings);

}  // namespace ferro
