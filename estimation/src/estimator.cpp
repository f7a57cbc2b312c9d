#include "ferro/estimation/estimator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

#include "gain_guard.hpp"

namespace ferro::estimation {
namespace {

/// Times closer than this are the same instant (they come from sums of cycle lengths).
constexpr double kTimeEpsilon = 1e-9;
/// A measured sigma this close to 1 has an axis too faint to be worth a correction.
constexpr double kMinAxisElongation = 1e-2;

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("EstimatorSettings: " + what);
}

const EstimatorSettings& validated(const EstimatorSettings& s) {
  require(s.position_noise_m > 0.0 && s.sigma_noise > 0.0 && s.angle_noise_rad > 0.0, "measurement noises must be > 0");
  require(s.force_error_fraction >= 0.0 && s.disturbance_force_n >= 0.0, "force noises must be >= 0");
  require(s.disturbance_time_constant_s > 0.0 && s.shape_time_constant_s > 0.0 && s.axis_time_constant_s > 0.0,
          "time constants must be > 0");
  require(s.initial_speed_std_m_s > 0.0, "initial_speed_std_m_s must be > 0");
  require(s.axis_hold_field_t >= 0.0 && s.sigma_random_walk >= 0.0 && s.angle_random_walk_rad >= 0.0 &&
              s.ball_acceleration_noise >= 0.0,
          "hold field and random walks must be >= 0");
  require(s.min_confidence > 0.0 && s.min_confidence <= 1.0, "min_confidence must lie in (0, 1]");
  require(s.lost_after_frames >= 1, "lost_after_frames must be >= 1");
  const AdaptationSettings& a = s.adaptation;
  require(a.prior_std > 0.0 && a.mobility_excited_std > 0.0 && a.drag_excited_std > 0.0,
          "adaptation: prior_std and the excited spreads must be > 0");
  require(a.mobility_random_walk_per_sqrt_s >= 0.0 && a.drag_random_walk_per_sqrt_s >= 0.0 && a.max_rate_per_s >= 0.0 &&
              a.contact_margin_m >= 0.0,
          "adaptation: random walks, max_rate_per_s and contact_margin_m must be >= 0");
  require(a.min_gain > 0.0 && a.min_gain <= 1.0 && a.max_gain >= 1.0, "adaptation: need 0 < min_gain <= 1 <= max_gain");
  return s;
}

double angleOf(const Vec2& axis) { return std::atan2(axis.y(), axis.x()); }

CoilGainSettings coilGainSettings(const AdaptationSettings& adaptation) {
  CoilGainSettings s = adaptation.coil_gains;
  s.enabled = s.enabled && adaptation.enabled;
  return s;
}

}  // namespace

Estimator::Estimator(const Rig& rig, const FieldMap& map, const EstimatorSettings& settings)
    : settings_(validated(settings)),
      map_(map),
      actuation_(map_, rig.droplet.forceCoefficient()),
      model_(actuation_, rig.droplet.massKg(), rig.droplet.drag_n_s_per_m, settings_.disturbance_time_constant_s),
      drag_n_s_per_m_(rig.droplet.drag_n_s_per_m),
      coil_gains_(coilGainSettings(settings_.adaptation)),
      droplet_radius_m_(rig.droplet.footprint_radius_m),
      ball_radius_m_(rig.ball.diameter_m / 2.0),
      deformation_(rig.deformation),
      cycle_s_(rig.cycle_s) {}

void Estimator::reset() {
  state_ = State{};
  coil_gains_ = CoilGainIdentifier(coilGainSettings(settings_.adaptation));
  map_.setCoilGains(Currents::Ones());
  learnt_over_handed_ = Currents::Ones();
  droplet_started_ = false;
  object_started_.fill(false);
  object_misses_.fill(0);
  object_count_ = 0;
  misses_ = 0;
  sent_count_ = 0;
  nis_ = std::numeric_limits<double>::quiet_NaN();
}

void Estimator::command(const Currents& currents, double t_s) {
  if (sent_count_ > 0 && t_s < sent_[(sent_count_ - 1) % kHistory].t_s - kTimeEpsilon) {
    throw std::invalid_argument("Estimator::command: commands must come in time order");
  }
  sent_[sent_count_ % kHistory] = Sent{t_s, currents};
  ++sent_count_;
}

