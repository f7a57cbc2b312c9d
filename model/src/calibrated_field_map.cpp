#include "ferro/model/calibrated_field_map.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace ferro {
namespace {

/// Knot interval and local coordinate of x along one axis, clamped to the rectangle (which the
/// region lies in up to its boundary tolerance).
void locate(double x, double origin, double spacing, int intervals, int& k, double& t) {
  const double u = std::clamp((x - origin) / spacing, 0.0, static_cast<double>(intervals));
  k = std::min(static_cast<int>(u), intervals - 1);
  t = u - k;
}

}  // namespace

CalibratedFieldMap::CalibratedFieldMap(const SplineGrid& grid, std::vector<FieldMatrix> coefficients,
                                       ConvexPolygon region)
    : grid_(grid), coefficients_(std::move(coefficients)), region_(std::move(region)) {
  if (!(grid_.spacing_m > 0.0) || !std::isfinite(grid_.spacing_m) || grid_.intervals_x < 1 || grid_.intervals_y < 1 ||
      !grid_.origin.allFinite()) {
    throw std::invalid_argument("spline grid needs a positive knot spacing and at least one interval per axis");
  }
  if (coefficients_.size() != static_cast<size_t>(grid_.coefficientCount())) {
    throw std::invalid_argument(fmt::format("spline grid of {} x {} basis functions needs {} coefficients, got {}",
                                            grid_.basisX(), grid_.basisY(), grid_.coefficientCount(),
                                            coefficients_.size()));
  }
  for (const FieldMatrix& c : coefficients_) {
    if (!c.allFinite()) throw std::invalid_argument("spline coefficients must be finite");
  }
  // contains() may only say yes where evaluate() uses the spline, not its clamped border.
  const Vec2 lo = grid_.origin.array() - ConvexPolygon::kBoundaryToleranceM;
  const Vec2 hi = grid_.upperCorner().array() + ConvexPolygon::kBoundaryToleranceM;
  for (const Vec2& v : region_.vertices()) {
    if ((v.array() < lo.array()).any() || (v.array() > hi.array()).any()) {
      throw std::invalid_argument("the valid region reaches outside the spline rectangle");
    }
  }
}

bool CalibratedFieldMap::contains(const Vec2& p) const { return region_.contains(p); }

void CalibratedFieldMap::evaluate(const Vec2& p, int order, FieldJet& jet) const {
  order = std::clamp(order, 0, kMaxFieldOrder);
  const Vec2 q = region_.nearestPoint(p);
  int kx = 0, ky = 0;
  double tx = 0.0, ty = 0.0;
  locate(q.x(), grid_.origin.x(), grid_.spacing_m, grid_.intervals_x, kx, tx);
  locate(q.y(), grid_.origin.y(), grid_.spacing_m, grid_.intervals_y, ky, ty);
  SplineBasisValues bx, by;
  splineBasis(tx, order, bx);
  splineBasis(ty, order, by);

  // sums[n][i]: the derivative with n - i x-differentiations and i y-differentiations, first
  // contracted over y per column jx (shared by every x-order), then over x.
  std::array<std::array<FieldMatrix, kMaxFieldOrder + 1>, kMaxFieldOrder + 1> sums;
  for (int n = 0; n <= order; ++n) {
    for (int i = 0; i <= n; ++i) sums[static_cast<size_t>(n)][static_cast<size_t>(i)].setZero();
  }
  const int stride = grid_.basisY();
  for (int a = 0; a < kSplineSupport; ++a) {
    const FieldMatrix* column = &coefficients_[static_cast<size_t>((kx + a) * stride + ky)];
    std::array<FieldMatrix, kMaxFieldOrder + 1> along_y;
    for (int dy = 0; dy <= order; ++dy) {
      const auto& w = by[static_cast<size_t>(dy)];
      FieldMatrix s = w[0] * column[0];
      for (int b = 1; b < kSplineSupport; ++b) s += w[static_cast<size_t>(b)] * column[b];
      along_y[static_cast<size_t>(dy)] = s;
    }
    for (int n = 0; n <= order; ++n) {
      for (int i = 0; i <= n; ++i) {
        sums[static_cast<size_t>(n)][static_cast<size_t>(i)] +=
            bx[static_cast<size_t>(n - i)][static_cast<size_t>(a)] * along_y[static_cast<size_t>(i)];
      }
    }
  }

  // Knot-coordinate derivatives to physical ones: one 1/spacing per differentiation.
  const double inv = 1.0 / grid_.spacing_m;
  jet.b = sums[0][0];
  if (order >= 1) {
    for (size_t i = 0; i < 2; ++i) jet.d1[i] = sums[1][i] * inv;
  }
  if (order >= 2) {
    for (size_t i = 0; i < 3; ++i) jet.d2[i] = sums[2][i] * (inv * inv);
  }
  if (order >= 3) {
    for (size_t i = 0; i < 4; ++i) jet.d3[i] = sums[3][i] * (inv * inv * inv);
  }
}

}  // namespace ferro
