#pragma once
// A smooth, soft contact between the droplet's elliptical footprint and the ball. The gap is
// the first-order distance from the ball centre to the ellipse, (rho - 1) / |grad rho| with
// rho = sqrt((x/a)² + (y/b)²) in the droplet frame, minus the ball radius; the normal force is
// a softplus of the penetration, so it and its derivatives are continuous for the NMPC.

#include "ferro/model/deformation.hpp"
#include "ferro/model/types.hpp"

namespace ferro {

struct ContactSettings {
  double stiffness_n_per_m = 0.02;
  double smoothing_m = 5e-5;
};

struct ContactResult {
  /// Force the droplet exerts on the ball; the droplet feels the opposite.
  Vec2 force_on_ball = Vec2::Zero();
  /// Outward unit normal of the footprint towards the ball.
  Vec2 normal = Vec2::UnitX();
  /// Surface gap [m]; negative when they overlap.
  double gap_m = 0.0;
};

/// log(1 + e^z), evaluated without overflow for large z or loss of the tail for very negative z.
double softplus(double z);

/// The smooth normal force for a surface gap, stiffness s softplus(-gap / s): ≈ stiffness times
/// the penetration when they overlap by much more than s, decaying like e^(-gap/s) when apart.
double contactNormalForce(double gap_m, const ContactSettings& settings);

ContactResult contactForce(const Footprint& droplet, const Vec2& ball_center, double ball_radius_m,
                           const ContactSettings& settings);

}  // namespace ferro
