#include "ferro/mpc/nmpc.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/SVD>

#include "realtime_shooting.hpp"

namespace ferro::mpc {
namespace {

/// Time comparisons on the cycle grid allow for rounding of sums of steps.
constexpr double kTimeEpsilon = 1e-9;

double elapsedMs(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

Nmpc::Nmpc(const Rig& rig, const FieldMap& controller_map, Reference reference, const NmpcSettings& settings)
    : rig_(rig),
      settings_(settings),
      reference_(std::move(reference)),
      deformation_(rig.deformation),
      actuation_(controller_map, rig.droplet.forceCoefficient()),
      problem_(rig, controller_map, settings),
      predictor_(rig, controller_map),
      solver_(std::make_unique<RealTimeShooting>(problem_, settings, settings.work_cost)) {
  if (std::abs(settings.steps_s.front() - rig.cycle_s) > kTimeEpsilon) {
    throw std::invalid_argument("Nmpc: the first interval must be the control cycle (" + std::to_string(rig.cycle_s) +
                                " s); it is the command that gets applied");
  }
  if (!(settings.time_budget_s > 0.0)) throw std::invalid_argument("Nmpc: time_budget_s must be > 0");
  const int n = problem_.intervals();
  node_offsets_s_.assign(static_cast<size_t>(n + 1), 0.0);
  for (int k = 0; k < n; ++k) node_offsets_s_[static_cast<size_t>(k + 1)] = node_offsets_s_[static_cast<size_t>(k)] + problem_.stepLength(k);
  command_.predicted.assign(static_cast<size_t>(n + 1), Vec2::Zero());
}

Nmpc::~Nmpc() = default;

void Nmpc::failNextSolve() { solver_->failNextSolve(); }

void Nmpc::timeOutNextSolveAtIteration(int iteration) { solver_->timeOutNextSolveAtIteration(iteration); }

int Nmpc::fallbacks() const { return solver_->fallbacks(); }

void Nmpc::reset() {
  solver_->reset();
  predictor_.reset();
  last_sent_.setZero();
  command_.currents.setZero();
  command_.status = SolveStatus::kOk;
  command_.fallback = false;
}

void Nmpc::fillReferences(double t_s) {
  for (int k = 0; k <= problem_.intervals(); ++k) {
    const ReferenceSample r = reference_.sample(t_s + node_offsets_s_[static_cast<size_t>(k)]);
    NodeReference& node = problem_.reference(k);
    node.position_mm = r.path.position * kMmPerM;
    node.velocity_mm_s = r.path.velocity * kMmPerM;
    node.has_deformation = r.has_deformation;
    node.axis = r.axis;
    node.field_mt = r.has_deformation ? deformation_.fieldForSigma(r.sigma) * kMtPerT : 0.0;
  }
}

void Nmpc::coldGuess(const DropletState& x0) {
  // Never start from I = 0: the force is quadratic in I, so zero currents are a stationary
  // point. The paper's pseudo-inverse (11) for the reference's feed-forward force gives a start
  // with the right field and force directions.
  double* z = solver_->startPoint();
  const double limit = settings_.cold_guess_current_fraction * rig_.coils.max_current_a;
  Vec2 previous_field = Vec2::UnitX();
  for (int k = 0; k < problem_.intervals(); ++k) {
    const NodeReference& node = problem_.reference(k);
    const Vec2 position = k == 0 ? x0.position : Vec2(node.position_mm / kMmPerM);
    const Vec2 feedforward = rig_.droplet.drag_n_s_per_m * node.velocity_mm_s / kMmPerM;
    Vec2 field;
    if (node.has_deformation) {
      field = node.field_mt / kMtPerT * node.axis;
    } else {
      const Vec2 along = feedforward.squaredNorm() > 0.0 ? Vec2(feedforward.normalized()) : previous_field.normalized();
      field = settings_.cold_guess_field_t * along;
    }
    if (field.dot(previous_field) < 0.0) field = -field;
    previous_field = field;
    actuation_.map().evaluate(position, 1, jet_);
    const GMatrix g = actuation_.gMatrix(jet_, field);
    Eigen::Matrix<double, 4, 1> demand;
    demand << feedforward, field;
    Currents u = Eigen::JacobiSVD<GMatrix>(g, Eigen::ComputeFullU | Eigen::ComputeFullV).solve(demand);
    const double peak = u.cwiseAbs().maxCoeff();
    if (!(peak > 0.0) || !u.allFinite()) u = Currents::Constant(0.5 * limit);
    if (peak > limit) u *= limit / peak;
    Eigen::Map<Currents>(z + NmpcProblem::controlIndex(k)) = u;
  }
  solver_->rolloutStart();
}

void Nmpc::safeStop() {
  command_.currents.setZero();
  command_.status = SolveStatus::kSafeStop;
}

const Command& Nmpc::step(const Estimate& estimate, double t_s) {
  const auto start = std::chrono::steady_clock::now();
  // Once there has been a plan, every solve gets the cycle's budget, also a cold one after the
  // plan has run out.
  const double budget_s =
      zero_budget_next_ ? 0.0 : (solver_->hasPlan() ? settings_.time_budget_s : settings_.cold_time_budget_s);
  zero_budget_next_ = false;
  command_.fallback = false;
  command_.iterations = 0;
  command_.trial_points = 0;
  command_.regularized = 0;
  command_.virtual_ms = 0.0;

  const bool sane = !estimate.lost && std::isfinite(t_s) && estimate.droplet_position.allFinite() &&
                    estimate.droplet_velocity.allFinite() && estimate.disturbance_force.allFinite() &&
                    actuation_.map().contains(estimate.droplet_position);
  if (!sane) {
    safeStop();
  } else {
    const DropletState x0 = predictor_.predict(estimate, t_s);
    problem_.setInitialState(x0.position, x0.velocity);
    problem_.setDisturbance(estimate.disturbance_force);
    problem_.setPreviousCurrents(last_sent_);
    fillReferences(t_s);
    const RealTimeShooting::Start from = solver_->prepare(t_s);
    if (from == RealTimeShooting::Start::kCold) coldGuess(x0);
    solver_->solve(t_s, from, start, budget_s, command_);
    // The plan's positions for overlays (x_0 first); after a fallback the old plan's.
    const std::vector<double>& plan = solver_->plan();
    command_.predicted[0] = x0.position;
    for (int k = 1; k <= problem_.intervals(); ++k) {
      const auto i = static_cast<size_t>(NmpcProblem::stateIndex(k));
      command_.predicted[static_cast<size_t>(k)] = Vec2(plan[i], plan[i + 1]) / kMmPerM;
    }
  }
  last_sent_ = command_.currents;
  predictor_.recordCommand(t_s, command_.currents);
  command_.solve_ms = elapsedMs(start);
  return command_;
}

}  // namespace ferro::mpc
