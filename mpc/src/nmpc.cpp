#include "ferro/mpc/nmpc.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include <Eigen/SVD>
#include <IpIpoptApplication.hpp>

#include "ldl_ma27.hpp"
#include "nmpc_tnlp.hpp"

namespace ferro::mpc {
namespace {

constexpr double kMmPerM = 1e3;
constexpr double kMtPerT = 1e3;
/// Time comparisons on the cycle grid allow for rounding of sums of steps.
constexpr double kTimeEpsilon = 1e-9;

double elapsedMs(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - since).count();
}

}  // namespace

/// Sets an Ipopt option from text: integer if it reads as one, else numeric, else string.
void setPassThroughOption(Ipopt::OptionsList& o, const std::string& name, const std::string& value) {
  char* end = nullptr;
  const long integer = std::strtol(value.c_str(), &end, 10);
  if (!value.empty() && *end == '\0') {
    o.SetIntegerValue(name, static_cast<Ipopt::Index>(integer));
    return;
  }
  const double number = std::strtod(value.c_str(), &end);
  if (!value.empty() && *end == '\0') {
    o.SetNumericValue(name, number);
    return;
  }
  o.SetStringValue(name, value);
}

/// Owns the Ipopt application and the TNLP; one solve at a time (MUMPS is not thread-safe).
class NmpcSolver {
 public:
  NmpcSolver(NmpcProblem& problem, const NmpcSettings& settings)
      : settings_(settings),
        primal_count_(problem.numVariables()),
        tnlp_(new NmpcTnlp(problem)),
        app_(IpoptApplicationFactory()) {
    Ipopt::OptionsList& o = *app_->Options();
    o.SetStringValue("sb", "yes");
    o.SetIntegerValue("print_level", settings.ipopt_print_level);
    o.SetStringValue("hessian_approximation", "exact");
    o.SetNumericValue("tol", settings.tolerance);
    o.SetNumericValue("acceptable_tol", settings.acceptable_tolerance);
    o.SetIntegerValue("acceptable_iter", 1);
    // Hard current bounds: iterates stay strictly inside, and nothing is clipped afterwards.
    o.SetNumericValue("bound_relax_factor", 0.0);
    o.SetStringValue("honor_original_bounds", "yes");
    if (settings.linear_solver == "ldl") {
      registerLdlAsMa27();
      o.SetStringValue("linear_solver", "ma27");
    } else if (settings.linear_solver == "mumps") {
      o.SetStringValue("linear_solver", "mumps");
      o.SetIntegerValue("mumps_mem_percent", settings.mumps_mem_percent);
    } else {
      throw std::invalid_argument("Nmpc: linear_solver must be ldl or mumps, not '" + settings.linear_solver + "'");
    }
    o.SetStringValue("mu_strategy", "monotone");
    // Every MUMPS call costs a fixed ≈ 30 µs in this build; a refinement step that is not
    // needed is a call saved (measured: -15 % per solve).
    o.SetIntegerValue("min_refinement_steps", 0);
    if (settings.derivative_check) {
      o.SetStringValue("derivative_test", "second-order");
      // Relative; the checker's forward differences themselves err by ≈ 1e-5 on this problem.
      o.SetNumericValue("derivative_test_tol", 1e-3);
      o.SetIntegerValue("print_level", 4);
    }
    for (const auto& [name, value] : settings.ipopt_options) setPassThroughOption(o, name, value);
    // "" skips reading an ipopt.opt that happens to lie in the working directory.
    if (app_->Initialize("") != Ipopt::Solve_Succeeded) {
      throw std::runtime_error("Nmpc: Ipopt failed to initialise");
    }
  }

  NmpcTnlp& tnlp() { return *tnlp_; }

  /// kWarm: primal and multipliers of a converged plan; kResume: the primal point of a solve
  /// that was cut short (its multipliers are not trusted); kCold: a fresh guess.
  enum class Start { kCold, kResume, kWarm };

  /// Solves from tnlp().start().
  Ipopt::ApplicationReturnStatus solve(Start from) {
    const bool warm = from == Start::kWarm;
    tnlp_->beginSolve();
    setLdlPrimalCount(primal_count_);
    Ipopt::OptionsList& o = *app_->Options();
    o.SetStringValue("warm_start_init_point", warm ? "yes" : "no");
    o.SetIntegerValue("max_iter", warm ? settings_.max_iterations : settings_.max_iterations_cold);
    if (warm) {
      o.SetNumericValue("mu_init", settings_.warm_mu_init);
      o.SetNumericValue("warm_start_bound_push", settings_.warm_bound_push);
      o.SetNumericValue("warm_start_bound_frac", settings_.warm_bound_frac);
      o.SetNumericValue("warm_start_mult_bound_push", settings_.warm_mult_bound_push);
    } else {
      o.SetNumericValue("mu_init", from == Start::kResume ? settings_.resume_mu_init : settings_.cold_mu_init);
    }
    if (!solved_once_) {
      solved_once_ = true;
      return app_->OptimizeTNLP(tnlp_);
    }
    // The structure never changes, but 3.11 only accepts this option after a first solve.
    o.SetStringValue("warm_start_same_structure", "yes");
    return app_->ReOptimizeTNLP(tnlp_);
  }

