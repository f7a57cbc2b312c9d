#include "ferro/model/camera_view.hpp"

#include <algorithm>
#include <cmath>

#include "ferro/model/rig.hpp"

namespace ferro {

double ViewRectangle::insideDistance(const Vec2& p) const {
  const Vec2 d = p - centre;
  const double c = std::cos(rotation_rad), s = std::sin(rotation_rad);
  const double along = c * d.x() + s * d.y();
  const double across = -s * d.x() + c * d.y();
  return std::min(half_width_m - std::abs(along), half_height_m - std::abs(across));
}

ViewRectangle ViewRectangle::inset(double margin_m) const {
  ViewRectangle smaller = *this;
  smaller.half_width_m = std::max(0.0, half_width_m - margin_m);
  smaller.half_height_m = std::max(0.0, half_height_m - margin_m);
  return smaller;
}

ViewRectangle cameraView(const CameraSettings& settings) {
  // An ideal pixel is centre_px + flip(R(rotation) world) / m_per_px (docs/rig.md, "The
  // camera"), so world = R(-rotation) flip(pixel - centre_px) m_per_px, and the image's x axis
  // lies along R(-rotation) e_x in the world.
  const double m_per_px = settings.mm_per_px * 1e-3;
  const Vec2 from_centre_px = Vec2(settings.width_px / 2.0, settings.height_px / 2.0) - settings.centre_px;
  const Vec2 flipped(from_centre_px.x(), -from_centre_px.y());
  const double c = std::cos(settings.rotation_rad), s = std::sin(settings.rotation_rad);
  ViewRectangle view;
  view.centre = m_per_px * Vec2(c * flipped.x() + s * flipped.y(), -s * flipped.x() + c * flipped.y());
  view.half_width_m = settings.width_px / 2.0 * m_per_px;
  view.half_height_m = settings.height_px / 2.0 * m_per_px;
  view.rotation_rad = -settings.rotation_rad;
  return view;
}

}  // namespace ferro
