#pragma once
// The camera lens (rig key `camera.lens`): OpenCV's pinhole model with radial and tangential
// distortion, applied to ideal pixel coordinates. An ideal pixel is where a lens without
// distortion would image a point; the lens moves it to the pixel the sensor records:
//
//   x = (u - c) / f,  r² = x·x,
//   x_d = x (1 + k1 r² + k2 r⁴ + k3 r⁶) + [2 p1 x y + p2 (r² + 2x²),  p1 (r² + 2y²) + 2 p2 x y],
//   image pixel = c + f x_d            (per axis: f = (fx, fy), c = (cx, cy)).
//
// The same numbers as cv::calibrateCamera's camera matrix and its five distortion coefficients.

#include <array>

#include "ferro/model/types.hpp"

namespace ferro {

struct LensSettings {
  /// Focal lengths fx, fy [px].
  Vec2 focal_px{1.0, 1.0};
  /// The optical axis's pixel, cx, cy.
  Vec2 principal_px{0.0, 0.0};
  /// k1, k2, p1, p2, k3 in OpenCV's order; all zero is an ideal lens.
  std::array<double, 5> distortion{};

  bool distorts() const;
};

/// The image pixel of ideal pixel `ideal_px`; with `jacobian`, also d image / d ideal there.
Vec2 distortPixel(const LensSettings& lens, const Vec2& ideal_px, Mat2* jacobian = nullptr);

/// The ideal pixel that the lens images at `image_px` (Newton's method on distortPixel).
/// False when it does not converge, which a lens that passed lensFoldsWithin never does inside
/// its image.
bool undistortPixel(const LensSettings& lens, const Vec2& image_px, Vec2& ideal_px);

/// Whether the distortion folds the image over, i.e. two ideal pixels land on one image pixel,
/// somewhere within the width x height image: walking out from the principal point along rays,
/// the map's Jacobian must stay non-singular until the image's edge is passed. A lens that folds
/// cannot be inverted there (high-order fits of wide lenses do this beyond the data).
bool lensFoldsWithin(const LensSettings& lens, int width_px, int height_px);

}  // namespace ferro