 private:
  NmpcSettings settings_;
  int primal_count_;
  Ipopt::SmartPtr<NmpcTnlp> tnlp_;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app_;
  bool solved_once_ = false;
};

Nmpc::Nmpc(const Rig& rig, const FieldMap& controller_map, Reference reference, const NmpcSettings& settings)
    : rig_(rig),
      settings_(settings),
      reference_(std::move(reference)),
      deformation_(rig.deformation),
      actuation_(controller_map, rig.droplet.forceCoefficient()),
      problem_(rig, controller_map, settings),
      predictor_(rig, controller_map),
      solver_(std::make_unique<NmpcSolver>(problem_, settings)) {
  if (std::abs(settings.steps_s.front() - rig.cycle_s) > kTimeEpsilon) {
    throw std::invalid_argument("Nmpc: the first interval must be the control cycle (" + std::to_string(rig.cycle_s) +
                                " s); it is the command that gets applied");
  }
  if (!(settings.time_budget_s > 0.0)) throw std::invalid_argument("Nmpc: time_budget_s must be > 0");
  const int n = problem_.intervals();
  node_offsets_s_.assign(static_cast<size_t>(n + 1), 0.0);
  for (int k = 0; k < n; ++k) node_offsets_s_[static_cast<size_t>(k + 1)] = node_offsets_s_[static_cast<size_t>(k)] + problem_.stepLength(k);
  const auto nz = static_cast<size_t>(problem_.numVariables());
  plan_z_.assign(nz, 0.0);
  plan_z_lower_.assign(nz, 0.0);
  plan_z_upper_.assign(nz, 0.0);
  plan_lambda_.assign(static_cast<size_t>(problem_.numConstraints()), 0.0);
  unfinished_z_.assign(nz, 0.0);
  command_.predicted.assign(static_cast<size_t>(n + 1), Vec2::Zero());
}

Nmpc::~Nmpc() = default;

void Nmpc::failNextSolve() { solver_->tnlp().failNextSolve(); }

void Nmpc::reset() {
  have_plan_ = false;
  have_unfinished_ = false;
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
  double* z = solver_->tnlp().start().z.data();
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
  problem_.rolloutStates(z);
}

int Nmpc::planIntervalAt(double s) const {
  const int n = problem_.intervals();
  for (int i = 0; i < n; ++i) {
    if (s < node_offsets_s_[static_cast<size_t>(i + 1)] - kTimeEpsilon) return i;
  }
  return n - 1;
}

void Nmpc::shiftedGuess(double t_s, const std::vector<double>& from_z, double from_t_s) {
  NlpPoint& start = solver_->tnlp().start();
  const int n = problem_.intervals();
  for (int k = 0; k < n; ++k) {
    const double begin = t_s + node_offsets_s_[static_cast<size_t>(k)] - from_t_s;
    const double end = t_s + node_offsets_s_[static_cast<size_t>(k + 1)] - from_t_s;
    // Controls and their bound multipliers from the old interval in force at the new one's
    // start; a bound multiplier scales with its interval's length, like the stage cost.
    const int j = planIntervalAt(begin);
    const double length_ratio = problem_.stepLength(k) / problem_.stepLength(j);
    for (int i = 0; i < NmpcProblem::kNu; ++i) {
      const auto from = static_cast<size_t>(NmpcProblem::controlIndex(j) + i);
      const auto to = static_cast<size_t>(NmpcProblem::controlIndex(k) + i);
      start.z[to] = from_z[from];
      start.z_lower[to] = length_ratio * plan_z_lower_[from];
      start.z_upper[to] = length_ratio * plan_z_upper_[from];
    }
    // A dynamics multiplier is the costate at its interval's end node.
    const int e = planIntervalAt(end - kTimeEpsilon);
    for (int r = 0; r < NmpcProblem::kNx; ++r) {
      start.lambda[static_cast<size_t>(NmpcProblem::kNx * k + r)] = plan_lambda_[static_cast<size_t>(NmpcProblem::kNx * e + r)];
      const auto state = static_cast<size_t>(NmpcProblem::stateIndex(k + 1) + r);
      start.z_lower[state] = 0.0;
      start.z_upper[state] = 0.0;
    }
  }
  // States from the new initial state under the shifted controls: the start is feasible.
  problem_.rolloutStates(start.z.data());
}

bool Nmpc::planControlAt(double t_s, Currents& currents) const {
  if (!have_plan_) return false;
  const double s = t_s - plan_t_s_;
  if (s < -kTimeEpsilon || s >= node_offsets_s_.back() - kTimeEpsilon) return false;
  currents = Eigen::Map<const Currents>(plan_z_.data() + NmpcProblem::controlIndex(planIntervalAt(s)));
  return true;
}

