#include "ferro/estimation/camera_model.hpp"

#include <cmath>
#include <limits>

#include <Eigen/LU>

namespace ferro::estimation {
namespace {

/// The flip between image rows (down) and world y (up); its own inverse.
Vec2 flip(const Vec2& v) { return Vec2(v.x(), -v.y()); }

}  // namespace

CameraModel::CameraModel(const CameraSettings& settings)
    : m_per_px_(settings.mm_per_px * 1e-3),
      centre_px_(settings.centre_px),
      cos_(std::cos(settings.rotation_rad)),
      sin_(std::sin(settings.rotation_rad)),
      rotated_(settings.rotation_rad != 0.0),
      lens_(settings.lens),
      distorted_(settings.lens.distorts()),
      width_(settings.width_px),
      height_(settings.height_px) {}

Vec2 CameraModel::toWorldDirection(const Vec2& ideal_direction) const {
  const Vec2 d = flip(ideal_direction);
  if (!rotated_) return d;
  // R(-rotation) undoes the turn that toImageDirection applies.
  return Vec2(cos_ * d.x() + sin_ * d.y(), -sin_ * d.x() + cos_ * d.y());
}

Vec2 CameraModel::toImageDirection(const Vec2& world_direction) const {
  if (!rotated_) return flip(world_direction);
  const Vec2& w = world_direction;
  return flip(Vec2(cos_ * w.x() - sin_ * w.y(), sin_ * w.x() + cos_ * w.y()));
}

Vec2 CameraModel::distort(const Vec2& ideal_px, Mat2* jacobian) const {
  if (distorted_) return distortPixel(lens_, ideal_px, jacobian);
  if (jacobian != nullptr) jacobian->setIdentity();
  return ideal_px;
}

Vec2 CameraModel::undistort(const Vec2& image_px, Mat2* jacobian) const {
  if (!distorted_) {
    if (jacobian != nullptr) jacobian->setIdentity();
    return image_px;
  }
  Vec2 ideal;
  if (!undistortPixel(lens_, image_px, ideal)) {
    if (jacobian != nullptr) jacobian->setConstant(std::numeric_limits<double>::quiet_NaN());
    return Vec2::Constant(std::numeric_limits<double>::quiet_NaN());
  }
  if (jacobian != nullptr) {
    Mat2 forward;
    distortPixel(lens_, ideal, &forward);
    *jacobian = forward.inverse();
  }
  return ideal;
}

}  // namespace ferro::estimation
