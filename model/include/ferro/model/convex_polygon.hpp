#pragma once
// A convex polygon in the plane: the region where a calibrated field map is valid, i.e. the
// convex hull of the measured points (intersected over the coils).

#include <vector>

#include "ferro/model/types.hpp"

namespace ferro {

class ConvexPolygon {
 public:
  /// Counter-clockwise vertices of a convex polygon without repeated or collinear vertices.
  /// Throws std::invalid_argument otherwise, or for fewer than three vertices.
  explicit ConvexPolygon(std::vector<Vec2> vertices);

  /// The convex hull; throws std::invalid_argument when the points span no area.
  static ConvexPolygon hull(std::vector<Vec2> points);
  /// The common part; throws std::invalid_argument when it has no area.
  ConvexPolygon intersection(const ConvexPolygon& other) const;

  /// Inside or on the boundary (up to kBoundaryToleranceM). Does not allocate.
  bool contains(const Vec2& p) const;
  /// p itself when contains(p), else the nearest point of the boundary. Does not allocate.
  Vec2 nearestPoint(const Vec2& p) const;
  double area() const;
  const std::vector<Vec2>& vertices() const { return vertices_; }

  /// Points this close outside an edge still count as on it: far below any probe's resolution,
  /// far above the rounding of hull and clipping arithmetic on workspace coordinates [m].
  static constexpr double kBoundaryToleranceM = 1e-9;

 private:
  std::vector<Vec2> vertices_;
  /// Per edge i (vertex i to i + 1): the inward unit normal and its offset, so that the signed
  /// distance of p inside the edge is normals_[i]·p − offsets_[i] without a square root.
  std::vector<Vec2> normals_;
  std::vector<double> offsets_;
};

}  // namespace ferro
