#pragma once
// The guards both online identifiers put on what they learn (docs/estimation.md, "Adaptation"):
// a gain's spread kept below its prior's, and the gain handed to the controllers moved towards
// its target at a bounded rate.

#include <algorithm>
#include <cmath>

#include <Eigen/Core>

namespace ferro::estimation {

/// An unexcited state's variance would grow without bound under its random walk: scales its row
/// and column so that it is at most `max_variance` (a congruence: stays positive semi-definite).
template <typename Covariance>
void capVariance(Covariance& covariance, int i, double max_variance) {
  const double variance = covariance(i, i);
  if (variance <= max_variance) return;
  const double shrink = std::sqrt(max_variance / variance);
  covariance.row(i) *= shrink;
  covariance.col(i) *= shrink;
}

/// `used` moved towards `target` by at most `step`.
inline double rateLimited(double used, double target, double step) {
  return used + std::clamp(target - used, -step, step);
}

}  // namespace ferro::estimation
