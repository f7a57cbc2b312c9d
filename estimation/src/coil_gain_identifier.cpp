#include "ferro/estimation/coil_gain_identifier.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "ferro/model/deformation.hpp"
#include "gain_guard.hpp"

namespace ferro::estimation {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("CoilGainSettings: " + what);
}

const CoilGainSettings& validated(const CoilGainSettings& s) {
  require(s.prior_std > 0.0 && s.excited_std > 0.0, "prior_std and excited_std must be > 0");
  require(s.random_walk_per_sqrt_s >= 0.0 && s.max_rate_per_s >= 0.0, "random_walk and max_rate_per_s must be >= 0");
  require(s.min_gain > 0.0 && s.min_gain <= 1.0 && s.max_gain >= 1.0, "need 0 < min_gain <= 1 <= max_gain");
  require(s.min_sigma >= 1.0, "min_sigma must be >= 1");
  require(s.restart_residual_rad > 0.0, "restart_residual_rad must be > 0");
  return s;
}

}  // namespace

void propagateOpenLoopAxis(OpenLoopAxis& axis, const FieldMatrix& field_matrix, const Currents& currents, double h_s,
                           double axis_time_constant_s, double hold_field_t) {
  if (!axis.started) return;
  const Vec2 field = field_matrix * currents;
  const double magnitude_sq = field.squaredNorm();
  if (magnitude_sq <= hold_field_t * hold_field_t) return;
  const double pull = -std::expm1(-h_s / axis_time_constant_s);
  const double target = std::atan2(field.y(), field.x());
  // d angle(B) / d ln γ_i = (B × M_i) I_i / |B|², M_i coil i's column.
  Currents turn;
  for (int i = 0; i < kNumCoils; ++i) {
    turn[i] = (field.x() * field_matrix(1, i) - field.y() * field_matrix(0, i)) * currents[i] / magnitude_sq;
  }
  axis.angle_rad += pull * axialAngleDifference(target, axis.angle_rad);
  axis.sensitivity = (1.0 - pull) * axis.sensitivity + pull * turn;
}

CoilGainIdentifier::CoilGainIdentifier(const CoilGainSettings& settings)
    : settings_(validated(settings)),
      covariance_(CoilMatrix::Identity() * (settings_.enabled ? settings_.prior_std * settings_.prior_std : 0.0)) {}

void CoilGainIdentifier::restart(OpenLoopAxis& axis, double measured_angle_rad) {
  axis.started = true;
  axis.angle_rad = measured_angle_rad;
  axis.sensitivity.setZero();
}

void CoilGainIdentifier::correct(OpenLoopAxis& axis, double measured_angle_rad, double variance_rad2) {
  if (!axis.started) {
    restart(axis, measured_angle_rad);
    return;
  }
  const double residual = axialAngleDifference(measured_angle_rad, axis.angle_rad);
  if (std::abs(residual) > settings_.restart_residual_rad) {
    restart(axis, measured_angle_rad);
    return;
  }
  if (!settings_.enabled) return;
  const Currents& h = axis.sensitivity;
  const Currents ph = covariance_ * h;
  const double innovation_variance = h.dot(ph) + variance_rad2;
  const Currents gain = ph / innovation_variance;
  const Currents step = gain * residual;
  log_gains_ += step;
  covariance_ -= gain * ph.transpose();
  covariance_ = 0.5 * (covariance_ + covariance_.transpose());
  // The open-loop axis as it would have run with the new gains, to first order.
  axis.angle_rad += h.dot(step);
}

void CoilGainIdentifier::adapt(double elapsed_s) {
  if (!settings_.enabled) return;
  const double walk = settings_.random_walk_per_sqrt_s;
  covariance_ += walk * walk * elapsed_s * CoilMatrix::Identity();
  const double prior_variance = settings_.prior_std * settings_.prior_std;
  for (int i = 0; i < kNumCoils; ++i) capVariance(covariance_, i, prior_variance);
  log_gains_ = log_gains_.cwiseMax(std::log(settings_.min_gain)).cwiseMin(std::log(settings_.max_gain));
  const Currents spread = spreads();
  const double step = settings_.max_rate_per_s * elapsed_s;
  for (int i = 0; i < kNumCoils; ++i) {
    const double target = spread[i] < settings_.excited_std ? log_gains_[i] : 0.0;
    used_log_gains_[i] = rateLimited(used_log_gains_[i], target, step);
  }
}

Currents CoilGainIdentifier::spreads() const {
  // Without the common part: Π P Π with Π = I − 1 1ᵀ / n.
  const CoilMatrix projection = CoilMatrix::Identity() - CoilMatrix::Constant(1.0 / static_cast<double>(kNumCoils));
  const CoilMatrix differential = projection * covariance_ * projection;
  return differential.diagonal().cwiseMax(0.0).cwiseSqrt();
}

}  // namespace ferro::estimation
