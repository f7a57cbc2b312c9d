#include "ferro/model/lens.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

namespace ferro {
namespace {

/// Newton's method stops when the image pixel is matched this closely [px]: far below what
/// any tracker resolves, and still well above the rounding of pixel coordinates.
constexpr double kUndistortTolerancePx = 1e-9;
constexpr int kUndistortMaxIterations = 30;
/// The fold check walks each ray in steps this long [ideal px] ...
constexpr double kFoldStepPx = 0.5;
/// ... along this many rays.
constexpr int kFoldRays = 360;
/// A ray that has not left the image after this many image diagonals never will: the lens
/// squeezes the periphery so hard that the image's corners lie beyond anything it maps.
constexpr double kFoldReachDiagonals = 10.0;

}  // namespace

bool LensSettings::distorts() const {
  return std::any_of(distortion.begin(), distortion.end(), [](double k) { return k != 0.0; });
}

Vec2 distortPixel(const LensSettings& lens, const Vec2& ideal_px, Mat2* jacobian) {
  const double k1 = lens.distortion[0], k2 = lens.distortion[1], p1 = lens.distortion[2], p2 = lens.distortion[3],
               k3 = lens.distortion[4];
  const double x = (ideal_px.x() - lens.principal_px.x()) / lens.focal_px.x();
  const double y = (ideal_px.y() - lens.principal_px.y()) / lens.focal_px.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const double xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
  const double yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
  if (jacobian != nullptr) {
    // d radial / d(r²), and the normalised coordinates' Jacobian scaled back to pixels.
    const double slope = k1 + r2 * (2.0 * k2 + 3.0 * k3 * r2);
    Mat2 n;
    n(0, 0) = radial + 2.0 * x * x * slope + 2.0 * p1 * y + 6.0 * p2 * x;
    n(0, 1) = 2.0 * x * y * slope + 2.0 * p1 * x + 2.0 * p2 * y;
    n(1, 0) = n(0, 1);
    n(1, 1) = radial + 2.0 * y * y * slope + 6.0 * p1 * y + 2.0 * p2 * x;
    const Vec2& f = lens.focal_px;
    *jacobian << n(0, 0), n(0, 1) * f.x() / f.y(), n(1, 0) * f.y() / f.x(), n(1, 1);
  }
  return Vec2(lens.principal_px.x() + lens.focal_px.x() * xd, lens.principal_px.y() + lens.focal_px.y() * yd);
}

bool undistortPixel(const LensSettings& lens, const Vec2& image_px, Vec2& ideal_px) {
  Vec2 u = image_px;
  Mat2 jacobian;
  for (int i = 0; i < kUndistortMaxIterations; ++i) {
    const Vec2 error = distortPixel(lens, u, &jacobian) - image_px;
    if (!error.allFinite()) return false;
    if (error.norm() <= kUndistortTolerancePx) {
      ideal_px = u;
      return true;
    }
    const double det = jacobian.determinant();
    if (!(det > 0.0)) return false;
    u -= jacobian.inverse() * error;
  }
  return false;
}

bool lensFoldsWithin(const LensSettings& lens, int width_px, int height_px) {
  if (!lens.distorts()) return false;
  const Vec2& c = lens.principal_px;
  double reach = 0.0;
  for (const Vec2& corner : {Vec2(-0.5, -0.5), Vec2(width_px - 0.5, -0.5), Vec2(-0.5, height_px - 0.5),
                             Vec2(width_px - 0.5, height_px - 0.5)}) {
    reach = std::max(reach, (corner - c).norm());
  }
  const double diagonal = std::hypot(width_px, height_px);
  const double longest_walk = kFoldReachDiagonals * diagonal + reach;
  Mat2 jacobian;
  for (int k = 0; k < kFoldRays; ++k) {
    const double angle = 2.0 * M_PI * k / kFoldRays;
    const Vec2 direction(std::cos(angle), std::sin(angle));
    bool left_image = false;
    for (double t = 0.0; t <= longest_walk; t += kFoldStepPx) {
      const Vec2 image = distortPixel(lens, c + t * direction, &jacobian);
      if (!(jacobian.determinant() > 0.0) || !image.allFinite()) return true;
      if ((image - c).norm() > reach) {
        left_image = true;
        break;
      }
    }
    if (!left_image) return true;
  }
  return false;
}

}  // namespace ferro
