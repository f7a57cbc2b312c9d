#pragma once
// Geometry of pushing a ball along a path (paper III.B and its appendix), shared by both
// transport controllers and the run metrics:
// - the critical convergence angle (12)/(16): a droplet of semi-axes a ≥ b whose long axis is
//   turned by theta from the path normal pushes a ball whose contact lies d off the droplet's
//   centre line exactly along the path when d = d_c(theta); the ball drifts back towards the
//   centre line when d < d_c(theta), i.e. for theta between the two critical angles of d;
// - the path's frame at the ball and the ball's progress along the path, continuous over laps;
// - where the droplet goes to get behind the ball without knocking it (state A).

#include "ferro/model/types.hpp"
#include "ferro/control/reference.hpp"

namespace ferro::mpc {

/// Paper (16), as printed: d = (a² - b²) / (sqrt(1 + 1/tan² theta) sqrt(a² tan² theta + b²)) for
/// theta in (0, pi/2) [rad], a ≥ b [m]. Equivalently the offset from the centre line of the
/// footprint's support point in the direction of push (where its outward normal is the push).
double criticalOffset(double theta_rad, double a_m, double b_m);

/// The largest offset any angle corrects, a - b (where the discriminant of (16) as a quadratic in
/// tan² theta vanishes), reached at tan theta = sqrt(b / a).
double maxCriticalOffset(double a_m, double b_m);
double maxCriticalAngle(double a_m, double b_m);

/// The critical angles theta_c1 < theta_c2 of offset |d| (the roots of (16) in tan² theta); false
/// when |d| ≥ a - b or a ≤ b, where no angle brings the ball back by turning alone. d = 0 gives
/// 0 and pi/2.
bool criticalAngles(double d_m, double a_m, double b_m, double& theta1_rad, double& theta2_rad);

/// The path at one arc length, with the left normal n = (-t_y, t_x).
struct PathFrame {
  double arc_length_m = 0.0;
  Vec2 point = Vec2::Zero();
  Vec2 tangent = Vec2::UnitX();
  Vec2 normal = Vec2::UnitY();
  /// Signed offset of p from the path along n (left positive).
  double offsetOf(const Vec2& p) const { return (p - point).dot(normal); }
};

PathFrame pathFrameAt(const control::Path& path, double arc_length_m);

/// A point's progress along a path, followed continuously: each update looks for the nearest
/// point of the path only near the last one, so a multi-lap circle or a self-crossing polyline
/// counts every lap (Path::arcLengthAt alone would fold them onto the first).
class PathProgress {
 public:
  /// The path must outlive this object.
  explicit PathProgress(const control::Path& path);

  /// Starts at the globally nearest point (the first lap's), or at the path's start when p is
  /// about as near to it.
  void reset(const Vec2& p);
  /// Forgets the point: the next update starts afresh, as reset() does.
  void forget() { started_ = false; }
  /// Moves to the nearest point within the search window around the last; returns its arc length.
  double update(const Vec2& p);
  bool started() const { return started_; }
  double arcLength() const { return s_; }
  /// Distance from the last point to the path point at the current arc length.
  double crossTrack() const { return cross_track_; }
  const control::Path& path() const { return *path_; }

 private:
  /// The nearest point of the path to p with arc length in [lo, hi], and its distance.
  double nearestIn(const Vec2& p, double lo, double hi, double guess, double& distance_m) const;

  /// A pointer, not a reference, so that a progress can be assigned (a new push, BallTask).
  const control::Path* path_;
  bool started_ = false;
  double s_ = 0.0;
  double cross_track_ = 0.0;
};

/// Where to send the droplet to get behind the ball at the staging point
/// S = ball - standoff t without touching it: straight to S once it is behind the ball, else
/// first sideways out of the ball's way and then back along its side (the state A of both
/// controllers). All in the path's frame at the ball (t, n).
struct ApproachGeometry {
  /// Distance from the ball centre to the staging point, along -t [m].
  double standoff_m = 0.0;
  /// Lateral distance at which the droplet passes the ball [m].
  double side_clearance_m = 0.0;
  /// A droplet behind the ball within this lateral distance of its line backs straight off to
  /// S, however close it is [m].
  double behind_width_m = 0.0;
  /// A leg of the way is done this close to its end: the droplet follows its reference with a
  /// lag, and a waypoint that must be reached exactly would never be [m].
  double tolerance_m = 0.0;
};

Vec2 approachWaypoint(const Vec2& droplet, const Vec2& ball, const Vec2& tangent, const ApproachGeometry& g);

/// Moves `carrot` towards `target` by at most `step_m`; returns it.
Vec2 stepTowards(const Vec2& carrot, const Vec2& target, double step_m);

}  // namespace ferro::mpc
