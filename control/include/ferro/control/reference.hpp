#pragma once
// Time-parameterised reference paths (circle, line, polyline) and the deformation reference
// (mode none | radial | tangential | fixed). The controllers preview them over their horizon.

#include <cmath>
#include <memory>
#include <vector>

#include "ferro/model/types.hpp"

namespace ferro::control {

struct PathSample {
  Vec2 position = Vec2::Zero();
  Vec2 velocity = Vec2::Zero();
  Vec2 acceleration = Vec2::Zero();
  /// Unit direction of travel.
  Vec2 tangent = Vec2::UnitX();
  /// Arc length travelled since t = 0 [m].
  double arc_length_m = 0.0;
};

class Path {
 public:
  virtual ~Path() = default;
  /// The reference at time t; before 0 it is the start, after duration() the end, both held
  /// still (zero velocity and acceleration, tangent of the adjacent part of the path).
  virtual PathSample sample(double t_s) const = 0;
  /// Time at which the path is complete [s]; +infinity for an endless path.
  virtual double duration() const = 0;
  /// Total arc length [m]; +infinity for an endless path.
  virtual double length() const = 0;
  /// Distance from p to the nearest point of the path (cross-track error).
  virtual double distanceTo(const Vec2& p) const = 0;
  /// Arc length of the nearest point of the path to p, in [0, length()]. Where several parts of
  /// the path are equally near (a circle of more than one lap, a polyline crossing itself) the
  /// smallest arc length is returned, i.e. the value within the first lap.
  virtual double arcLengthAt(const Vec2& p) const = 0;
  /// Position at arc length s (clamped to the path).
  virtual PathSample atArcLength(double s_m) const = 0;
};

/// Circle of `radius` about `center`; angular rate omega (sign = direction), starting at
/// `phase`; `laps` turns (0 = endless). Throws std::invalid_argument for radius <= 0, omega == 0,
/// laps < 0 or non-finite arguments.
std::unique_ptr<Path> makeCircle(const Vec2& center, double radius_m, double omega_rad_s, double phase_rad,
                                 double laps);
/// Straight line travelled at constant speed, held at `to`. Throws std::invalid_argument for
/// from == to or speed <= 0.
std::unique_ptr<Path> makeLine(const Vec2& from, const Vec2& to, double speed_m_s);
/// Polyline through `points` at constant speed; `closed` returns to the first point. Repeated
/// consecutive points are dropped (a zero-length segment has no direction); throws
/// std::invalid_argument when fewer than 2 distinct points remain or speed <= 0.
std::unique_ptr<Path> makePolyline(const std::vector<Vec2>& points, double speed_m_s, bool closed);

/// A point held still (duration and length 0): the reference of a droplet told to stay.
std::unique_ptr<Path> makeStationary(const Vec2& at);
/// `path` started at start_s instead of 0 (held at its start before): a task given while a run
/// is under way. Throws std::invalid_argument for a null path or a non-finite start.
std::unique_ptr<Path> delayPath(std::shared_ptr<const Path> path, double start_s);

enum class DeformationMode { kNone, kRadial, kTangential, kFixed };

struct DeformationSpec {
  DeformationMode mode = DeformationMode::kNone;
  double sigma = 1.0;
  /// For kFixed only [rad].
  double angle_rad = 0.0;
  /// For kRadial: the centre the long axis points to.
  Vec2 center = Vec2::Zero();
  /// How far the long axis may be from the wanted one [rad], in (0, pi/2): a bound the NMPC
  /// keeps (an exact penalty), not a weight. The scenario's default is 5°.
  double tolerance_rad = 5.0 * M_PI / 180.0;
  /// How far sigma may be from the wanted one, >= 0; 0: no band (only the field's weight).
  double sigma_tolerance = 0.0;
};

struct ReferenceSample {
  PathSample path;
  bool has_deformation = false;
  double sigma = 1.0;
  /// Unit long-axis direction wanted (axial). kRadial: from the centre to the path position (the
  /// path tangent where the path passes through the centre); kTangential: the path tangent;
  /// kFixed: (cos angle, sin angle); kNone: +x, unused.
  Vec2 axis = Vec2::UnitX();
  /// The spec's tolerances (DeformationSpec), with the deformation.
  double tolerance_rad = 0.0;
  double sigma_tolerance = 0.0;
};

class Reference {
 public:
  /// Throws std::invalid_argument for a null path, sigma < 1, a tolerance outside (0, pi/2), a
  /// negative sigma tolerance or non-finite values.
  Reference(std::shared_ptr<const Path> path, const DeformationSpec& deformation);

  ReferenceSample sample(double t_s) const;
  const Path& path() const { return *path_; }
  const DeformationSpec& deformation() const { return deformation_; }

 private:
  std::shared_ptr<const Path> path_;
  DeformationSpec deformation_;
};

}  // namespace ferro::control
