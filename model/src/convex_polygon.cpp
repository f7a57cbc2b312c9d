#include "ferro/model/convex_polygon.hpp"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

namespace ferro {
namespace {

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

/// Signed distance of p to the left of the directed edge a -> b (positive inside a CCW polygon).
double leftDistance(const Vec2& a, const Vec2& b, const Vec2& p) { return cross(b - a, p - a) / (b - a).norm(); }

}  // namespace

ConvexPolygon::ConvexPolygon(std::vector<Vec2> vertices) : vertices_(std::move(vertices)) {
  const size_t n = vertices_.size();
  if (n < 3) throw std::invalid_argument(fmt::format("a polygon needs at least three vertices, got {}", n));
  for (size_t i = 0; i < n; ++i) {
    const Vec2& a = vertices_[i];
    const Vec2& b = vertices_[(i + 1) % n];
    const Vec2& c = vertices_[(i + 2) % n];
    if ((b - a).norm() <= kBoundaryToleranceM) {
      throw std::invalid_argument(fmt::format("polygon vertices {} and {} coincide", i, (i + 1) % n));
    }
    if (leftDistance(a, b, c) <= kBoundaryToleranceM) {
      throw std::invalid_argument(fmt::format("polygon is not convex and counter-clockwise at vertex {}", (i + 1) % n));
    }
    const Vec2 edge = (b - a).normalized();
    normals_.emplace_back(-edge.y(), edge.x());
    offsets_.push_back(normals_.back().dot(a));
  }
}

ConvexPolygon ConvexPolygon::hull(std::vector<Vec2> points) {
  // Andrew's monotone chain; (nearly) coincident and collinear points are dropped so the hull
  // has only corners, which the constructor's checks require.
  std::sort(points.begin(), points.end(),
            [](const Vec2& a, const Vec2& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  points.erase(std::unique(points.begin(), points.end(),
                           [](const Vec2& a, const Vec2& b) { return (a - b).norm() <= kBoundaryToleranceM; }),
               points.end());
  if (points.size() < 3) throw std::invalid_argument("the points span no area (fewer than three distinct points)");
  std::vector<Vec2> chain(2 * points.size());
  size_t k = 0;
  auto extend = [&](const Vec2& p, size_t floor) {
    while (k >= floor + 2 && leftDistance(chain[k - 2], chain[k - 1], p) <= kBoundaryToleranceM) --k;
    chain[k++] = p;
  };
  for (const Vec2& p : points) extend(p, 0);
  const size_t lower = k - 1;
  for (size_t i = points.size() - 1; i-- > 0;) extend(points[i], lower);
  chain.resize(k - 1);
  if (chain.size() < 3) throw std::invalid_argument("the points span no area (they are collinear)");
  return ConvexPolygon(std::move(chain));
}

ConvexPolygon ConvexPolygon::intersection(const ConvexPolygon& other) const {
  // Sutherland–Hodgman: clip this polygon by each edge of the other, both convex.
  std::vector<Vec2> out = vertices_;
  const size_t m = other.vertices_.size();
  for (size_t e = 0; e < m && !out.empty(); ++e) {
    const Vec2& a = other.vertices_[e];
    const Vec2& b = other.vertices_[(e + 1) % m];
    std::vector<Vec2> in;
    in.swap(out);
    for (size_t i = 0; i < in.size(); ++i) {
      const Vec2& p = in[i];
      const Vec2& q = in[(i + 1) % in.size()];
      const double dp = cross(b - a, p - a);
      const double dq = cross(b - a, q - a);
      if (dp >= 0.0) out.push_back(p);
      if ((dp >= 0.0) != (dq >= 0.0)) out.push_back(p + (q - p) * (dp / (dp - dq)));
    }
  }
  // Clipping leaves duplicate and collinear vertices where edges touch; the hull removes them.
  return hull(std::move(out));
}

bool ConvexPolygon::contains(const Vec2& p) const {
  for (size_t i = 0; i < normals_.size(); ++i) {
    if (normals_[i].dot(p) - offsets_[i] < -kBoundaryToleranceM) return false;
  }
  return true;
}

Vec2 ConvexPolygon::nearestPoint(const Vec2& p) const {
  if (contains(p)) return p;
  // Outside a convex polygon the nearest point lies on the boundary: the closest of the
  // points nearest to p on each edge.
  const size_t n = vertices_.size();
  Vec2 best = vertices_.front();
  double best_sq = (p - best).squaredNorm();
  for (size_t i = 0; i < n; ++i) {
    const Vec2& a = vertices_[i];
    const Vec2 edge = vertices_[(i + 1) % n] - a;
    const double t = std::clamp((p - a).dot(edge) / edge.squaredNorm(), 0.0, 1.0);
    const Vec2 q = a + t * edge;
    const double d_sq = (p - q).squaredNorm();
    if (d_sq < best_sq) {
      best_sq = d_sq;
      best = q;
    }
  }
  return best;
}

double ConvexPolygon::area() const {
  double twice = 0.0;
  const size_t n = vertices_.size();
  for (size_t i = 0; i < n; ++i) twice += cross(vertices_[i], vertices_[(i + 1) % n]);
  return twice / 2.0;
}

}  // namespace ferro
