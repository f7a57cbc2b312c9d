#include "ferro/mpc/transport_geometry.hpp"

#include <algorithm>
#include <cmath>

namespace ferro::mpc {
namespace {

/// How far PathProgress looks back and ahead of its last arc length [m]: a ball moves well
/// under a millimetre per 20 ms cycle, and a window that is short keeps other laps out.
constexpr double kSearchBackM = 1e-3;
constexpr double kSearchAheadM = 3e-3;
/// Spacing of the coarse scan of that window [m]; a golden-section search refines it.
constexpr double kSearchSpacingM = 1e-4;
constexpr int kRefineIterations = 30;

}  // namespace

double criticalOffset(double theta_rad, double a_m, double b_m) {
  const double t = std::tan(theta_rad);
  return (a_m * a_m - b_m * b_m) / (std::sqrt(1.0 + 1.0 / (t * t)) * std::sqrt(a_m * a_m * t * t + b_m * b_m));
}

double maxCriticalOffset(double a_m, double b_m) { return std::max(a_m - b_m, 0.0); }

double maxCriticalAngle(double a_m, double b_m) { return std::atan(std::sqrt(b_m / a_m)); }

bool criticalAngles(double d_m, double a_m, double b_m, double& theta1_rad, double& theta2_rad) {
  const double d = std::abs(d_m);
  if (!(a_m > b_m) || d >= a_m - b_m) return false;
  if (d == 0.0) {
    theta1_rad = 0.0;
    theta2_rad = M_PI / 2.0;
    return true;
  }
  // (16) squared, with u = tan² theta: d² a² u² + (d² (a² + b²) - (a² - b²)²) u + d² b² = 0.
  const double a2 = a_m * a_m, b2 = b_m * b_m, d2 = d * d;
  const double span = a2 - b2;
  const double p = span * span - d2 * (a2 + b2);
  const double root = std::sqrt(std::max(p * p - 4.0 * d2 * d2 * a2 * b2, 0.0));
  const double u_large = (p + root) / (2.0 * d2 * a2);
  // The product of the roots is b² / a²; the small root from it keeps its digits for small d.
  const double u_small = b2 / a2 / u_large;
  theta1_rad = std::atan(std::sqrt(u_small));
  theta2_rad = std::atan(std::sqrt(u_large));
  return true;
}

PathFrame pathFrameAt(const control::Path& path, double arc_length_m) {
  const control::PathSample sample = path.atArcLength(arc_length_m);
  PathFrame frame;
  frame.arc_length_m = std::clamp(arc_length_m, 0.0, path.length());
  frame.point = sample.position;
  frame.tangent = sample.tangent;
  frame.normal = Vec2(-sample.tangent.y(), sample.tangent.x());
  return frame;
}

PathProgress::PathProgress(const control::Path& path) : path_(&path) {}

void PathProgress::reset(const Vec2& p) {
  const double global = path_->arcLengthAt(p);
  const double global_distance = (p - path_->atArcLength(global).position).norm();
  // A point by the path's start is at its start, also where the path comes back there (a
  // closed path, a circle of several laps), which Path::arcLengthAt, folding onto the first
  // lap, may place at the end of the lap when the point lies a hair behind the start.
  double start_distance = 0.0;
  const double start = nearestIn(p, 0.0, std::min(path_->length(), kSearchAheadM), 0.0, start_distance);
  s_ = start_distance <= global_distance + kSearchBackM ? start : global;
  cross_track_ = (p - path_->atArcLength(s_).position).norm();
  started_ = true;
}

double PathProgress::update(const Vec2& p) {
  if (!started_) {
    reset(p);
    return s_;
  }
  s_ = nearestIn(p, std::max(0.0, s_ - kSearchBackM), std::min(path_->length(), s_ + kSearchAheadM), s_, cross_track_);
  return s_;
}

double PathProgress::nearestIn(const Vec2& p, double lo, double hi, double guess, double& distance_m) const {
  const auto distance = [&](double s) { return (p - path_->atArcLength(s).position).norm(); };
  double best_s = std::clamp(guess, lo, hi);
  double best = distance(best_s);
  for (double s = lo; s <= hi; s += kSearchSpacingM) {
    const double d = distance(s);
    if (d < best) {
      best = d;
      best_s = s;
    }
  }
  // The distance is unimodal within one spacing of the best sample (the path is smooth there or
  // has one vertex).
  double left = std::max(lo, best_s - kSearchSpacingM), right = std::min(hi, best_s + kSearchSpacingM);
  const double ratio = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = right - ratio * (right - left), x2 = left + ratio * (right - left);
  double f1 = distance(x1), f2 = distance(x2);
  for (int i = 0; i < kRefineIterations; ++i) {
    if (f1 < f2) {
      right = x2;
      x2 = x1;
      f2 = f1;
      x1 = right - ratio * (right - left);
      f1 = distance(x1);
    } else {
      left = x1;
      x1 = x2;
      f1 = f2;
      x2 = left + ratio * (right - left);
      f2 = distance(x2);
    }
  }
  const double refined = 0.5 * (left + right);
  if (distance(refined) < best) best_s = refined;
  distance_m = distance(best_s);
  return best_s;
}

Vec2 approachWaypoint(const Vec2& droplet, const Vec2& ball, const Vec2& tangent, const ApproachGeometry& g) {
  const Vec2 normal(-tangent.y(), tangent.x());
  const Vec2 rel = droplet - ball;
  const double x = rel.dot(tangent);
  const double y = rel.dot(normal);
  const Vec2 staging = ball - g.standoff_m * tangent;
  // Behind the ball, or straight behind it and close: the way to S leads away from the ball.
  if (x <= -(g.standoff_m - g.tolerance_m) || (x < 0.0 && std::abs(y) <= g.behind_width_m)) return staging;
  const double side = y >= 0.0 ? 1.0 : -1.0;
  // Beside or ahead of it and in its way: sideways first, keeping the distance along the path.
  if (std::abs(y) < g.side_clearance_m - g.tolerance_m) return ball + x * tangent + side * g.side_clearance_m * normal;
  // Clear of it: back along its side, then in behind it.
  return staging + side * g.side_clearance_m * normal;
}

Vec2 stepTowards(const Vec2& carrot, const Vec2& target, double step_m) {
  const Vec2 gap = target - carrot;
  const double length = gap.norm();
  if (length <= step_m) return target;
  return carrot + (step_m / length) * gap;
}

}  // namespace ferro::mpc
