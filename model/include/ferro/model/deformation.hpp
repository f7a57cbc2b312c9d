#pragma once
// Eq. (9): sigma grows with |B| and the long axis follows the field's axis. The growth is
// linear at low field with a smooth cap, sigma = 1 + (smax - 1) tanh(kappa |B| / (smax - 1)),
// so that it stays differentiable and bounded. The axis is axial: n and -n are one shape.

#include "ferro/model/rig.hpp"
#include "ferro/model/types.hpp"

namespace ferro {

class DeformationLaw {
 public:
  explicit DeformationLaw(const DeformationSettings& settings);

  /// Aspect ratio a/b in a field of magnitude b_t [T].
  double sigma(double field_t) const;
  /// d sigma / d|B|.
  double sigmaDerivative(double field_t) const;
  /// d² sigma / d|B|².
  double sigmaSecondDerivative(double field_t) const;
  /// Field magnitude that gives `sigma`; sigma must be in [1, sigma_max).
  double fieldForSigma(double sigma) const;
  double sigmaMax() const { return settings_.sigma_max; }

 private:
  DeformationSettings settings_;
};

/// The droplet's footprint: an ellipse of the undeformed disc's area, a = R0 sqrt(sigma),
/// b = R0 / sqrt(sigma), long axis along the unit vector `axis`.
struct Footprint {
  Vec2 center = Vec2::Zero();
  Vec2 axis = Vec2::UnitX();
  double a = 0.0;
  double b = 0.0;

  static Footprint fromSigma(const Vec2& center, const Vec2& axis, double sigma, double radius_m);
};

/// Axial angle difference wrapped to [-pi/2, pi/2): theta and theta + pi are the same shape.
double axialAngleDifference(double a_rad, double b_rad);

}  // namespace ferro
