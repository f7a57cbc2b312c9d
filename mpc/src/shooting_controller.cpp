#include "ferro/mpc/shooting_controller.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

#include "realtime_shooting.hpp"

namespace ferro::mpc {
namespace {

/// Time comparisons on the cycle grid allow for rounding of sums of steps.
constexpr double kTimeEpsilon = 1e-9;

}  // namespace

ShootingController::ShootingController(const Rig& rig, const FieldMap& map, const ProblemFactory& make_problem,
                                       const NmpcSettings& settings, double time_budget_s, const WorkCost& cost,
                                       const std::string& owner)
    : rig_(rig),
      settings_(settings),
      time_budget_s_(time_budget_s),
      map_(map),
      problem_(make_problem(map_)),
      predictor_(rig, map_),
      solver_(std::make_unique<RealTimeShooting>(*problem_, settings, cost)) {
  if (std::abs(problem_->stepLength(0) - rig.cycle_s) > kTimeEpsilon) {
    throw std::invalid_argument(
        fmt::format("{}: the first interval must be the control cycle ({:g} s); it is the command that gets applied",
                    owner, rig.cycle_s));
  }
  if (!(time_budget_s > 0.0)) throw std::invalid_argument(owner + ": time_budget_s must be > 0");
  if (!(settings.brake_speed_m_s > 0.0) || !(settings.brake_speed_factor >= 0.0)) {
    throw std::invalid_argument(owner + ": brake_speed_m_s must be > 0 and brake_speed_factor >= 0");
  }
  command_.predicted.assign(static_cast<size_t>(problem_->intervals() + 1), Vec2::Zero());
}

ShootingController::~ShootingController() = default;

int ShootingController::fallbacks() const { return solver_->fallbacks(); }

void ShootingController::failNextSolve() { solver_->failNextSolve(); }

void ShootingController::timeOutNextSolveAtIteration(int iteration) { solver_->timeOutNextSolveAtIteration(iteration); }

void ShootingController::costChanged() { solver_->costChanged(); }

void ShootingController::forgetPlan() {
  planned_before_ = planned_before_ || solver_->hasPlan();
  solver_->reset();
}

void ShootingController::takeOutCoil(int coil) { map_.disableCoil(coil); }

void ShootingController::reset() {
  solver_->reset();
  planned_before_ = false;
  predictor_.reset();
  last_sent_.setZero();
  command_.currents.setZero();
  command_.status = control::SolveStatus::kOk;
  command_.fallback = false;
}

void ShootingController::beginStep(double) {}

bool ShootingController::acceptsEstimate(const Estimate&, double) { return true; }

void ShootingController::planned(const std::vector<double>&) {}

void ShootingController::safeStop() {
  command_.currents.setZero();
  command_.status = control::SolveStatus::kSafeStop;
}

void ShootingController::brake(const DropletState& x0) {
  forgetPlan();
  command_.currents.setZero();
  command_.status = control::SolveStatus::kBraking;
  std::fill(command_.predicted.begin(), command_.predicted.end(), x0.position);
}

void ShootingController::solveFrom(const Estimate& estimate, double t_s, const DropletState& x0,
                                   std::chrono::steady_clock::time_point start, double budget_s) {
  problem_->setDisturbance(estimate.disturbance_force);
  problem_->setDropletGains(estimate.mobility_gain, estimate.drag_gain);
  map_.setCoilGains(estimate.coil_gains);
  problem_->setPreviousCurrents(last_sent_);
  setCycle(estimate, t_s, x0);
  const RealTimeShooting::Start from = solver_->prepare(t_s);
  if (from == RealTimeShooting::Start::kCold) {
    coldGuess(x0, solver_->startPoint());
    solver_->rolloutStart();
  }
  solver_->solve(t_s, from, start, budget_s, command_);
  // The plan's positions for overlays (x_0 first); after a fallback the old plan's.
  const std::vector<double>& plan = solver_->plan();
  command_.predicted[0] = x0.position;
  for (int k = 1; k <= problem_->intervals(); ++k) {
    const auto i = static_cast<size_t>(problem_->stateOffset(k));
    command_.predicted[static_cast<size_t>(k)] = Vec2(plan[i], plan[i + 1]) / kMmPerM;
  }
  planned(plan);
}

const control::Command& ShootingController::step(const Estimate& estimate, double t_s) {
  const auto start = std::chrono::steady_clock::now();
  // Once there has been a plan, every solve gets the cycle's budget, also a cold one after the
  // plan has run out.
  const double budget_s =
      zero_budget_next_ ? 0.0 : (solver_->hasPlan() || planned_before_ ? time_budget_s_ : settings_.cold_time_budget_s);
  zero_budget_next_ = false;
  command_.fallback = false;
  command_.iterations = 0;
  command_.trial_points = 0;
  command_.regularized = 0;
  command_.virtual_ms = 0.0;
  beginStep(t_s);

  const bool sane = !estimate.lost && std::isfinite(t_s) && estimate.droplet_position.allFinite() &&
                    estimate.droplet_velocity.allFinite() && estimate.disturbance_force.allFinite() &&
                    estimate.mobility_gain > 0.0 && estimate.drag_gain > 0.0 && std::isfinite(estimate.mobility_gain) &&
                    std::isfinite(estimate.drag_gain) && (estimate.coil_gains.array() > 0.0).all() &&
                    estimate.coil_gains.allFinite() &&
                    problem_->actuation().map().contains(estimate.droplet_position) && acceptsEstimate(estimate, t_s);
  if (!sane) {
    safeStop();
  } else {
    const DropletState x0 = predictor_.predict(estimate, t_s);
    if (x0.velocity.norm() > settings_.brake_speed_m_s + settings_.brake_speed_factor * askedSpeed(t_s)) {
      brake(x0);
    } else {
      solveFrom(estimate, t_s, x0, start, budget_s);
    }
  }
  last_sent_ = command_.currents;
  predictor_.recordCommand(t_s, command_.currents);
  command_.solve_ms = control::elapsedMs(start);
  return command_;
}

}  // namespace ferro::mpc
