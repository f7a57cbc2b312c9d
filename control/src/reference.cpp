#include "ferro/control/reference.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

namespace ferro::control {

namespace {

constexpr double kTwoPi = 2.0 * M_PI;

[[noreturn]] void invalid(const std::string& where, const std::string& what, double got) {
  throw std::invalid_argument(fmt::format("{}: {} (got {:g})", where, what, got));
}

bool finite(const Vec2& v) { return v.allFinite(); }

/// Wraps an angle to [0, 2 pi).
double wrapPositive(double angle) {
  double a = std::fmod(angle, kTwoPi);
  if (a < 0.0) a += kTwoPi;
  // fmod of a value just below 0 can round up to exactly 2 pi.
  return a >= kTwoPi ? 0.0 : a;
}

class CirclePath final : public Path {
 public:
  CirclePath(const Vec2& center, double radius, double omega, double phase, double laps)
      : center_(center),
        radius_(radius),
        omega_(omega),
        direction_(omega > 0.0 ? 1.0 : -1.0),
        phase_(phase),
        swept_(laps > 0.0 ? kTwoPi * laps : std::numeric_limits<double>::infinity()),
        duration_(swept_ / std::abs(omega)) {}

  PathSample sample(double t_s) const override {
    if (t_s < 0.0) return held(0.0);
    if (t_s > duration_) return held(duration_);
    return moving(t_s);
  }

  double duration() const override { return duration_; }
  double length() const override { return radius_ * swept_; }

  double distanceTo(const Vec2& p) const override {
    const double swept = sweptAngleOf(p);
    if (swept <= swept_) return std::abs((p - center_).norm() - radius_);
    // Outside a partial arc the nearest point is one of its ends.
    return std::min((p - pointAt(0.0)).norm(), (p - pointAt(swept_)).norm());
  }

  double arcLengthAt(const Vec2& p) const override {
    const double swept = sweptAngleOf(p);
    if (swept <= swept_) return radius_ * swept;
    const bool start_nearer = (p - pointAt(0.0)).norm() <= (p - pointAt(swept_)).norm();
    return start_nearer ? 0.0 : length();
  }

  PathSample atArcLength(double s_m) const override {
    return sample(std::clamp(s_m, 0.0, length()) / (radius_ * std::abs(omega_)));
  }

 private:
  /// Angle travelled from the start to reach the direction of p, in [0, 2 pi): the first lap.
  double sweptAngleOf(const Vec2& p) const {
    const Vec2 d = p - center_;
    return wrapPositive(direction_ * (std::atan2(d.y(), d.x()) - phase_));
  }

  Vec2 pointAt(double swept) const {
    const double phi = phase_ + direction_ * swept;
    return center_ + radius_ * Vec2(std::cos(phi), std::sin(phi));
  }

  PathSample moving(double t) const {
    const double phi = phase_ + omega_ * t;
    const Vec2 radial(std::cos(phi), std::sin(phi));
    const Vec2 normal(-radial.y(), radial.x());
    PathSample s;
    s.position = center_ + radius_ * radial;
    s.velocity = radius_ * omega_ * normal;
    s.acceleration = -radius_ * omega_ * omega_ * radial;
    s.tangent = direction_ * normal;
    s.arc_length_m = radius_ * std::abs(omega_) * t;
    return s;
  }

  PathSample held(double t) const {
    PathSample s = moving(t);
    s.velocity.setZero();
    s.acceleration.setZero();
    return s;
  }

  Vec2 center_;
  double radius_;
  double omega_;
  /// +1 counter-clockwise, -1 clockwise.
  double direction_;
  double phase_;
  /// Total angle travelled [rad]; infinite for an endless circle.
  double swept_;
  double duration_;
};

/// Constant-speed travel along straight segments. The velocity is piecewise constant, so the
/// acceleration is zero everywhere except for the impulses at the vertices, which a sampled
/// reference cannot represent.
class PolylinePath final : public Path {
 public:
  PolylinePath(std::vector<Vec2> vertices, double speed) : vertices_(std::move(vertices)), speed_(speed) {
    cumulative_.reserve(vertices_.size());
    cumulative_.push_back(0.0);
    for (size_t k = 1; k < vertices_.size(); ++k) {
      cumulative_.push_back(cumulative_.back() + (vertices_[k] - vertices_[k - 1]).norm());
    }
  }