const Currents& Estimator::commandAt(double t_s, double& next_t_s) const {
  next_t_s = std::numeric_limits<double>::infinity();
  const std::size_t available = std::min(sent_count_, kHistory);
  for (std::size_t back = 1; back <= available; ++back) {
    const Sent& sent = sent_[(sent_count_ - back) % kHistory];
    if (sent.t_s <= t_s + kTimeEpsilon) return sent.currents;
    next_t_s = sent.t_s;
  }
  return zero_;
}

void Estimator::propagate(State& state, double t_s) {
  while (state.t_s < t_s - kTimeEpsilon) {
    double next_t_s = 0.0;
    const Currents& currents = commandAt(state.t_s, next_t_s);
    const double until = std::min(next_t_s, t_s);
    step(state, currents, until - state.t_s);
    state.t_s = until;
  }
}

void Estimator::step(State& state, const Currents& currents, double h) {
  if (droplet_started_) {
    model_.step(state.droplet, currents, h, data_, step_);
    state.droplet = step_.next;
    // The map has the gains handed to the controllers; the open-loop axis runs on the learnt ones.
    propagateOpenLoopAxis(state.axis_model, data_.jet.b * learnt_over_handed_.asDiagonal(), currents, h,
                          settings_.axis_time_constant_s, settings_.axis_hold_field_t);
    const DragStepCoefficients& c = step_.drag_step;
    const Mat8& a = step_.jacobian;
    const Mat2 identity = Mat2::Identity();
    const double decay = std::exp(-h / settings_.disturbance_time_constant_s);
    // The force error enters like the force; its variance is per cycle, so scaled by h.
    Eigen::Matrix<double, 8, 2> input = Eigen::Matrix<double, 8, 2>::Zero();
    input.block<2, 2>(0, 0) = c.pf * identity;
    input.block<2, 2>(2, 0) = c.vf * identity;
    const double force_error = settings_.force_error_fraction * step_.model_force.norm();
    Mat8 noise = (force_error * force_error * h / cycle_s_) * input * input.transpose();
    const double wander = settings_.disturbance_force_n;
    noise.block<2, 2>(4, 4) += wander * wander * (1.0 - decay * decay) * identity;
    if (settings_.adaptation.enabled) {
      const double mobility_walk = settings_.adaptation.mobility_random_walk_per_sqrt_s;
      const double drag_walk = settings_.adaptation.drag_random_walk_per_sqrt_s;
      noise(DropletFilterIndex::kLogMobility, DropletFilterIndex::kLogMobility) = mobility_walk * mobility_walk * h;
      noise(DropletFilterIndex::kLogDrag, DropletFilterIndex::kLogDrag) = drag_walk * drag_walk * h;
    }
    state.droplet_covariance = a * state.droplet_covariance * a.transpose() + noise;

    const Vec2& field = data_.b;
    const double shape_pull = -std::expm1(-h / settings_.shape_time_constant_s);
    state.sigma += shape_pull * (deformation_.sigma(field.norm()) - state.sigma);
    state.sigma_variance = (1.0 - shape_pull) * (1.0 - shape_pull) * state.sigma_variance +
                           settings_.sigma_random_walk * settings_.sigma_random_walk * h;
    double axis_pull = 0.0;
    if (field.norm() > settings_.axis_hold_field_t) {
      axis_pull = -std::expm1(-h / settings_.axis_time_constant_s);
      state.angle_rad += axis_pull * axialAngleDifference(angleOf(field), state.angle_rad);
    }
    state.angle_variance = (1.0 - axis_pull) * (1.0 - axis_pull) * state.angle_variance +
                           settings_.angle_random_walk_rad * settings_.angle_random_walk_rad * h;
  }
  for (std::size_t k = 0; k < object_started_.size(); ++k) {
    if (!object_started_[k]) continue;
    Mat4 a = Mat4::Identity();
    a.block<2, 2>(0, 2) = h * Mat2::Identity();
    state.objects[k] = a * state.objects[k];
    const double q = settings_.ball_acceleration_noise * settings_.ball_acceleration_noise;
    Mat4 noise = Mat4::Zero();
    noise.block<2, 2>(0, 0) = (q * h * h * h / 3.0) * Mat2::Identity();
    noise.block<2, 2>(0, 2) = noise.block<2, 2>(2, 0) = (q * h * h / 2.0) * Mat2::Identity();
    noise.block<2, 2>(2, 2) = (q * h) * Mat2::Identity();
    state.object_covariances[k] = a * state.object_covariances[k] * a.transpose() + noise;
  }
}

