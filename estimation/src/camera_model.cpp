#include "ferro/estimation/camera_model.hpp"

namespace ferro::estimation {

CameraModel::CameraModel(const CameraSettings& settings)
    : m_per_px_(settings.mm_per_px * 1e-3),
      centre_px_(settings.centre_px),
      width_(settings.width_px),
      height_(settings.height_px) {}

Vec2 CameraModel::toPixel(const Vec2& world_m) const {
  return centre_px_ + flipDirection(world_m) / m_per_px_;
}

Vec2 CameraModel::toWorld(const Vec2& pixel) const { return flipDirection(pixel - centre_px_) * m_per_px_; }

}  // namespace ferro::estimation