  PathSample sample(double t_s) const override {
    if (t_s < 0.0) return held(0.0);
    if (t_s > duration()) return held(length());
    return moving(speed_ * t_s);
  }

  double duration() const override { return length() / speed_; }
  double length() const override { return cumulative_.back(); }

  double distanceTo(const Vec2& p) const override { return nearest(p).distance; }
  double arcLengthAt(const Vec2& p) const override { return nearest(p).arc_length; }

  PathSample atArcLength(double s_m) const override { return moving(std::clamp(s_m, 0.0, length())); }

 private:
  struct Nearest {
    double distance = std::numeric_limits<double>::infinity();
    double arc_length = 0.0;
  };

  /// Index k of the segment [k, k + 1] that contains arc length s; the last one at the end.
  size_t segmentAt(double s) const {
    const auto it = std::upper_bound(cumulative_.begin(), cumulative_.end(), s);
    const size_t after = static_cast<size_t>(it - cumulative_.begin());
    return std::clamp<size_t>(after, 1, vertices_.size() - 1) - 1;
  }

  PathSample moving(double s) const {
    const size_t k = segmentAt(s);
    const Vec2 delta = vertices_[k + 1] - vertices_[k];
    const double segment_length = cumulative_[k + 1] - cumulative_[k];
    const double u = std::clamp((s - cumulative_[k]) / segment_length, 0.0, 1.0);
    PathSample out;
    out.position = vertices_[k] + u * delta;
    out.tangent = delta / segment_length;
    out.velocity = speed_ * out.tangent;
    out.acceleration.setZero();
    out.arc_length_m = s;
    return out;
  }

  PathSample held(double s) const {
    PathSample out = moving(s);
    out.velocity.setZero();
    return out;
  }

  /// On ties the earlier segment wins, so a point equidistant from two parts of the path maps
  /// to the smaller arc length.
  Nearest nearest(const Vec2& p) const {
    Nearest best;
    for (size_t k = 0; k + 1 < vertices_.size(); ++k) {
      const Vec2 delta = vertices_[k + 1] - vertices_[k];
      const double u = std::clamp((p - vertices_[k]).dot(delta) / delta.squaredNorm(), 0.0, 1.0);
      const double distance = (p - (vertices_[k] + u * delta)).norm();
      if (distance < best.distance) {
        best.distance = distance;
        best.arc_length = cumulative_[k] + u * (cumulative_[k + 1] - cumulative_[k]);
      }
    }
    return best;
  }

