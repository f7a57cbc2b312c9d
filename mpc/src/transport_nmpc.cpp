#include "ferro/mpc/transport_nmpc.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <utility>

#include <Eigen/SVD>

#include "ferro/model/deformation.hpp"
#include "realtime_shooting.hpp"

namespace ferro::mpc {
namespace {

/// The shared approach settings with the NMPC's own staging gap.
TransportApproachSettings nmpcApproach(const TransportSettings& transport) {
  TransportApproachSettings approach = transport.approach;
  approach.staging_gap_m = transport.nmpc.staging_gap_m;
  return approach;
}

constexpr double kTimeEpsilon = 1e-9;
/// A cycle longer than this (a stall) moves the references as if it were this long [s].
constexpr double kMaxStepS = 0.1;

double elapsedMs(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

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

TransportNmpc::TransportNmpc(const Rig& rig, const FieldMap& controller_map, std::shared_ptr<const Path> path,
                             const NmpcSettings& nmpc, const TransportSettings& transport)
    : rig_(rig),
      nmpc_(nmpc),
      settings_(transport),
      // It arrives turned across the path (the cost's axis preference holds while approaching
      // too), so it reaches towards the ball by its half-width.
      task_(rig, std::move(path), nmpcApproach(transport),
            Footprint::fromSigma(Vec2::Zero(), Vec2::UnitX(), transport.approach.push_sigma,
                                 rig.droplet.footprint_radius_m)
                .b),
      actuation_(controller_map, rig.droplet.forceCoefficient()),
      problem_(rig, controller_map, nmpc.steps_s, transport.nmpc, transport.approach.push_sigma),
      predictor_(rig, controller_map),
      solver_(std::make_unique<RealTimeShooting>(problem_, nmpc, transport.nmpc.work_cost)) {
  if (std::abs(nmpc.steps_s.front() - rig.cycle_s) > kTimeEpsilon) {
    throw std::invalid_argument("Nmpc: the first interval must be the control cycle (" + std::to_string(rig.cycle_s) +
                                " s); it is the command that gets applied");
  }
  if (!(transport.nmpc.time_budget_s > 0.0)) throw std::invalid_argument("TransportNmpc: time_budget_s must be > 0");
  if (!(transport.nmpc.reference_window_m >= 0.0)) {
    throw std::invalid_argument("TransportNmpc: reference_window must be >= 0");
  }
  const int n = problem_.intervals();
  node_offsets_s_.assign(static_cast<size_t>(n + 1), 0.0);
  for (int k = 0; k < n; ++k) {
    node_offsets_s_[static_cast<size_t>(k + 1)] = node_offsets_s_[static_cast<size_t>(k)] + problem_.stepLength(k);
  }
  push_field_t_ = DeformationLaw(rig.deformation).fieldForSigma(transport.approach.push_sigma);
  command_.predicted.assign(static_cast<size_t>(n + 1), Vec2::Zero());
  predicted_ball_.assign(static_cast<size_t>(n + 1), Vec2::Zero());
}

TransportNmpc::~TransportNmpc() = default;

int TransportNmpc::fallbacks() const { return solver_->fallbacks(); }

void TransportNmpc::failNextSolve() { solver_->failNextSolve(); }

void TransportNmpc::reset() {
  solver_->reset();
  task_.reset();
  predictor_.reset();
  mode_ = Mode::kApproach;
  started_ = false;
  approaches_ = 0;
  last_sent_.setZero();
  command_.currents.setZero();
  command_.status = SolveStatus::kOk;
  command_.fallback = false;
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
  if (mode_ != before) solver_->costChanged();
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
  const double contact = Footprint::fromSigma(Vec2::Zero(), Vec2::UnitX(), settings_.approach.push_sigma,
                                              rig_.droplet.footprint_radius_m)
                             .b +
                         task_.ballRadius();
  for (int k = 1; k <= n; ++k) {
    TransportNodeReference& r = problem_.reference(k);
    if (mode_ == Mode::kPush) {
      const double s = reference_s_m_ + speed * node_offsets_s_[static_cast<size_t>(k)];
      const PathFrame f = pathFrameAt(task_.path(), s);
      r.path_tangent = f.tangent;
      r.ball_mm = f.point * kMmPerM;
      r.ball_weight = w.ball_along_track_per_mm2 * f.tangent * f.tangent.transpose() +
                      w.ball_cross_track_per_mm2 * f.normal * f.normal.transpose();
      r.droplet_mm = (f.point - contact * f.tangent) * kMmPerM;
      r.droplet_weight = w.push_guide_per_mm2;
      r.droplet_velocity_mm_s = s < length ? Vec2(speed * kMmPerM * f.tangent) : Vec2::Zero();
    } else {
      r.path_tangent = task_.frame().tangent;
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

void TransportNmpc::coldGuess(const Vec2& droplet) {
  // Never from I = 0 (a stationary point of the quadratic force): the paper's pseudo-inverse
  // (11) for the field of push_sigma across the path and the drag of the reference's velocity.
  double* z = solver_->startPoint();
  const double limit = nmpc_.cold_guess_current_fraction * rig_.coils.max_current_a;
  actuation_.map().evaluate(droplet, 1, jet_);
  const Vec2 field = push_field_t_ * task_.frame().normal;
  const GMatrix g = actuation_.gMatrix(jet_, field);
  const Eigen::JacobiSVD<GMatrix> svd(g, Eigen::ComputeFullU | Eigen::ComputeFullV);
  for (int k = 0; k < problem_.intervals(); ++k) {
    Eigen::Matrix<double, 4, 1> demand;
    demand << rig_.droplet.drag_n_s_per_m * problem_.reference(k + 1).droplet_velocity_mm_s / kMmPerM, field;
    Currents u = svd.solve(demand);
    const double peak = u.cwiseAbs().maxCoeff();
    if (!(peak > 0.0) || !u.allFinite()) u = Currents::Constant(0.5 * limit);
    if (peak > limit) u *= limit / peak;
    Eigen::Map<Currents>(z + TransportProblem::controlIndex(k)) = u;
  }
  solver_->rolloutStart();
}

void TransportNmpc::safeStop() {
  command_.currents.setZero();
  command_.status = SolveStatus::kSafeStop;
}

const Command& TransportNmpc::step(const Estimate& estimate, double t_s) {
  const auto start = std::chrono::steady_clock::now();
  const double budget_s =
      zero_budget_next_ ? 0.0 : (solver_->hasPlan() ? settings_.nmpc.time_budget_s : nmpc_.cold_time_budget_s);
  zero_budget_next_ = false;
  command_.fallback = false;
  command_.iterations = 0;
  command_.trial_points = 0;
  command_.regularized = 0;
  command_.virtual_ms = 0.0;
  const double dt = started_ ? std::clamp(t_s - last_t_s_, 0.0, kMaxStepS) : rig_.cycle_s;
  last_t_s_ = t_s;

  const bool sane = !estimate.lost && std::isfinite(t_s) && estimate.droplet_position.allFinite() &&
                    estimate.droplet_velocity.allFinite() && estimate.disturbance_force.allFinite() &&
                    estimate.ball_velocity.allFinite() && actuation_.map().contains(estimate.droplet_position) &&
                    task_.observe(estimate, t_s);
  if (!sane) {
    safeStop();
  } else {
    if (!started_) {
      started_ = true;
      enter(Mode::kApproach);
      reference_s_m_ = task_.progress();
    }
    supervise(dt);
    const DropletState x0 = predictor_.predict(estimate, t_s);
    const Vec2 ball0 = estimate.ball_position + (t_s - estimate.t_s) * estimate.ball_velocity;
    problem_.setInitialState(x0.position, x0.velocity, ball0);
    // The estimator's model has no ball, so its disturbance also holds the ball's reaction on
    // average, which the prediction model has as well. Taking the disturbance as it is counts
    // that mean twice (a bias the feedback removes); adding the modelled reaction back instead,
    // a function of the noisy droplet-ball offset, brought the contact's noise into the model:
    // docs/transport.md.
    problem_.setDisturbance(estimate.disturbance_force);
    problem_.setPreviousCurrents(last_sent_);
    fillCost();
    const RealTimeShooting::Start from = solver_->prepare(t_s);
    if (from == RealTimeShooting::Start::kCold) coldGuess(x0.position);
    solver_->solve(t_s, from, start, budget_s, command_);
    // The plan's positions for overlays (x_0 first); after a fallback the old plan's.
    const std::vector<double>& plan = solver_->plan();
    command_.predicted[0] = x0.position;
    predicted_ball_[0] = ball0;
    for (int k = 1; k <= problem_.intervals(); ++k) {
      const auto i = static_cast<size_t>(TransportProblem::stateIndex(k));
      command_.predicted[static_cast<size_t>(k)] = Vec2(plan[i], plan[i + 1]) / kMmPerM;
      predicted_ball_[static_cast<size_t>(k)] = Vec2(plan[i + 4], plan[i + 5]) / kMmPerM;
    }
  }
  last_sent_ = command_.currents;
  predictor_.recordCommand(t_s, command_.currents);
  command_.solve_ms = elapsedMs(start);
  return command_;
}

}  // namespace ferro::mpc