double Estimator::positionVariance(const Observation& observation) const {
  const double scale = settings_.position_noise_m / std::max(observation.confidence, settings_.min_confidence);
  return scale * scale;
}

double Estimator::angleVariance(double measured_sigma) const {
  const double spread = settings_.angle_noise_rad / std::max(measured_sigma - 1.0, kMinAxisElongation);
  return spread * spread;
}

void Estimator::correct(const Observation& observation) {
  if (observation.t_s < state_.t_s - kTimeEpsilon) {
    throw std::invalid_argument("Estimator::correct: observations must come in time order");
  }
  const double elapsed_s = observation.t_s - state_.t_s;
  propagate(state_, observation.t_s);
  if (observation.lost) {
    ++misses_;
  } else {
    if (!droplet_started_ || misses_ >= settings_.lost_after_frames) {
      startDroplet(observation);
    } else {
      correctDroplet(observation);
    }
    misses_ = 0;
  }
  if (droplet_started_) {
    adapt(elapsed_s);
    coil_gains_.adapt(elapsed_s);
    // The filter's force model keeps the controllers' coil gains, so that its disturbance is
    // one for their model (the droplet's gains are reconciled in estimate()).
    const Currents handed = coil_gains_.handedGains();
    map_.setCoilGains(handed);
    learnt_over_handed_ = coil_gains_.gains().cwiseQuotient(handed);
  }
  if (observation.object_count > 0) {
    object_count_ = std::min(observation.object_count, kMaxObjects);
    for (int k = 0; k < object_count_; ++k) {
      const ObjectObservation& seen = observation.objects[static_cast<std::size_t>(k)];
      if (seen.found) {
        correctObject(k, seen.position);
        object_misses_[static_cast<std::size_t>(k)] = 0;
      } else {
        ++object_misses_[static_cast<std::size_t>(k)];
      }
    }
  } else if (observation.ball_found) {
    // A tracker without a scene reports only the ball: object 0.
    correctObject(0, observation.ball_position);
  }
}

void Estimator::startDroplet(const Observation& observation) {
  // A restarted track keeps the disturbance and the gains it had learnt: they belong to the
  // place, the rig and the droplet.
  const bool restart = droplet_started_;
  const Vec2 disturbance = restart ? Vec2(state_.droplet.segment<2>(4)) : Vec2::Zero();
  const Vec2 gains = restart ? Vec2(state_.droplet.tail<2>()) : Vec2::Zero();
  const double prior = settings_.adaptation.enabled ? settings_.adaptation.prior_std : 0.0;
  const Mat2 gains_covariance =
      restart ? Mat2(state_.droplet_covariance.bottomRightCorner<2, 2>()) : Mat2(prior * prior * Mat2::Identity());
  state_.droplet << observation.droplet_position, Vec2::Zero(), disturbance, gains;
  Vec6 variance;
  const double speed = settings_.initial_speed_std_m_s;
  const double wander = settings_.disturbance_force_n;
  const double position = positionVariance(observation);
  variance << position, position, speed * speed, speed * speed, wander * wander, wander * wander;
  state_.droplet_covariance = Mat8::Zero();
  state_.droplet_covariance.topLeftCorner<6, 6>() = variance.asDiagonal();
  state_.droplet_covariance.bottomRightCorner<2, 2>() = gains_covariance;
  state_.sigma = observation.droplet_sigma;
  state_.sigma_variance = settings_.sigma_noise * settings_.sigma_noise;
  state_.angle_rad = angleOf(observation.droplet_axis);
  state_.angle_variance = std::min(angleVariance(observation.droplet_sigma), M_PI * M_PI / 4.0);
  CoilGainIdentifier::restart(state_.axis_model, state_.angle_rad);
  droplet_started_ = true;
}

