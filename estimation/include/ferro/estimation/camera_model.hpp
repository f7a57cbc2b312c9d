#pragma once
// Pixels <-> world (design §3, §6), from the rig file's camera: the pose of the dish plane as a
// similarity (scale, rotation and the pixel of the world origin) into ideal pixels, and the
// lens's distortion from ideal pixels to the pixels the sensor records (ferro/model/lens.hpp).
// Image rows grow downwards and world y upwards. Pixel centres sit at integer coordinates, as in
// OpenCV: pixel (c, r) covers [c - 0.5, c + 0.5] x [r - 0.5, r + 0.5].
//
// With an ideal lens and no rotation (the paper rig) this is the scale and offset alone, and
// every function computes exactly what that pair does.

#include "ferro/model/rig.hpp"
#include "ferro/model/types.hpp"

namespace ferro::estimation {

class CameraModel {
 public:
  explicit CameraModel(const CameraSettings& settings);

  /// The image pixel of a point of the dish plane.
  Vec2 toPixel(const Vec2& world_m) const { return distort(toIdeal(world_m)); }
  /// The point of the dish plane imaged at `pixel`; not finite when the lens cannot be undone
  /// there (far outside the image).
  Vec2 toWorld(const Vec2& pixel) const { return idealToWorld(undistort(pixel)); }

  /// The similarity alone: world <-> ideal pixels.
  Vec2 toIdeal(const Vec2& world_m) const { return centre_px_ + toImageDirection(world_m) / m_per_px_; }
  Vec2 idealToWorld(const Vec2& ideal_px) const { return toWorldDirection(ideal_px - centre_px_) * m_per_px_; }
  /// The lens alone: ideal pixel -> image pixel (with d image / d ideal), and back (with
  /// d ideal / d image: how a small shape recorded there looks to an ideal lens).
  Vec2 distort(const Vec2& ideal_px, Mat2* jacobian = nullptr) const;
  Vec2 undistort(const Vec2& image_px, Mat2* jacobian = nullptr) const;

  /// A direction in ideal pixels (x right, y down) as a world direction, and back: the
  /// similarity turns every direction alike.
  Vec2 toWorldDirection(const Vec2& ideal_direction) const;
  Vec2 toImageDirection(const Vec2& world_direction) const;

  bool distorted() const { return distorted_; }
  double metresPerPixel() const { return m_per_px_; }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  double m_per_px_;
  Vec2 centre_px_;
  /// cos, sin of the rotation; rotated_ is false for exactly none.
  double cos_;
  double sin_;
  bool rotated_;
  LensSettings lens_;
  bool distorted_;
  int width_;
  int height_;
};

}  // namespace ferro::estimation
