#pragma once
// Fixed-size Eigen aliases shared by every Ferro library. SI units throughout.

#include <Eigen/Core>

namespace ferro {

inline constexpr int kNumCoils = 5;
/// Fewest working coils that can still steer: two pull along two directions; with one, the
/// droplet can only be drawn towards it.
inline constexpr int kMinLiveCoils = 2;

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;
/// Coil currents [A], coil i (0-based here, 1-based in files) in row i.
using Currents = Eigen::Matrix<double, kNumCoils, 1>;
/// Unit-current field matrix [Bsx; Bsy] of paper eq. (2): B = M I  [T/A].
using FieldMatrix = Eigen::Matrix<double, 2, kNumCoils>;
/// Paper eq. (10): rows F_x, F_y, B_x, B_y as functions of the currents.
using GMatrix = Eigen::Matrix<double, 4, kNumCoils>;
/// A quadratic form in the currents (e.g. the Hessian of a force component).
using CurrentsMatrix = Eigen::Matrix<double, kNumCoils, kNumCoils>;
/// Derivative of a planar vector with respect to the currents.
using Mat2x5 = Eigen::Matrix<double, 2, kNumCoils>;

}  // namespace ferro
