#include "ferro/model/contact.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ferro/model/second_order_dual.hpp"

namespace ferro {
namespace {

using Dual = SecondOrderDual<kFieldContactInputs>;

using std::sqrt;

double reciprocal(double x) { return 1.0 / x; }

double softplusOf(double z) { return softplus(z); }

Dual softplusOf(const Dual& z) {
  const double p = softplusSlope(z.value);
  return z.chain(softplus(z.value), p, p * (1.0 - p));
}

double sigmaOf(const DeformationLaw& law, double field) { return law.sigma(field); }

Dual sigmaOf(const DeformationLaw& law, const Dual& field) {
  return field.chain(law.sigma(field.value), law.sigmaDerivative(field.value), law.sigmaSecondDerivative(field.value));
}

/// contactForce() for the footprint of sigma(|B|) with its long axis n along B, written in
/// world coordinates: rho² = qᵀ A q and g = A q with A = (sigma I + (1/sigma - sigma) n nᵀ) / R0²
/// (1/a² along n, 1/b² across it), n nᵀ = B Bᵀ / |B|².
template <class S>
void fieldContactForce(const DeformationLaw& law, double radius_m, double ball_radius_m, const ContactSettings& c,
                       const S& qx, const S& qy, const S& bx, const S& by, S& fx, S& fy, S& gap) {
  const S field2 = bx * bx + by * by;
  const S sigma = sigmaOf(law, sqrt(field2));
  const S stretch = (reciprocal(sigma) - sigma) / field2;
  const double scale = 1.0 / (radius_m * radius_m);
  const S along = stretch * (bx * qx + by * qy);
  const S gx = scale * (sigma * qx + along * bx);
  const S gy = scale * (sigma * qy + along * by);
  const S rho = sqrt(qx * gx + qy * gy);
  const S g_norm = sqrt(gx * gx + gy * gy);
  gap = (rho - 1.0) * rho / g_norm - ball_radius_m;
  const double s = c.smoothing_m;
  const S normal_force = (c.stiffness_n_per_m * s) * softplusOf(-gap / s);
  const S per_g = normal_force / g_norm;
  fx = per_g * gx;
  fy = per_g * gy;
}

double valueOf(double x) { return x; }

double valueOf(const Dual& x) { return x.value; }

/// FieldContact::capsuleGap() over q0 = from - p [m], the segment's direction (to - from) and B.
template <class S>
S footprintCapsuleGap(const DeformationLaw& law, double radius_m, const S& q0x, const S& q0y, const Vec2& along,
                      const S& bx, const S& by, double capsule_radius_m) {
  const S field2 = bx * bx + by * by;
  const S sigma = sigmaOf(law, sqrt(field2));
  const S stretch = (reciprocal(sigma) - sigma) / field2;
  S qx = q0x, qy = q0y;
  const double length2 = along.squaredNorm();
  if (length2 > 0.0) {
    // The point q0 + t d nearest in the footprint's metric minimises (q0 + t d)ᵀ A (q0 + t d):
    // t = -dᵀ A q0 / dᵀ A d (A's 1 / R0² cancels).
    const S field_along = bx * along.x() + by * along.y();
    const S field_q0 = bx * q0x + by * q0y;
    const S d_a_d = sigma * length2 + stretch * field_along * field_along;
    const S d_a_q0 = sigma * (along.x() * q0x + along.y() * q0y) + stretch * field_along * field_q0;
    const S t = -d_a_q0 / d_a_d;
    if (valueOf(t) >= 1.0) {
      qx = q0x + along.x();
      qy = q0y + along.y();
    } else if (valueOf(t) > 0.0) {
      qx = q0x + t * along.x();
      qy = q0y + t * along.y();
    }
  }
  const double scale = 1.0 / (radius_m * radius_m);
  const S stretched = stretch * (bx * qx + by * qy);
  const S gx = scale * (sigma * qx + stretched * bx);
  const S gy = scale * (sigma * qy + stretched * by);
  const S rho = sqrt(qx * gx + qy * gy);
  const S g_norm = sqrt(gx * gx + gy * gy);
  return (rho - 1.0) * rho / g_norm - capsule_radius_m;
}

}  // namespace

double softplus(double z) { return std::max(z, 0.0) + std::log1p(std::exp(-std::abs(z))); }

double softplusSlope(double z) {
  if (z >= 0.0) return 1.0 / (1.0 + std::exp(-z));
  const double e = std::exp(z);
  return e / (1.0 + e);
}

double contactNormalForce(double gap_m, const ContactSettings& settings) {
  const double s = settings.smoothing_m;
  return settings.stiffness_n_per_m * s * softplus(-gap_m / s);
}

ContactResult contactForce(const Footprint& droplet, const Vec2& ball_center, double ball_radius_m,
                           const ContactSettings& settings) {
  const Vec2 axis = droplet.axis;
  const Vec2 across(-axis.y(), axis.x());
  const Vec2 q = ball_center - droplet.center;
  const double x = q.dot(axis);
  const double y = q.dot(across);
  const double a2 = droplet.a * droplet.a;
  const double b2 = droplet.b * droplet.b;

  // grad rho = g / rho with g = (x/a², y/b²); writing the distance as (rho - 1) rho / |g| keeps
  // it finite as q -> 0, where rho and |g| vanish together.
  const Vec2 g(x / a2, y / b2);
  // hypot, not a sum of squares, so that a ball a few ulps off the centre does not underflow.
  const double g_norm = std::hypot(g.x(), g.y());
  const double rho = std::hypot(x / droplet.a, y / droplet.b);

  ContactResult result;
  Vec2 normal_local;
  double distance;
  if (g_norm > std::numeric_limits<double>::min()) {
    normal_local = g / g_norm;
    distance = (rho - 1.0) * rho / g_norm;
  } else {
    // Exactly at the centre the normal is undefined; take the limit approached along the long
    // axis, so the ball is pushed out along it by the deepest penetration the formula gives.
    normal_local = Vec2::UnitX();
    distance = -droplet.a;
  }
  result.normal = normal_local.x() * axis + normal_local.y() * across;
  result.gap_m = distance - ball_radius_m;
  result.force_on_ball = contactNormalForce(result.gap_m, settings) * result.normal;
  return result;
}

FieldContact::FieldContact(const DeformationSettings& deformation, double footprint_radius_m, double ball_radius_m,
                           const ContactSettings& settings)
    : law_(deformation), radius_m_(footprint_radius_m), ball_radius_m_(ball_radius_m), settings_(settings) {}

void FieldContact::evaluate(const Vec2& offset_m, const Vec2& field_t, int order, FieldContactJet& jet) const {
  evaluate(offset_m, field_t, ball_radius_m_, order, jet);
}

void FieldContact::evaluate(const Vec2& offset_m, const Vec2& field_t, double ball_radius_m, int order,
                            FieldContactJet& jet) const {
  if (order <= 0) {
    double fx = 0.0, fy = 0.0;
    fieldContactForce(law_, radius_m_, ball_radius_m, settings_, offset_m.x(), offset_m.y(), field_t.x(), field_t.y(),
                      fx, fy, jet.gap_m);
    jet.force = Vec2(fx, fy);
    return;
  }
  Dual fx, fy, gap;
  fieldContactForce(law_, radius_m_, ball_radius_m, settings_, Dual::input(0, offset_m.x()),
                    Dual::input(1, offset_m.y()), Dual::input(2, field_t.x()), Dual::input(3, field_t.y()), fx, fy,
                    gap);
  jet.force = Vec2(fx.value, fy.value);
  jet.gap_m = gap.value;
  jet.jacobian.row(0) = fx.gradient.transpose();
  jet.jacobian.row(1) = fy.gradient.transpose();
  jet.gap_gradient = gap.gradient.transpose();
  if (order >= 2) {
    jet.hessian[0] = fx.hessian;
    jet.hessian[1] = fy.hessian;
    jet.gap_hessian = gap.hessian;
  }
}

void FieldContact::capsuleGap(const Vec2& droplet_m, const Vec2& field_t, const Vec2& from_m, const Vec2& to_m,
                              double radius_m, int order, FootprintGapJet& jet) const {
  const Vec2 along = to_m - from_m;
  if (order <= 0) {
    jet.gap_m = footprintCapsuleGap(law_, radius_m_, from_m.x() - droplet_m.x(), from_m.y() - droplet_m.y(), along,
                                    field_t.x(), field_t.y(), radius_m);
    return;
  }
  const Dual gap = footprintCapsuleGap(law_, radius_m_, from_m.x() - Dual::input(0, droplet_m.x()),
                                       from_m.y() - Dual::input(1, droplet_m.y()), along, Dual::input(2, field_t.x()),
                                       Dual::input(3, field_t.y()), radius_m);
  jet.gap_m = gap.value;
  jet.gradient = gap.gradient.transpose();
  if (order >= 2) jet.hessian = gap.hessian;
}

}  // namespace ferro
