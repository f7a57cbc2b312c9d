#include "ferro/model/deformation.hpp"

#include <cmath>
#include <stdexcept>

namespace ferro {

DeformationLaw::DeformationLaw(const DeformationSettings& settings) : settings_(settings) {}

double DeformationLaw::sigma(double field_t) const {
  const double span = settings_.sigma_max - 1.0;
  return 1.0 + span * std::tanh(settings_.sigma_per_t * field_t / span);
}

double DeformationLaw::sigmaDerivative(double field_t) const {
  const double span = settings_.sigma_max - 1.0;
  const double th = std::tanh(settings_.sigma_per_t * field_t / span);
  return settings_.sigma_per_t * (1.0 - th * th);
}

double DeformationLaw::sigmaSecondDerivative(double field_t) const {
  const double span = settings_.sigma_max - 1.0;
  const double th = std::tanh(settings_.sigma_per_t * field_t / span);
  return -2.0 * settings_.sigma_per_t * settings_.sigma_per_t / span * th * (1.0 - th * th);
}

double DeformationLaw::fieldForSigma(double sigma) const {
  const double span = settings_.sigma_max - 1.0;
  if (sigma < 1.0 || sigma >= settings_.sigma_max) {
    throw std::invalid_argument("DeformationLaw::fieldForSigma: sigma outside [1, sigma_max)");
  }
  return span / settings_.sigma_per_t * std::atanh((sigma - 1.0) / span);
}

Footprint Footprint::fromSigma(const Vec2& center, const Vec2& axis, double sigma, double radius_m) {
  Footprint f;
  f.center = center;
  f.axis = axis.normalized();
  const double root = std::sqrt(sigma);
  f.a = radius_m * root;
  f.b = radius_m / root;
  return f;
}

double axialAngleDifference(double a_rad, double b_rad) {
  double d = std::fmod(a_rad - b_rad + M_PI / 2.0, M_PI);
  if (d < 0.0) d += M_PI;
  return d - M_PI / 2.0;
}

}  // namespace ferro
