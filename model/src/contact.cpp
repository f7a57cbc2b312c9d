#include "ferro/model/contact.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ferro {

double softplus(double z) { return std::max(z, 0.0) + std::log1p(std::exp(-std::abs(z))); }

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

}  // namespace ferro
