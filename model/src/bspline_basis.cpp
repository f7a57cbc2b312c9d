#include "ferro/model/bspline_basis.hpp"

#include <cstddef>

namespace ferro {

void splineBasis(double t, int order, SplineBasisValues& values) {
  constexpr std::size_t p = kSplineDegree;
  // levels[q][r]: the degree-q functions non-zero on the interval, by the Cox–de Boor recursion
  // with unit knot spacing, where every denominator is the degree q itself.
  std::array<std::array<double, kSplineSupport>, kSplineSupport> levels{};
  levels[0][0] = 1.0;
  for (std::size_t q = 1; q <= p; ++q) {
    const auto& lower = levels[q - 1];
    const double dq = static_cast<double>(q);
    for (std::size_t r = 0; r <= q; ++r) {
      const double dr = static_cast<double>(r);
      const double left = r > 0 ? (t + dq - dr) * lower[r - 1] : 0.0;
      const double right = r < q ? (dr + 1.0 - t) * lower[r] : 0.0;
      levels[q][r] = (left + right) / dq;
    }
  }
  // With unit spacing dN_{i,q}/du = N_{i,q-1} - N_{i+1,q-1}: the d-th derivative of degree p is
  // the d-fold backward difference of degree p - d.
  for (std::size_t d = 0; d <= static_cast<std::size_t>(order); ++d) {
    std::array<double, kSplineSupport> v = levels[p - d];
    for (std::size_t len = p - d + 1; len <= p; ++len) {
      std::array<double, kSplineSupport> w{};
      for (std::size_t r = 0; r <= len; ++r) w[r] = (r > 0 ? v[r - 1] : 0.0) - (r < len ? v[r] : 0.0);
      v = w;
    }
    values[d] = v;
  }
}

}  // namespace ferro
