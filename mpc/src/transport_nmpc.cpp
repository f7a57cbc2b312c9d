#include "ferro/mpc/transport_nmpc.hpp"

#include <algorithm>
#include <memory>
#include <stdexcept>
#include <utility>

#include "ferro/model/contact.hpp"
#include "ferro/model/deformation.hpp"
#include "pseudo_inverse.hpp"

namespace ferro::mpc {
namespace {

/// The shared approach settings with the NMPC's own staging gap and push direction.
TransportApproachSettings nmpcApproach(const TransportSettings& transport) {
  TransportApproachSettings approach = transport.approach;
  approach.staging_gap_m = transport.nmpc.staging_gap_m;
  approach.return_lookahead_m = transport.nmpc.return_lookahead_m;
  approach.return_dead_band_m = transport.nmpc.return_dead_band_m;
  return approach;
}

/// A cycle longer than this (a stall) moves the references as if it were this long [s].
constexpr double kMaxStepS = 0.1;

}  // namespace

control::TaskPhase phaseOf(TransportNmpc::Mode mode) {
  switch (mode) {
    case TransportNmpc::Mode::kApproach:
      return control::TaskPhase::kApproach;
    case TransportNmpc::Mode::kPush:
      return control::TaskPhase::kPush;
    case TransportNmpc::Mode::kDone:
      return control::TaskPhase::kDone;
  }
  return control::TaskPhase::kNone;
}

const char* toString(TransportNmpc::Mode mode) {
  switch (mode) {
    case TransportNmpc::Mode::kApproach:
      return "approach";
    case TransportNmpc::Mode::kPush:
      return "push";
    case TransportNmpc::Mode::kDone:
      return "done";
  }
  return "unknown";
}

TransportNmpc::TransportNmpc(const Rig& rig, const FieldMap& controller_map, const Scene& scene,
                             std::shared_ptr<const control::Path> path, const NmpcSettings& nmpc,
                             const TransportSettings& transport)
    : ShootingController(
          rig, controller_map,
          [&](const FieldMap& map) {
            return std::make_unique<TransportProblem>(rig, map, nmpc.steps_s, transport.nmpc,
                                                      transport.approach.push_sigma, scene.obstacles);
          },
          nmpc, transport.nmpc.time_budget_s, transport.nmpc.work_cost, "TransportNmpc"),
      scene_(requirePushableScene(scene, "TransportNmpc")),
      settings_(transport),
      // It arrives turned across the path (the cost's axis preference holds while approaching
      // too), so it reaches towards the ball by its half-width.
      task_(rig, std::move(path), nmpcApproach(transport),
            Footprint::fromSigma(Vec2::Zero(), Vec2::UnitX(), transport.approach.push_sigma,
                                 rig.droplet.footprint_radius_m)
                .b,
            0, pushedObjectRadius(scene_, 0, "TransportNmpc")),
      problem_(static_cast<TransportProblem&>(shootingProblem())),
      predicted_ball_(command().predicted_ball) {
  if (!(transport.nmpc.reference_window_m >= 0.0)) {
    throw std::invalid_argument("TransportNmpc: reference_window must be >= 0");
  }
  setPushed();
  push_field_t_ = DeformationLaw(rig.deformation).fieldForSigma(transport.approach.push_sigma);
  predicted_ball_.assign(static_cast<size_t>(problem_.intervals() + 1), Vec2::Zero());
  command().phase = phaseOf(mode_);
}

void TransportNmpc::reset() {
  ShootingController::reset();
  task_.reset();
  mode_ = Mode::kApproach;
  command().phase = phaseOf(mode_);
  started_ = false;
  approaches_ = 0;
}

void TransportNmpc::startPush(std::shared_ptr<const control::Path> path, int object, double done_tolerance_m) {
  task_.retarget(std::move(path), object, pushedObjectRadius(scene_, object, "TransportNmpc"), done_tolerance_m);
  setPushed();
  // The old plan pushed another object, or this one along another path: a cold start, on the
  // cycle's budget (the droplet is under control, and the loop does not wait).
  forgetPlan();
  mode_ = Mode::kApproach;
  command().phase = phaseOf(mode_);
  started_ = false;
  approaches_ = 0;
}

double TransportNmpc::askedSpeed(double) const {
  return std::max(task_.speed(), settings_.approach.approach_speed_m_s);
}

void TransportNmpc::setPushed() {
  problem_.setPushedObject(task_.ballRadius(), scene_.objects[static_cast<size_t>(task_.object())].drag_n_s_per_m);
}

void TransportNmpc::fillClearance(const Estimate& estimate) {
  problem_.clearOtherObjects();
  const int count = std::min(estimate.object_count, static_cast<int>(scene_.objects.size()));
  for (int i = 0; i < count; ++i) {
    const ObjectEstimate& o = estimate.objects[static_cast<size_t>(i)];
    // A lost object is kept clear of where it was last seen: it is likeliest still there.
    if (i == task_.object() || !o.tracked || !o.position.allFinite()) continue;
    problem_.addOtherObject(o.position, 0.5 * scene_.objects[static_cast<size_t>(i)].diameter_m);
  }
}

void TransportNmpc::enter(Mode mode) {
  mode_ = mode;
  if (mode == Mode::kApproach) {
    ++approaches_;
    task_.startApproach();
    carrot_ = task_.droplet();
  }
}

void TransportNmpc::supervise(double dt_s) {
  const Mode before = mode_;
  switchMode(dt_s);
  if (mode_ != before) costChanged();
  // The ball's reference: the path's pace while pushing, held near the ball.
  if (mode_ == Mode::kPush) reference_s_m_ += task_.speed() * dt_s;
  const double window = settings_.nmpc.reference_window_m;
  reference_s_m_ = std::clamp(reference_s_m_, task_.progress() - window, task_.progress() + window);
}

void TransportNmpc::switchMode(double dt_s) {
  if (mode_ != Mode::kDone && task_.done()) {
    mode_ = Mode::kDone;
    carrot_ = task_.droplet();
  }
  switch (mode_) {
    case Mode::kApproach:
      carrot_ = task_.approachCarrot(dt_s);
      if (task_.arrived()) {
        mode_ = Mode::kPush;
        task_.startPush();
      }
      break;
    case Mode::kPush:
      if (task_.detached()) {
        enter(Mode::kApproach);
        carrot_ = task_.approachCarrot(dt_s);
      }
      break;
    case Mode::kDone:
      carrot_ = stepTowards(carrot_, task_.stagingPoint(), settings_.approach.approach_speed_m_s * dt_s);
      break;
  }
}

void TransportNmpc::fillCost() {
  const TransportNmpcWeights& w = settings_.nmpc.weights;
  const int n = problem_.intervals();
  const double speed = task_.speed();
  const double length = task_.path().length();
  // Centre-to-centre distance of a push with the long axis across the path.
  const double contact =
      Footprint::fromSigma(Vec2::Zero(), Vec2::UnitX(), settings_.approach.push_sigma, rig().droplet.footprint_radius_m)
          .b +
      task_.ballRadius();
  for (int k = 1; k <= n; ++k) {
    TransportNodeReference& r = problem_.reference(k);
    if (mode_ == Mode::kPush) {
      const double s = reference_s_m_ + speed * problem_.grid().nodeOffset(k);
      const PathFrame f = pathFrameAt(task_.path(), s);
      r.push_direction = task_.pushDirectionAt(f);
      r.ball_mm = f.point * kMmPerM;
      r.ball_weight = w.ball_along_track_per_mm2 * f.tangent * f.tangent.transpose() +
                      w.ball_cross_track_per_mm2 * f.normal * f.normal.transpose();
      r.droplet_mm = (f.point - contact * f.tangent) * kMmPerM;
      r.droplet_weight = w.push_guide_per_mm2;
      r.droplet_velocity_mm_s = s < length ? Vec2(speed * kMmPerM * f.tangent) : Vec2::Zero();
    } else {
      r.push_direction = task_.pushDirection();
      r.ball_mm = task_.ball() * kMmPerM;
      r.ball_weight = w.ball_hold_per_mm2 * Mat2::Identity();
      r.droplet_mm = carrot_ * kMmPerM;
      r.droplet_weight = w.approach_per_mm2;
      r.droplet_velocity_mm_s.setZero();
    }
    r.velocity_weight = w.droplet_velocity_per_mm2_s2;
  }
  problem_.setTerminalBallWeight(mode_ == Mode::kPush ? Mat2(w.terminal_ball_per_mm2 * Mat2::Identity())
                                                      : Mat2(Mat2::Zero()));
  problem_.setGapWeight(mode_ == Mode::kPush ? w.contact_gap_per_mm2 : 0.0);
}

void TransportNmpc::beginStep(double t_s) {
  dt_s_ = started_ ? std::clamp(t_s - last_t_s_, 0.0, kMaxStepS) : rig().cycle_s;
  last_t_s_ = t_s;
}

bool TransportNmpc::acceptsEstimate(const Estimate& estimate, double t_s) {
  return estimate.objects[static_cast<size_t>(task_.object())].velocity.allFinite() && task_.observe(estimate, t_s);
}

void TransportNmpc::setCycle(const Estimate& estimate, double t_s, const DropletState& x0) {
  if (!started_) {
    started_ = true;
    enter(Mode::kApproach);
    reference_s_m_ = task_.progress();
  }
  supervise(dt_s_);
  command().phase = phaseOf(mode_);
  const ObjectEstimate& ball = estimate.objects[static_cast<size_t>(task_.object())];
  ball0_ = ball.position + (t_s - estimate.t_s) * ball.velocity;
  problem_.setInitialState(x0.position, x0.velocity, ball0_);
  fillClearance(estimate);
  // The disturbance is the estimator's as it is. Its model has no ball, so it also holds the
  // ball's reaction on average, which the prediction model has as well: that mean counts twice
  // (a bias the feedback removes). Adding the modelled reaction back instead, a function of the
  // noisy droplet-ball offset, brought the contact's noise into the model: docs/transport.md.
  fillCost();
}

void TransportNmpc::coldGuess(const DropletState& x0, double* z) {
  // The paper's pseudo-inverse (11) for the field of push_sigma across the push and the drag of
  // the reference's velocity.
  problem_.actuation().map().evaluate(x0.position, 1, jet_);
  const Vec2& along = task_.pushDirection();
  const Vec2 field = push_field_t_ * Vec2(-along.y(), along.x());
  const PseudoInverse g(problem_.actuation().gMatrix(jet_, field));
  for (int k = 0; k < problem_.intervals(); ++k) {
    const Vec2 drag = problem_.grid().dragNsPerM() * problem_.reference(k + 1).droplet_velocity_mm_s / kMmPerM;
    Eigen::Map<Currents>(z + TransportProblem::controlIndex(k)) = coldStartCurrents(g, drag, field, coldGuessLimit());
  }
}

void TransportNmpc::planned(const std::vector<double>& plan) {
  predicted_ball_[0] = ball0_;
  for (int k = 1; k <= problem_.intervals(); ++k) {
    const auto i = static_cast<size_t>(TransportProblem::stateIndex(k));
    predicted_ball_[static_cast<size_t>(k)] = Vec2(plan[i + 4], plan[i + 5]) / kMmPerM;
  }
}

}  // namespace ferro::mpc
