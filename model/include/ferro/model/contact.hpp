#pragma once
// A smooth, soft contact between the droplet's elliptical footprint and the ball. The gap is
// the first-order distance from the ball centre to the ellipse, (rho - 1) / |grad rho| with
// rho = sqrt((x/a)² + (y/b)²) in the droplet frame, minus the ball radius; the normal force is
// a softplus of the penetration, so it and its derivatives are continuous for the NMPC.

#include <array>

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
/// d softplus / dz = 1 / (1 + e^-z), without overflow on either side.
double softplusSlope(double z);

/// The smooth normal force for a surface gap, stiffness s softplus(-gap / s): ≈ stiffness times
/// the penetration when they overlap by much more than s, decaying like e^(-gap/s) when apart.
double contactNormalForce(double gap_m, const ContactSettings& settings);

ContactResult contactForce(const Footprint& droplet, const Vec2& ball_center, double ball_radius_m,
                           const ContactSettings& settings);

/// Inputs of the field-driven contact, in this order: the ball's offset from the droplet centre
/// q = ball - droplet [m] and the field at the droplet B [T].
inline constexpr int kFieldContactInputs = 4;
using FieldContactGradient = Eigen::Matrix<double, 1, kFieldContactInputs>;
using FieldContactJacobian = Eigen::Matrix<double, 2, kFieldContactInputs>;
using FieldContactHessian = Eigen::Matrix<double, kFieldContactInputs, kFieldContactInputs>;

struct FieldContactJet {
  /// Force the droplet exerts on the ball [N]; the droplet feels the opposite.
  Vec2 force = Vec2::Zero();
  /// Surface gap [m]; negative when they overlap.
  double gap_m = 0.0;
  // order >= 1
  /// jacobian(r, i) = d force_r / d w_i, w = (q_x, q_y, B_x, B_y) [N/m, N/T].
  FieldContactJacobian jacobian = FieldContactJacobian::Zero();
  FieldContactGradient gap_gradient = FieldContactGradient::Zero();
  // order >= 2
  /// hessian[r](i, j) = d² force_r / (d w_i d w_j).
  std::array<FieldContactHessian, 2> hessian{};
  FieldContactHessian gap_hessian = FieldContactHessian::Zero();
};

/// A gap from the footprint the field makes to something that does not move with the droplet
/// (another object, an obstacle), with its derivatives in w = (p_x, p_y, B_x, B_y): the droplet's
/// centre [m] and the field at it [T].
struct FootprintGapJet {
  /// Surface gap [m]; negative when they overlap.
  double gap_m = 0.0;
  // order >= 1
  FieldContactGradient gradient = FieldContactGradient::Zero();
  // order >= 2
  FieldContactHessian hessian = FieldContactHessian::Zero();
};

/// The contact as the controllers model it: the footprint follows the field at once, sigma by
/// the deformation law at |B| and the long axis along ±B (eq. (9)), so the force on the ball is
/// a function of q and B alone. It is contactForce() on that footprint, written with the axis
/// only through B Bᵀ / |B|² (no angle, no sign), and so smooth wherever B ≠ 0 and q ≠ 0; its
/// first and second derivatives are exact (forward-mode automatic differentiation).
class FieldContact {
 public:
  FieldContact(const DeformationSettings& deformation, double footprint_radius_m, double ball_radius_m,
               const ContactSettings& settings);

  /// Evaluates to derivative order 0, 1 or 2. B must be non-zero and q must not vanish.
  void evaluate(const Vec2& offset_m, const Vec2& field_t, int order, FieldContactJet& jet) const;
  /// The same for a ball of another radius than the one this contact was made for (the object a
  /// transport pushes is any of the scene's).
  void evaluate(const Vec2& offset_m, const Vec2& field_t, double ball_radius_m, int order, FieldContactJet& jet) const;

  /// The gap from the footprint of the droplet at `droplet_m` under `field_t` to a capsule: the
  /// points within `radius_m` of the segment from..to (a disc when from == to: another object, a
  /// post; a wall). As dropletObstacleContact() finds it: the segment's point nearest to the
  /// droplet's centre in the footprint's own metric (where the ellipse is the unit circle), a
  /// rational function of (p, B) there, clamped to the segment's ends, and the first-order gap
  /// to it less `radius_m`. Smooth in (p, B) but where that point reaches an end: there the gap
  /// is continuous and its gradient jumps by (d gap / d point) · (the segment's direction) times
  /// the point's motion, which vanishes in contact (rho = 1) and for a round footprint — the
  /// point minimises rho, not the first-order gap. B must be non-zero and the droplet's centre
  /// off the segment.
  void capsuleGap(const Vec2& droplet_m, const Vec2& field_t, const Vec2& from_m, const Vec2& to_m, double radius_m,
                  int order, FootprintGapJet& jet) const;

  const DeformationLaw& deformation() const { return law_; }
  double footprintRadius() const { return radius_m_; }
  double ballRadius() const { return ball_radius_m_; }
  const ContactSettings& settings() const { return settings_; }

 private:
  DeformationLaw law_;
  double radius_m_;
  double ball_radius_m_;
  ContactSettings settings_;
};

}  // namespace ferro
