#include "ferro/mpc/pid_baseline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

#include "pseudo_inverse.hpp"

namespace ferro::mpc {

namespace {

void requireNonNegative(const char* name, double value) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    throw std::invalid_argument(fmt::format("PidBaseline: {} must be finite and >= 0 (got {:g})", name, value));
  }
}

}  // namespace

PidSettings paperPidSettings(const Rig& rig, const PidTuning& tuning) {
  const double drag = rig.droplet.drag_n_s_per_m;
  PidSettings s;
  s.kd_n_s_per_m = tuning.derivative_drag_ratio * drag;
  s.kp_n_per_m = tuning.bandwidth_rad_s * (drag + s.kd_n_s_per_m);
  s.ki_n_per_m_s = tuning.integral_corner_rad_s * s.kp_n_per_m;
  s.integral_limit_n = tuning.integral_limit_n;
  s.free_field_t = tuning.free_field_t;
  s.saturation = tuning.saturation;
  return s;
}

double feasibleForceFraction(const Currents& force_part, const Currents& field_part, double limit_a) {
  double fraction = 1.0;
  for (int i = 0; i < kNumCoils; ++i) {
    const double a = force_part(i);
    const double c = field_part(i);
    if (std::abs(c) > limit_a) return 0.0;
    // The coil reaches the limit on the side its force part pushes towards.
    if (a > 0.0) fraction = std::min(fraction, (limit_a - c) / a);
    if (a < 0.0) fraction = std::min(fraction, (-limit_a - c) / a);
  }
  return std::max(fraction, 0.0);
}

bool applyCurrentLimit(Currents& currents, double limit_a, SaturationPolicy policy) {
  Eigen::Index peak_coil = 0;
  const double peak = currents.cwiseAbs().maxCoeff(&peak_coil);
  if (!(peak > limit_a)) return false;
  if (policy != SaturationPolicy::kClip) {
    currents *= limit_a / peak;
    // The product can land an ulp above the limit; the peak coil belongs exactly on it.
    currents(peak_coil) = std::copysign(limit_a, currents(peak_coil));
  }
  // After scaling this only removes rounding excess from coils that tied with the peak.
  currents = currents.cwiseMax(-limit_a).cwiseMin(limit_a);
  return true;
}

PidBaseline::PidBaseline(const Rig& rig, const FieldMap& controller_map, control::Reference reference,
                         const PidSettings& settings)
    : rig_(rig),
      actuation_(controller_map, rig.droplet.forceCoefficient()),
      deformation_(rig.deformation),
      reference_(std::move(reference)),
      settings_(settings) {
  requireNonNegative("kp_n_per_m", settings_.kp_n_per_m);
  requireNonNegative("ki_n_per_m_s", settings_.ki_n_per_m_s);
  requireNonNegative("kd_n_s_per_m", settings_.kd_n_s_per_m);
  requireNonNegative("integral_limit_n", settings_.integral_limit_n);
  requireNonNegative("free_field_t", settings_.free_field_t);
  if (!(rig_.coils.max_current_a > 0.0)) {
    throw std::invalid_argument("PidBaseline: the rig's max_current_a must be > 0");
  }
  requireFollowable(reference_);
}

const control::Command& PidBaseline::step(const Estimate& estimate, double t_s) {
  return step(estimate, t_s, reference_.sample(t_s));
}

const control::Command& PidBaseline::step(const Estimate& estimate, double t_s,
                                          const control::ReferenceSample& reference) {
  const auto start = std::chrono::steady_clock::now();
  if (!control(estimate, t_s, reference)) safeStop();
  command_.solve_ms = control::elapsedMs(start);
  return command_;
}

