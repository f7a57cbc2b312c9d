#pragma once
// The uniform B-spline basis the calibrated field map is built from. Quintic, so that the field
// is C⁴ and its third derivative — which the NMPC's exact Hessian takes through Actuation — is
// continuous; a cubic spline's piecewise-constant third derivative would make that Hessian jump
// at every knot line. Its higher approximation order also lets a coarser knot grid follow the
// 1/r² fall-off of each coil, so more samples are averaged per coefficient.

#include <array>

namespace ferro {

inline constexpr int kSplineDegree = 5;
/// Basis functions that are non-zero on one knot interval.
inline constexpr int kSplineSupport = kSplineDegree + 1;
/// The highest derivative order a FieldMap provides.
inline constexpr int kMaxFieldOrder = 3;

/// values[d][r]: d-th derivative (with respect to the knot coordinate) of the r-th basis
/// function that is non-zero on the interval.
using SplineBasisValues = std::array<std::array<double, kSplineSupport>, kMaxFieldOrder + 1>;

/// Evaluates the uniform basis at local coordinate t in [0, 1] of knot interval k, for
/// derivative orders 0..order (0 <= order <= kMaxFieldOrder). Entry r belongs to the basis
/// function k + r, counting from the one whose support starts kSplineDegree intervals to the
/// left of the domain. Derivatives are per knot interval; divide by spacing^d for physical units.
void splineBasis(double t, int order, SplineBasisValues& values);

}  // namespace ferro