void Nmpc::acceptPlan(double t_s) {
  const NlpPoint& solution = solver_->tnlp().solution();
  // 3.11 hands back zeroed multipliers after a stop from intermediate_callback; then the ones
  // the solve started from are the better warm start for the next cycle.
  const bool has_multipliers = std::any_of(solution.lambda.begin(), solution.lambda.end(),
                                           [](double v) { return v != 0.0; });
  const NlpPoint& multipliers = has_multipliers ? solution : solver_->tnlp().start();
  std::copy(solution.z.begin(), solution.z.end(), plan_z_.begin());
  std::copy(multipliers.z_lower.begin(), multipliers.z_lower.end(), plan_z_lower_.begin());
  std::copy(multipliers.z_upper.begin(), multipliers.z_upper.end(), plan_z_upper_.begin());
  std::copy(multipliers.lambda.begin(), multipliers.lambda.end(), plan_lambda_.begin());
  plan_t_s_ = t_s;
  have_plan_ = true;
}

void Nmpc::safeStop() {
  command_.currents.setZero();
  command_.status = SolveStatus::kSafeStop;
}

const Command& Nmpc::step(const Estimate& estimate, double t_s) {
  const auto start = std::chrono::steady_clock::now();
  const double budget_s =
      zero_budget_next_ ? 0.0 : (have_plan_ ? settings_.time_budget_s : settings_.cold_time_budget_s);
  zero_budget_next_ = false;
  command_.fallback = false;
  command_.iterations = 0;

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
    // A plan that no longer reaches t (after many failed cycles) is no start: begin cold.
    const bool warm = have_plan_ && t_s - plan_t_s_ < node_offsets_s_.back() - kTimeEpsilon;
    // Without a plan, a solve cut short last cycle is continued from where it stopped: a cold
    // start may need more than one cycle's budget, and restarting it every cycle never ends.
    const bool resume = !warm && have_unfinished_ && t_s - unfinished_t_s_ < node_offsets_s_.back() - kTimeEpsilon;
    if (warm) {
      shiftedGuess(t_s, plan_z_, plan_t_s_);
    } else if (resume) {
      shiftedGuess(t_s, unfinished_z_, unfinished_t_s_);
    } else {
      coldGuess(x0);
    }
    NmpcTnlp& tnlp = solver_->tnlp();
    tnlp.setTimeoutIteration(timeout_iteration_next_);
    timeout_iteration_next_ = std::numeric_limits<int>::max();
    tnlp.setDeadline(start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                 std::chrono::duration<double>(budget_s)));
    const Ipopt::ApplicationReturnStatus status =
        solver_->solve(warm ? NmpcSolver::Start::kWarm : resume ? NmpcSolver::Start::kResume : NmpcSolver::Start::kCold);
    command_.iterations = tnlp.iterations();
    const bool consistent = tnlp.constraintViolation() <= settings_.max_violation_to_accept;
    const bool converged = !tnlp.timedOut() && (status == Ipopt::Solve_Succeeded ||
                                                status == Ipopt::Solved_To_Acceptable_Level ||
                                                (status == Ipopt::Maximum_Iterations_Exceeded && consistent));
    // Iteration 0 is the start itself: only an iterate that moved on from it is news.
    const bool partial = tnlp.timedOut() && tnlp.iterations() >= 1 && consistent;
    if (converged || partial) {
      acceptPlan(t_s);
      have_unfinished_ = false;
      command_.currents = Eigen::Map<const Currents>(plan_z_.data());
      const bool at_limit = command_.currents.cwiseAbs().maxCoeff() >= rig_.coils.max_current_a * (1.0 - 1e-3);
      command_.status = partial ? SolveStatus::kPartial : at_limit ? SolveStatus::kSaturated : SolveStatus::kOk;
    } else {
      command_.status = tnlp.timedOut() ? SolveStatus::kTimeout : SolveStatus::kFailed;
      const std::vector<double>& reached = tnlp.solution().z;
      if (std::all_of(reached.begin(), reached.end(), [](double v) { return std::isfinite(v); })) {
        std::copy(reached.begin(), reached.end(), unfinished_z_.begin());
        unfinished_t_s_ = t_s;
        have_unfinished_ = true;
      }
      Currents previous;
      if (planControlAt(t_s, previous)) {
        command_.currents = previous;
        command_.fallback = true;
        ++fallbacks_;
      } else {
        command_.currents.setZero();
      }
    }
    // The plan's positions for overlays (x_0 first); after a fallback the old plan's.
    command_.predicted[0] = x0.position;
    for (int k = 1; k <= problem_.intervals(); ++k) {
      const int i = NmpcProblem::stateIndex(k);
      command_.predicted[static_cast<size_t>(k)] = Vec2(plan_z_[static_cast<size_t>(i)], plan_z_[static_cast<size_t>(i + 1)]) / kMmPerM;
    }
  }
  last_sent_ = command_.currents;
  predictor_.recordCommand(t_s, command_.currents);
  command_.solve_ms = elapsedMs(start);
  return command_;
}

}  // namespace ferro::mpc