bool PidBaseline::control(const Estimate& estimate, double t_s, const control::ReferenceSample& reference) {
  const Vec2& position = estimate.droplet_position;
  if (estimate.lost || !std::isfinite(t_s) || !position.allFinite()) return false;
  // A calibrated map extrapolates badly: acting on a G we know to be wrong is worse than stopping.
  if (!actuation_.map().contains(position)) return false;
  if (reference.has_deformation && !(reference.sigma > 1.0 && reference.sigma < deformation_.sigmaMax())) return false;

  const Vec2 error = reference.path.position - position;

  // State is computed in locals and committed only once the whole step is known to be sound.
  const double dt = first_ ? 0.0 : t_s - previous_t_;
  Vec2 integral = integral_;
  Vec2 derivative = Vec2::Zero();
  if (dt > 0.0) {
    integral += error * dt;
    derivative = (error - previous_error_) / dt;
  }
  Vec2 integral_force = settings_.ki_n_per_m_s * integral;
  const double integral_norm = integral_force.norm();
  if (integral_norm > settings_.integral_limit_n) {
    // Clamping the accumulator, not just the term, is what stops the wind-up.
    integral *= settings_.integral_limit_n / integral_norm;
    integral_force = settings_.ki_n_per_m_s * integral;
  }
  const Vec2 force = settings_.kp_n_per_m * error + integral_force + settings_.kd_n_s_per_m * derivative;
  const Vec2 field = desiredFieldFor(reference, force, estimate);

  actuation_.map().evaluate(position, 1, jet_);
  const GMatrix g = actuation_.gMatrix(jet_, field);
  // A non-finite reference or jet (e.g. at a coil's source) must not reach the SVD.
  if (!g.allFinite() || !force.allFinite() || !field.allFinite()) return false;
  // (11) is linear in the demand, so the currents split into a force part and a field part.
  const PseudoInverse pseudo_inverse(g);
  const Currents force_part = pseudo_inverse.currents(force, Vec2::Zero());
  const Currents field_part = pseudo_inverse.currents(Vec2::Zero(), field);
  if (!force_part.allFinite() || !field_part.allFinite()) return false;

  const double limit = rig_.coils.max_current_a;
  Currents currents = force_part + field_part;
  bool limited = false;
  if (settings_.saturation == SaturationPolicy::kReduceForce) {
    const double fraction = feasibleForceFraction(force_part, field_part, limit);
    currents = fraction * force_part + field_part;
    // Only a field the coils cannot make alone, or rounding, is left for the limit here.
    const bool field_limited = applyCurrentLimit(currents, limit, SaturationPolicy::kScale);
    limited = fraction < 1.0 || field_limited;
  } else {
    limited = applyCurrentLimit(currents, limit, settings_.saturation);
  }
  command_.currents = currents;
  command_.status = limited ? control::SolveStatus::kSaturated : control::SolveStatus::kOk;
  integral_ = integral;
  previous_error_ = error;
  previous_t_ = t_s;
  first_ = false;
  desired_force_ = force;
  desired_field_ = field;
  return true;
}

Vec2 PidBaseline::desiredFieldFor(const control::ReferenceSample& reference, const Vec2& force,
                                  const Estimate& estimate) const {
  const bool have_previous = desired_field_.squaredNorm() > 0.0;
  Vec2 axis;
  double magnitude = 0.0;
  if (reference.has_deformation) {
    axis = reference.axis;
    magnitude = deformation_.fieldForSigma(reference.sigma);
  } else {
    magnitude = settings_.free_field_t;
    if (force.squaredNorm() > 0.0) {
      axis = force.normalized();
    } else if (have_previous) {
      axis = desired_field_.normalized();
    } else {
      axis = estimate.droplet_axis.normalized();
    }
  }
  const Vec2& sign_hint = have_previous ? desired_field_ : force;
  if (axis.dot(sign_hint) < 0.0) axis = -axis;
  return magnitude * axis;
}

void PidBaseline::safeStop() {
  command_.currents.setZero();
  command_.status = control::SolveStatus::kSafeStop;
  // With the coils off there is no field whose sign must be kept.
  desired_force_.setZero();
  desired_field_.setZero();
}

void PidBaseline::requireFollowable(const control::Reference& reference) const {
  const control::DeformationSpec& spec = reference.deformation();
  if (spec.mode == control::DeformationMode::kNone) {
    if (!(settings_.free_field_t > 0.0)) {
      throw std::invalid_argument(
          "PidBaseline: free_field_t must be > 0 in deformation mode none: without a field the "
          "droplet feels no force");
    }
  } else if (!(spec.sigma > 1.0 && spec.sigma < deformation_.sigmaMax())) {
    throw std::invalid_argument(fmt::format(
        "PidBaseline: deformation sigma must lie in (1, {:g}) for this rig (got {:g}); sigma = 1 needs zero field, "
        "which leaves no force",
        deformation_.sigmaMax(), spec.sigma));
  }
}

void PidBaseline::follow(control::Reference reference) {
  requireFollowable(reference);
  reference_ = std::move(reference);
  reset();
}

void PidBaseline::reset() {
  integral_.setZero();
  previous_error_.setZero();
  previous_t_ = 0.0;
  first_ = true;
  desired_force_.setZero();
  desired_field_.setZero();
  command_.currents.setZero();
  command_.status = control::SolveStatus::kOk;
  command_.solve_ms = 0.0;
}

}  // namespace ferro::mpc
