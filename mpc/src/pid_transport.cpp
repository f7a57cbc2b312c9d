#include "ferro/mpc/pid_transport.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "ferro/model/deformation.hpp"

namespace ferro::mpc {
namespace {

/// A cycle longer than this (a stall) moves the references as if it were this long [s].
constexpr double kMaxStepS = 0.1;
/// Bisection steps for the hold point: 1e-2 m / 2^40, far below a micrometre.
constexpr int kHoldBisections = 40;
/// The hold point is looked for this far beyond the droplet's own reach [m].
constexpr double kHoldSearchMarginM = 5e-3;

double angleOf(const Vec2& v) { return std::atan2(v.y(), v.x()); }

void requireSetting(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("transport settings (pid): ") + what);
}

}  // namespace

control::TaskPhase phaseOf(PidTransport::State state) {
  switch (state) {
    case PidTransport::State::kApproach:
      return control::TaskPhase::kApproach;
    case PidTransport::State::kAdjust:
      return control::TaskPhase::kAdjust;
    case PidTransport::State::kPush:
      return control::TaskPhase::kPush;
    case PidTransport::State::kDone:
      return control::TaskPhase::kDone;
  }
  return control::TaskPhase::kNone;
}

const char* toString(PidTransport::State state) {
  switch (state) {
    case PidTransport::State::kApproach:
      return "approach";
    case PidTransport::State::kAdjust:
      return "adjust";
    case PidTransport::State::kPush:
      return "push";
    case PidTransport::State::kDone:
      return "done";
  }
  return "unknown";
}

PushDecision decidePush(double offset_m, double a_m, double b_m, const PidTransportSettings& s) {
  PushDecision decision;
  const double d = std::abs(offset_m);
  const double side = offset_m >= 0.0 ? 1.0 : -1.0;
  if (d <= s.dead_band_m) return decision;
  const double target = s.offset_gain * d;
  double theta1 = 0.0, theta2 = 0.0;
  if (target <= s.convergence_fraction * maxCriticalOffset(a_m, b_m) &&
      criticalAngles(target, a_m, b_m, theta1, theta2)) {
    decision.theta_rad = side * theta1;
    return decision;
  }
  // Too far off to turn it back: shift beyond the ball so that it lies on the path's side of
  // the droplet's centre line, where even a round droplet pushes it back (Fig. 4(d)), and turn
  // as for a small offset, to the angle that corrects most, which slants the front further
  // towards the path (Fig. 4(e)).
  decision.shift_m = offset_m + side * s.shift_margin_m;
  decision.theta_rad = side * maxCriticalAngle(a_m, b_m);
  return decision;
}

Vec2 pushAxis(double theta_rad, const Vec2& tangent) {
  const Vec2 normal(-tangent.y(), tangent.x());
  return std::cos(theta_rad) * normal + std::sin(theta_rad) * tangent;
}

PidTransport::PidTransport(const Rig& rig, const FieldMap& controller_map, const Scene& scene,
                           std::shared_ptr<const control::Path> path, const PidSettings& pid,
                           const TransportSettings& settings)
    : rig_(rig),
      scene_(requirePushableScene(scene, "PidTransport")),
      settings_(settings),
      task_(rig, path, settings.approach,
            // It comes oriented to push: across its long axis.
            Footprint::fromSigma(Vec2::Zero(), Vec2::UnitX(), settings.approach.push_sigma,
                                 rig.droplet.footprint_radius_m)
                .b,
            0, pushedObjectRadius(scene_, 0, "PidTransport")),
      pid_(rig, controller_map, control::Reference(std::move(path), control::DeformationSpec{}), pid) {
  const PidTransportSettings& s = settings.pid;
  requireSetting(s.step_m > 0.0, "step must be > 0");
  requireSetting(s.hold_gap_m > 0.0, "hold_gap must be > 0");
  requireSetting(s.position_tolerance_m > 0.0, "position_tolerance must be > 0");
  requireSetting(s.align_tolerance_rad > 0.0, "align_tolerance must be > 0");
  requireSetting(s.adjust_timeout_s > 0.0, "adjust_timeout must be > 0");
  requireSetting(s.dead_band_m >= 0.0, "dead_band must be >= 0");
  requireSetting(s.offset_gain >= 1.0, "offset_gain must be >= 1 (theta must lie in the convergent range)");
  requireSetting(s.convergence_fraction > 0.0 && s.convergence_fraction < 1.0,
                 "convergence_fraction must lie in (0, 1)");
  requireSetting(s.shift_margin_m > 0.0, "shift_margin must be > 0");
  requireSetting(s.push_speed_factor >= 1.0, "push_speed_factor must be >= 1");
}

void PidTransport::reset() {
  pid_.reset();
  task_.reset();
  state_ = State::kApproach;
  started_ = false;
  approaches_ = 0;
  decision_ = PushDecision{};
  command_ = control::Command{};
}

