#pragma once
// The paper's current allocation (11), I = G(p, B)† [F; B], shared by the PID baseline and the
// NMPCs' cold starts.

#include <Eigen/SVD>

#include "ferro/model/actuation.hpp"

namespace ferro::mpc {

/// G's pseudo-inverse, decomposed once for any number of demands. Fixed-size JacobiSVD works on
/// the stack; its solve() is the minimum-norm least-squares solution, i.e. the pseudo-inverse
/// also where G loses rank.
class PseudoInverse {
 public:
  explicit PseudoInverse(const GMatrix& g) : svd_(g, Eigen::ComputeFullU | Eigen::ComputeFullV) {}

  /// The currents that make the force F [N] and the field B [T]; (11) is linear in the demand.
  Currents currents(const Vec2& force_n, const Vec2& field_t) const {
    Eigen::Matrix<double, 4, 1> demand;
    demand << force_n, field_t;
    return svd_.solve(demand);
  }

 private:
  Eigen::JacobiSVD<GMatrix> svd_;
};

/// A cold start's currents for (F, B): those of (11), scaled into ±limit_a; where they are zero
/// or not finite, half the limit on every coil. Never I = 0: the force is quadratic in I, so
/// zero currents are a stationary point.
inline Currents coldStartCurrents(const PseudoInverse& g, const Vec2& force_n, const Vec2& field_t, double limit_a) {
  Currents u = g.currents(force_n, field_t);
  const double peak = u.cwiseAbs().maxCoeff();
  if (!(peak > 0.0) || !u.allFinite()) u = Currents::Constant(0.5 * limit_a);
  if (peak > limit_a) u *= limit_a / peak;
  return u;
}

}  // namespace ferro::mpc
