#pragma once
// A field map gives, at a planar position, the unit-current field matrix of eq. (2) and its
// spatial derivatives up to third order (the exact NMPC Hessian needs d²F/dp², i.e. d³B).

#include <array>

#include "ferro/model/types.hpp"

namespace ferro {

/// Field matrix and its spatial derivatives at one point. B = b I; d/dx of B = dx I, etc.
struct FieldJet {
  FieldMatrix b = FieldMatrix::Zero();
  /// First derivatives: [0] d/dx, [1] d/dy.
  std::array<FieldMatrix, 2> d1{};
  /// Second derivatives: [0] xx, [1] xy, [2] yy.
  std::array<FieldMatrix, 3> d2{};
  /// Third derivatives: [0] xxx, [1] xxy, [2] xyy, [3] yyy.
  std::array<FieldMatrix, 4> d3{};

  /// d²/(dp_i dp_j) for i, j in {0, 1}.
  const FieldMatrix& second(int i, int j) const { return d2[static_cast<size_t>(i + j)]; }
  /// d³/(dp_i dp_j dp_k).
  const FieldMatrix& third(int i, int j, int k) const { return d3[static_cast<size_t>(i + j + k)]; }
};

class FieldMap {
 public:
  virtual ~FieldMap() = default;
  /// Fills `jet` up to derivative order `order` (0..3); higher orders are left untouched.
  virtual void evaluate(const Vec2& p, int order, FieldJet& jet) const = 0;
  /// Whether p lies where the map is valid (a calibrated map refuses to extrapolate far).
  virtual bool contains(const Vec2& p) const = 0;
};

}  // namespace ferro