void PidTransport::startPush(std::shared_ptr<const control::Path> path, int object, double done_tolerance_m) {
  task_.retarget(std::move(path), object, pushedObjectRadius(scene_, object, "PidTransport"), done_tolerance_m);
  state_ = State::kApproach;
  started_ = false;
  approaches_ = 0;
  decision_ = PushDecision{};
  command_.phase = phaseOf(state_);
}

void PidTransport::enter(State state, double t_s) {
  // From the approach into B the push begins: the ball was away from the droplet until now.
  if (state_ == State::kApproach && state == State::kAdjust) task_.startPush();
  state_ = state;
  entered_s_ = t_s;
  switch (state) {
    case State::kApproach:
      ++approaches_;
      task_.startApproach();
      break;
    case State::kAdjust:
      decision_ = decidePush(task_.offset(), task_.pushSemiMajor(), task_.pushSemiMinor(), settings_.pid);
      axis_ = pushAxis(decision_.theta_rad, task_.frame().tangent);
      break;
    case State::kPush: {
      push_start_ = carrot_;
      push_direction_ = task_.frame().tangent;
      const double left = std::max(task_.path().length() - task_.progress(), 0.0);
      push_length_m_ = std::max(task_.gap(), 0.0) + std::min(settings_.pid.step_m, left);
      break;
    }
    case State::kDone:
      break;
  }
}

Vec2 PidTransport::holdPoint(double gap_m) const {
  const PathFrame& f = task_.frame();
  const Vec2 lateral = (decision_.shift_m - task_.offset()) * f.normal;
  const Footprint shape =
      Footprint::fromSigma(Vec2::Zero(), axis_, settings_.approach.push_sigma, rig_.droplet.footprint_radius_m);
  const auto gapAt = [&](double back) {
    Footprint at = shape;
    at.center = task_.ball() + lateral - back * f.tangent;
    return contactForce(at, task_.ball(), task_.ballRadius(), task_.contact()).gap_m;
  };
  // The gap grows as the droplet backs away along -t.
  double near = 0.0, far = shape.a + task_.ballRadius() + gap_m + kHoldSearchMarginM;
  for (int i = 0; i < kHoldBisections; ++i) {
    const double mid = 0.5 * (near + far);
    (gapAt(mid) < gap_m ? near : far) = mid;
  }
  return task_.ball() + lateral - far * f.tangent;
}

const control::Command& PidTransport::step(const Estimate& estimate, double t_s) {
  const auto start = std::chrono::steady_clock::now();
  const double dt = started_ ? std::clamp(t_s - last_t_s_, 0.0, kMaxStepS) : rig_.cycle_s;
  last_t_s_ = t_s;
  if (estimate.lost || !std::isfinite(t_s) || !task_.observe(estimate, t_s)) {
    command_.currents.setZero();
    command_.status = control::SolveStatus::kSafeStop;
    command_.phase = phaseOf(state_);
    command_.solve_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return command_;
  }
  if (!started_) {
    started_ = true;
    enter(State::kApproach, t_s);
  }
  const PidTransportSettings& s = settings_.pid;
  const double approach_step = settings_.approach.approach_speed_m_s * dt;
  if (state_ != State::kDone && task_.done()) enter(State::kDone, t_s);
  if ((state_ == State::kAdjust || state_ == State::kPush) && task_.detached()) enter(State::kApproach, t_s);
  switch (state_) {
    case State::kApproach:
      carrot_ = task_.approachCarrot(dt);
      axis_ = pushAxis(0.0, task_.frame().tangent);
      if (task_.arrived()) enter(State::kAdjust, t_s);
      break;
    case State::kAdjust: {
      const Vec2 hold = holdPoint(s.hold_gap_m);
      carrot_ = stepTowards(carrot_, hold, approach_step);
      const bool aligned =
          std::abs(axialAngleDifference(angleOf(estimate.droplet_axis), angleOf(axis_))) <= s.align_tolerance_rad;
      const bool there = (estimate.droplet_position - hold).norm() <= s.position_tolerance_m;
      if ((aligned && there) || t_s - entered_s_ >= s.adjust_timeout_s) enter(State::kPush, t_s);
      break;
    }
    case State::kPush: {
      const double travelled = s.push_speed_factor * task_.speed() * (t_s - entered_s_);
      carrot_ = push_start_ + std::min(travelled, push_length_m_) * push_direction_;
      if (travelled >= push_length_m_) enter(State::kAdjust, t_s);
      break;
    }
    case State::kDone:
      // Back off to wait behind the ball: it stays where it was brought.
      carrot_ = stepTowards(carrot_, task_.stagingPoint(), approach_step);
      break;
  }
  control::ReferenceSample reference;
  reference.path.position = carrot_;
  reference.path.tangent = task_.frame().tangent;
  reference.has_deformation = true;
  reference.sigma = settings_.approach.push_sigma;
  reference.axis = axis_;
  command_ = pid_.step(estimate, t_s, reference);
  command_.phase = phaseOf(state_);
  command_.solve_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return command_;
}

}  // namespace ferro::mpc