  /// Vertices in travel order, without zero-length segments; a closed path repeats the first.
  std::vector<Vec2> vertices_;
  /// Arc length at each vertex.
  std::vector<double> cumulative_;
  double speed_;
};

void checkSpeed(const char* where, double speed_m_s) {
  if (!(speed_m_s > 0.0) || !std::isfinite(speed_m_s)) {
    invalid(where, "speed_m_s must be finite and > 0", speed_m_s);
  }
}

}  // namespace

std::unique_ptr<Path> makeCircle(const Vec2& center, double radius_m, double omega_rad_s, double phase_rad,
                                 double laps) {
  constexpr const char* kWhere = "makeCircle";
  if (!finite(center)) throw std::invalid_argument("makeCircle: center must be finite");
  if (!(radius_m > 0.0) || !std::isfinite(radius_m)) {
    invalid(kWhere, "radius_m must be finite and > 0", radius_m);
  }
  if (omega_rad_s == 0.0 || !std::isfinite(omega_rad_s)) {
    invalid(kWhere, "omega_rad_s must be finite and non-zero", omega_rad_s);
  }
  if (!std::isfinite(phase_rad)) invalid(kWhere, "phase_rad must be finite", phase_rad);
  if (!(laps >= 0.0) || !std::isfinite(laps)) {
    invalid(kWhere, "laps must be finite and >= 0 (0 = endless)", laps);
  }
  return std::make_unique<CirclePath>(center, radius_m, omega_rad_s, phase_rad, laps);
}

std::unique_ptr<Path> makeLine(const Vec2& from, const Vec2& to, double speed_m_s) {
  if (!finite(from) || !finite(to)) throw std::invalid_argument("makeLine: points must be finite");
  if (from == to) throw std::invalid_argument("makeLine: from and to must be distinct points");
  checkSpeed("makeLine", speed_m_s);
  return std::make_unique<PolylinePath>(std::vector<Vec2>{from, to}, speed_m_s);
}

std::unique_ptr<Path> makePolyline(const std::vector<Vec2>& points, double speed_m_s, bool closed) {
  std::vector<Vec2> vertices;
  vertices.reserve(points.size() + 1);
  for (const Vec2& p : points) {
    if (!finite(p)) throw std::invalid_argument("makePolyline: points must be finite");
    // A repeated vertex adds a zero-length segment that has no direction of travel.
    if (vertices.empty() || p != vertices.back()) vertices.push_back(p);
  }
  if (closed && vertices.size() > 1 && vertices.back() == vertices.front()) vertices.pop_back();
  if (vertices.size() < 2) {
    invalid("makePolyline", "points must contain at least 2 distinct points", static_cast<double>(vertices.size()));
  }
  checkSpeed("makePolyline", speed_m_s);
  if (closed) vertices.push_back(vertices.front());
  return std::make_unique<PolylinePath>(std::move(vertices), speed_m_s);
}

Reference::Reference(std::shared_ptr<const Path> path, const DeformationSpec& deformation)
    : path_(std::move(path)), deformation_(deformation) {
  if (!path_) throw std::invalid_argument("Reference: path must not be null");
  if (!(deformation_.sigma >= 1.0) || !std::isfinite(deformation_.sigma)) {
    invalid("Reference", "deformation sigma must be finite and >= 1", deformation_.sigma);
  }
  if (!std::isfinite(deformation_.angle_rad)) {
    invalid("Reference", "deformation angle_rad must be finite", deformation_.angle_rad);
  }
  if (!finite(deformation_.center)) throw std::invalid_argument("Reference: deformation center must be finite");
  if (!(deformation_.tolerance_rad > 0.0 && deformation_.tolerance_rad < 0.5 * M_PI)) {
    invalid("Reference", "deformation tolerance_rad must be in (0, pi/2)", deformation_.tolerance_rad);
  }
  if (!(deformation_.sigma_tolerance >= 0.0) || !std::isfinite(deformation_.sigma_tolerance)) {
    invalid("Reference", "deformation sigma_tolerance must be finite and >= 0", deformation_.sigma_tolerance);
  }
}

ReferenceSample Reference::sample(double t_s) const {
  ReferenceSample out;
  out.path = path_->sample(t_s);
  out.has_deformation = deformation_.mode != DeformationMode::kNone;
  out.sigma = deformation_.sigma;
  if (out.has_deformation) {
    out.tolerance_rad = deformation_.tolerance_rad;
    out.sigma_tolerance = deformation_.sigma_tolerance;
  }
  switch (deformation_.mode) {
    case DeformationMode::kNone:
      break;
    case DeformationMode::kRadial: {
      const Vec2 offset = out.path.position - deformation_.center;
      // Where the path crosses the centre the radial direction is undefined; its limit along the
      // path is the (axial) tangent, so that is the continuous choice and needs no memory.
      // Offsets at the rounding level of the subtraction carry no direction either.
      const double rounding =
          std::numeric_limits<double>::epsilon() * (out.path.position.norm() + deformation_.center.norm());
      out.axis = offset.norm() > rounding ? Vec2(offset.normalized()) : out.path.tangent;
      break;
    }
    case DeformationMode::kTangential:
      out.axis = out.path.tangent;
      break;
    case DeformationMode::kFixed:
      out.axis = Vec2(std::cos(deformation_.angle_rad), std::sin(deformation_.angle_rad));
      break;
  }
  return out;
}

}  // namespace ferro::control
