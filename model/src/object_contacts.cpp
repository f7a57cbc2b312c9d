#include "ferro/model/object_contacts.hpp"

#include <algorithm>
#include <cmath>

namespace ferro {

PairContactJet discPairContact(const Vec2& offset_m, double r1_m, double r2_m, const ContactSettings& settings) {
  PairContactJet jet;
  const double distance = offset_m.norm();
  jet.gap_m = distance - r1_m - r2_m;
  // Coincident centres push in no particular direction; the scene reader keeps objects apart.
  if (!(distance > 0.0)) return jet;
  const Vec2 normal = offset_m / distance;
  const double s = settings.smoothing_m;
  const double magnitude = contactNormalForce(jet.gap_m, settings);
  // d magnitude / d gap = -k softplus'(-gap / s).
  const double slope = -settings.stiffness_n_per_m * softplusSlope(-jet.gap_m / s);
  jet.force = magnitude * normal;
  const Mat2 radial = normal * normal.transpose();
  jet.jacobian = slope * radial + (magnitude / distance) * (Mat2::Identity() - radial);
  return jet;
}

PairContactJet objectObstacleContact(const Vec2& center, double radius_m, const Obstacle& obstacle,
                                     const ContactSettings& settings) {
  // Away from the wall's ends the nearest point slides with the object, so the offset's
  // component along the wall does not change: the along-wall rows of the jacobian vanish.
  const Vec2 nearest = obstacle.nearestAxisPoint(center);
  PairContactJet jet = discPairContact(center - nearest, radius_m, obstacle.radius_m, settings);
  const Vec2 along = obstacle.to - obstacle.from;
  const double length2 = along.squaredNorm();
  if (length2 > 0.0) {
    const double t = (center - obstacle.from).dot(along) / length2;
    if (t > 0.0 && t < 1.0) {
      const Vec2 u = along / std::sqrt(length2);
      jet.jacobian = jet.jacobian * (Mat2::Identity() - u * u.transpose());
    }
  }
  return jet;
}

DiscGapJet discCapsuleGap(const Vec2& center, double radius_m, const Vec2& from, const Vec2& to,
                          double capsule_radius_m) {
  const Vec2 along = to - from;
  const double length2 = along.squaredNorm();
  const double t = length2 > 0.0 ? (center - from).dot(along) / length2 : 0.0;
  const bool beside = t > 0.0 && t < 1.0;
  const Vec2 nearest = from + std::clamp(t, 0.0, 1.0) * along;
  const Vec2 offset = center - nearest;
  const double distance = offset.norm();
  DiscGapJet jet;
  jet.gap_m = distance - radius_m - capsule_radius_m;
  jet.gradient = offset / distance;
  if (!beside) jet.hessian = (Mat2::Identity() - jet.gradient * jet.gradient.transpose()) / distance;
  return jet;
}

ContactResult dropletObstacleContact(const Footprint& droplet, const Obstacle& obstacle,
                                     const ContactSettings& settings) {
  // In the footprint's frame scaled by 1/a along the axis and 1/b across it the ellipse is the
  // unit circle; the axis point nearest the origin there is the one the footprint meets first.
  const Vec2 axis = droplet.axis;
  const Vec2 across(-axis.y(), axis.x());
  const auto scaled = [&](const Vec2& p) {
    const Vec2 q = p - droplet.center;
    return Vec2(q.dot(axis) / droplet.a, q.dot(across) / droplet.b);
  };
  const Vec2 from = scaled(obstacle.from);
  const Vec2 along = scaled(obstacle.to) - from;
  const double length2 = along.squaredNorm();
  const double t = length2 > 0.0 ? std::clamp(-from.dot(along) / length2, 0.0, 1.0) : 0.0;
  const Vec2 nearest = obstacle.from + t * (obstacle.to - obstacle.from);
  return contactForce(droplet, nearest, obstacle.radius_m, settings);
}

}  // namespace ferro
