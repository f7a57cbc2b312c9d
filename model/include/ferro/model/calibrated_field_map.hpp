#pragma once
// The field map fitted from measurements (design §4, paper IV.A / Fig. 5): each coil's
// unit-current field as a tensor-product quintic B-spline on a uniform knot grid, valid in a
// convex region (the measured points' hull).
//
// Outside the region contains() is false and the controllers stop (design §5). evaluate() still
// answers there, boundedly, with the jet at the nearest point of the region: the spline is never
// used where no sample pins it down — in the rectangle's corners beyond the measured disc it
// is the smoothness penalty's guess, several times the true field next to the cores.

#include <vector>

#include "ferro/model/bspline_basis.hpp"
#include "ferro/model/convex_polygon.hpp"
#include "ferro/model/field_map.hpp"

namespace ferro {

/// The spline rectangle [origin, origin + spacing · intervals] and its uniform knots.
struct SplineGrid {
  /// Lower-left corner [m].
  Vec2 origin = Vec2::Zero();
  double spacing_m = 0.0;
  int intervals_x = 0;
  int intervals_y = 0;

  int basisX() const { return intervals_x + kSplineDegree; }
  int basisY() const { return intervals_y + kSplineDegree; }
  /// Coefficients are stored x-major: index jx * basisY() + jy.
  int coefficientCount() const { return basisX() * basisY(); }
  Vec2 upperCorner() const { return origin + spacing_m * Vec2(intervals_x, intervals_y); }
};

class CalibratedFieldMap final : public FieldMap {
 public:
  /// `coefficients[jx * basisY + jy]` holds, per coil (column) and component (row), the
  /// coefficient of basis function (jx, jy) [T/A]. Throws std::invalid_argument on a grid or
  /// region that does not fit together.
  CalibratedFieldMap(const SplineGrid& grid, std::vector<FieldMatrix> coefficients, ConvexPolygon region);

  void evaluate(const Vec2& p, int order, FieldJet& jet) const override;
  bool contains(const Vec2& p) const override;

  const SplineGrid& grid() const { return grid_; }
  const std::vector<FieldMatrix>& coefficients() const { return coefficients_; }
  const ConvexPolygon& region() const { return region_; }

 private:
  SplineGrid grid_;
  std::vector<FieldMatrix> coefficients_;
  ConvexPolygon region_;
};

}  // namespace ferro
