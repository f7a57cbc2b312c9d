#pragma once
// Pixels <-> world (design §3, §6), from the rig file's camera: a scale and the pixel of the
// world origin. Image rows grow downwards and world y upwards. Pixel centres sit at integer
// coordinates, as in OpenCV: pixel (c, r) covers [c - 0.5, c + 0.5] x [r - 0.5, r + 0.5].

#include "ferro/model/rig.hpp"
#include "ferro/model/types.hpp"

namespace ferro::estimation {

class CameraModel {
 public:
  explicit CameraModel(const CameraSettings& settings);

  Vec2 toPixel(const Vec2& world_m) const;
  Vec2 toWorld(const Vec2& pixel) const;
  /// A direction in the image (x right, y down) as a world direction; the flip is its own
  /// inverse, so this also turns world directions into image ones.
  static Vec2 flipDirection(const Vec2& direction) { return Vec2(direction.x(), -direction.y()); }

  double metresPerPixel() const { return m_per_px_; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  double m_per_px_;
  Vec2 centre_px_;
  int width_;
  int height_;
};

}  // namespace ferro::estimation
