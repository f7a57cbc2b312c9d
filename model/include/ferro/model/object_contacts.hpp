#pragma once
// The contacts of a scene with many objects (issue 15), in the style of contact.hpp: a soft
// normal force contactNormalForce(gap) along the line of closest approach, smooth in the
// positions wherever the bodies' centres do not coincide.
//
// Object–object and object–obstacle: two discs seen from above, the gap is the distance of the
// centres (for a wall, the object's centre and the wall's nearest axis point) less both radii.
// Droplet–obstacle: the obstacle's axis point nearest to the droplet centre in the footprint's
// own metric (where the ellipse is the unit circle) is the point the footprint reaches first;
// the gap is contactForce()'s from the ellipse to that point less the obstacle's radius. The
// footprint is the deformed ellipse, so a stretched droplet fits into a gap narrower than its
// undeformed diameter.

#include "ferro/model/contact.hpp"
#include "ferro/model/deformation.hpp"
#include "ferro/model/scene.hpp"
#include "ferro/model/types.hpp"

namespace ferro {

struct PairContactJet {
  /// Force on the first body [N]; the second feels the opposite.
  Vec2 force = Vec2::Zero();
  /// Surface gap [m]; negative when they overlap.
  double gap_m = 0.0;
  /// d force / d q with q = first centre - second centre [N/m].
  Mat2 jacobian = Mat2::Zero();
};

/// Two discs of radii r1, r2 with centres q apart (q = first - second, q ≠ 0).
PairContactJet discPairContact(const Vec2& offset_m, double r1_m, double r2_m, const ContactSettings& settings);

/// An object (a disc of radius r at `center`) against an obstacle: force on the object.
PairContactJet objectObstacleContact(const Vec2& center, double radius_m, const Obstacle& obstacle,
                                     const ContactSettings& settings);

/// The gap between a disc and a capsule (the points within a radius of a segment: another
/// object, a post, a wall) with its derivatives in the disc's centre, for the NMPC's clearance
/// of the object it pushes.
struct DiscGapJet {
  /// Distance from the centre to the segment less both radii [m].
  double gap_m = 0.0;
  /// d gap / d centre: the unit vector from the segment's nearest point to the centre.
  Vec2 gradient = Vec2::Zero();
  /// d² gap / d centre² [1/m]: (I - n nᵀ) / distance off an end of the segment (and for a
  /// point), zero beside it (the distance to a line is linear across it). Continuous gradient,
  /// curvature jumping where the nearest point reaches an end.
  Mat2 hessian = Mat2::Zero();
};

/// A disc of radius r at `center` against the capsule from..to of radius `capsule_radius_m`;
/// the centre must lie off the segment.
DiscGapJet discCapsuleGap(const Vec2& center, double radius_m, const Vec2& from, const Vec2& to,
                          double capsule_radius_m);

/// The droplet's footprint against an obstacle. ContactResult::force_on_ball is the force the
/// droplet exerts on the obstacle; the droplet feels the opposite.
ContactResult dropletObstacleContact(const Footprint& droplet, const Obstacle& obstacle,
                                     const ContactSettings& settings);

}  // namespace ferro