bool Estimator::touching() const {
  const double reach = droplet_radius_m_ * std::sqrt(std::max(state_.sigma, 1.0)) + ball_radius_m_ +
                       settings_.adaptation.contact_margin_m;
  const Vec2 droplet = state_.droplet.segment<2>(0);
  for (std::size_t i = 0; i < object_started_.size(); ++i) {
    if (object_started_[i] && (state_.objects[i].segment<2>(0) - droplet).norm() < reach) return true;
  }
  return false;
}

void Estimator::correctDroplet(const Observation& observation) {
  const Mat2 r = positionVariance(observation) * Mat2::Identity();
  const Mat8& p = state_.droplet_covariance;
  const Mat2 s = p.block<2, 2>(0, 0) + r;
  const Mat2 s_inverse = s.inverse();
  Eigen::Matrix<double, 8, 2> gain = p.block<8, 2>(0, 0) * s_inverse;
  // Held while touching: with those rows zeroed the Joseph form below is still the exact
  // covariance of the update.
  const bool touched = touching();
  if (touched) gain.bottomRows<2>().setZero();
  const Vec2 innovation = observation.droplet_position - state_.droplet.segment<2>(0);
  nis_ = innovation.dot(s_inverse * innovation);
  state_.droplet += gain * innovation;
  // Joseph form: stays symmetric and positive definite whatever the rounding.
  Mat8 keep = Mat8::Identity();
  keep.block<8, 2>(0, 0) -= gain;
  state_.droplet_covariance = keep * p * keep.transpose() + gain * r * gain.transpose();

  const double sigma_gain =
      state_.sigma_variance / (state_.sigma_variance + settings_.sigma_noise * settings_.sigma_noise);
  state_.sigma += sigma_gain * (observation.droplet_sigma - state_.sigma);
  state_.sigma_variance *= 1.0 - sigma_gain;
  const double angle_gain = state_.angle_variance / (state_.angle_variance + angleVariance(observation.droplet_sigma));
  state_.angle_rad += angle_gain * axialAngleDifference(angleOf(observation.droplet_axis), state_.angle_rad);
  state_.angle_variance *= 1.0 - angle_gain;
  if (!touched && observation.droplet_sigma >= coil_gains_.settings().min_sigma) {
    coil_gains_.correct(state_.axis_model, angleOf(observation.droplet_axis), angleVariance(observation.droplet_sigma));
  }
}

void Estimator::adapt(double elapsed_s) {
  const AdaptationSettings& a = settings_.adaptation;
  if (!a.enabled) return;
  const double step = a.max_rate_per_s * elapsed_s;
  const double prior_variance = a.prior_std * a.prior_std;
  for (const int i : {DropletFilterIndex::kLogMobility, DropletFilterIndex::kLogDrag}) {
    const bool mobility = i == DropletFilterIndex::kLogMobility;
    double& value = state_.droplet(i);
    value = std::clamp(value, std::log(a.min_gain), std::log(a.max_gain));
    capVariance(state_.droplet_covariance, i, prior_variance);
    const bool excited =
        std::sqrt(state_.droplet_covariance(i, i)) < (mobility ? a.mobility_excited_std : a.drag_excited_std);
    double& used = mobility ? state_.used_log_mobility : state_.used_log_drag;
    used = rateLimited(used, excited ? value : 0.0, step);
  }
}

