#include "ferro/tasks/clearance.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ferro::tasks {
namespace {

/// Distance from p to the segment a-b.
double pointSegmentDistance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double length2 = ab.squaredNorm();
  const double t = length2 > 0.0 ? std::clamp((p - a).dot(ab) / length2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

double cross(const Vec2& u, const Vec2& v) { return u.x() * v.y() - u.y() * v.x(); }

/// The segments cross (a shared point counts).
bool segmentsIntersect(const Vec2& a0, const Vec2& a1, const Vec2& b0, const Vec2& b1) {
  const Vec2 r = a1 - a0, s = b1 - b0;
  const double denominator = cross(r, s);
  if (denominator == 0.0) return false;  // parallel: the end-point distances decide
  const double t = cross(b0 - a0, s) / denominator;
  const double u = cross(b0 - a0, r) / denominator;
  return t >= 0.0 && t <= 1.0 && u >= 0.0 && u <= 1.0;
}

}  // namespace

double segmentDistance(const Vec2& a0, const Vec2& a1, const Vec2& b0, const Vec2& b1) {
  if (segmentsIntersect(a0, a1, b0, b1)) return 0.0;
  return std::min({pointSegmentDistance(a0, b0, b1), pointSegmentDistance(a1, b0, b1), pointSegmentDistance(b0, a0, a1),
                   pointSegmentDistance(b1, a0, a1)});
}

double sweptGap(const Vec2& a, const Vec2& b, double radius_m, const Obstacle& body) {
  return segmentDistance(a, b, body.from, body.to) - radius_m - body.radius_m;
}

Obstacle discBody(const Vec2& p, double radius_m) {
  Obstacle body;
  body.kind = Obstacle::Kind::kPost;
  body.from = body.to = p;
  body.radius_m = radius_m;
  return body;
}

double sweptGap(const Vec2& a, const Vec2& b, double radius_m, const std::vector<Obstacle>& bodies) {
  double gap = std::numeric_limits<double>::infinity();
  for (const Obstacle& body : bodies) gap = std::min(gap, sweptGap(a, b, radius_m, body));
  return gap;
}

}  // namespace ferro::tasks