Vec2 Estimator::disturbanceForHandedGains(const State& state, double t_s) {
  // The filter's model m v' = g F + d − r k_d v and the controllers' with the handed g_h, r_h
  // agree at this state and the command in force when d_h = d + (g − g_h) F − (r − r_h) k_d v.
  using I = DropletFilterIndex;
  const Vec2 d = state.droplet.segment<2>(I::kDisturbance);
  const double drag_gain = std::exp(state.droplet(I::kLogDrag));
  const double force_gain = std::exp(state.droplet(I::kLogMobility)) * drag_gain;
  const double handed_drag_gain = std::exp(state.used_log_drag);
  const double handed_force_gain = std::exp(state.used_log_mobility) * handed_drag_gain;
  if (force_gain == handed_force_gain && drag_gain == handed_drag_gain) return d;
  double next_t_s = 0.0;
  actuation_.evaluate(state.droplet.segment<2>(I::kPosition), commandAt(t_s, next_t_s), 0, data_);
  return d + (force_gain - handed_force_gain) * data_.force -
         (drag_gain - handed_drag_gain) * drag_n_s_per_m_ * state.droplet.segment<2>(I::kVelocity);
}

Estimator::Adaptation Estimator::adaptation() const {
  using I = DropletFilterIndex;
  const Mat8& p = state_.droplet_covariance;
  return {state_.droplet(I::kLogMobility), std::sqrt(p(I::kLogMobility, I::kLogMobility)), state_.droplet(I::kLogDrag),
          std::sqrt(p(I::kLogDrag, I::kLogDrag))};
}

void Estimator::correctObject(int k, const Vec2& measured) {
  const std::size_t i = static_cast<std::size_t>(k);
  const double variance = settings_.position_noise_m * settings_.position_noise_m;
  // An object lost for long restarts at rest where it is seen again.
  if (!object_started_[i] || object_misses_[i] >= settings_.lost_after_frames) {
    const double speed = settings_.initial_speed_std_m_s;
    state_.objects[i] << measured, Vec2::Zero();
    Vec4 spread;
    spread << variance, variance, speed * speed, speed * speed;
    state_.object_covariances[i] = spread.asDiagonal();
    object_started_[i] = true;
    return;
  }
  const Mat4& p = state_.object_covariances[i];
  const Mat2 s = p.block<2, 2>(0, 0) + variance * Mat2::Identity();
  const Eigen::Matrix<double, 4, 2> gain = p.block<4, 2>(0, 0) * s.inverse();
  state_.objects[i] += gain * (measured - state_.objects[i].segment<2>(0));
  Mat4 keep = Mat4::Identity();
  keep.block<4, 2>(0, 0) -= gain;
  state_.object_covariances[i] = keep * p * keep.transpose() + variance * gain * gain.transpose();
}

const Estimate& Estimator::estimate(double t_s) {
  if (t_s < state_.t_s - kTimeEpsilon) {
    throw std::invalid_argument("Estimator::estimate: t_s lies before the last observation");
  }
  predicted_ = state_;
  propagate(predicted_, t_s);
  Estimate& e = estimate_;
  e.t_s = t_s;
  e.lost = !droplet_started_ || misses_ >= settings_.lost_after_frames;
  e.droplet_position = predicted_.droplet.segment<2>(0);
  e.droplet_velocity = predicted_.droplet.segment<2>(2);
  e.mobility_gain = std::exp(predicted_.used_log_mobility);
  e.drag_gain = std::exp(predicted_.used_log_drag);
  e.disturbance_force = disturbanceForHandedGains(predicted_, t_s);
  e.coil_gains = coil_gains_.handedGains();
  e.droplet_position_covariance = predicted_.droplet_covariance.block<2, 2>(0, 0);
  e.droplet_sigma = std::max(predicted_.sigma, 1.0);
  e.droplet_axis = Vec2(std::cos(predicted_.angle_rad), std::sin(predicted_.angle_rad));
  e.has_ball = object_started_[0];
  e.ball_position = predicted_.objects[0].segment<2>(0);
  e.ball_velocity = predicted_.objects[0].segment<2>(2);
  e.object_count = object_count_;
  for (int k = 0; k < object_count_; ++k) {
    const std::size_t i = static_cast<std::size_t>(k);
    e.objects[i].tracked = object_started_[i];
    e.objects[i].lost = object_misses_[i] >= settings_.lost_after_frames;
    e.objects[i].position = predicted_.objects[i].segment<2>(0);
    e.objects[i].velocity = predicted_.objects[i].segment<2>(2);
  }
  return e;
}

}  // namespace ferro::estimation
