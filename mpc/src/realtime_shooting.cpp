#include "realtime_shooting.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <stdexcept>
#include <string>

#include <IpIpoptApplication.hpp>
#include <IpUtils.hpp>

#include "ldl_ma27.hpp"
#include "shooting_tnlp.hpp"

namespace ferro::mpc {

namespace {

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

/// Time comparisons on the cycle grid allow for rounding of sums of steps.
constexpr double kTimeEpsilon = 1e-9;
/// Currents this close to the limit count as saturated.
constexpr double kSaturatedFraction = 1e-3;

}  // namespace

IterateUse iterateUse(bool converged, bool timed_out, bool consistent, bool improves) {
  if (converged) return IterateUse::kSolution;
  if (!improves) return IterateUse::kFallback;
  return timed_out && consistent ? IterateUse::kPartial : IterateUse::kRolledOut;
}

/// Owns the Ipopt application and the TNLP. With the LDL, solvers may solve on several threads
/// at once; with MUMPS (not thread-safe) one solve at a time in the process.
class ShootingSolver {
 public:
  ShootingSolver(const ShootingProblem& problem, const NmpcSettings& settings)
      : settings_(settings),
        primal_count_(problem.variableCount()),
        tnlp_(new ShootingTnlp(problem)),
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
      throw std::invalid_argument("NmpcSettings: linear_solver must be ldl or mumps, not '" + settings.linear_solver +
                                  "'");
    }
    o.SetStringValue("mu_strategy", "monotone");
    // Every MUMPS call costs a fixed ≈ 30 µs in this build; a refinement step that is not
    // needed is a call saved (measured: -15 % per solve).
    o.SetIntegerValue("min_refinement_steps", 0);
    if (settings.derivative_check) {
      o.SetStringValue("derivative_test", "second-order");
      // Relative; the checker's forward differences themselves err by ≈ 1e-5 on this problem.
      o.SetNumericValue("derivative_test_tol", 1e-3);
      // With the default step (1e-8) rounding in the objective, which the tolerances' penalties
      // make large at a cold start, errs by 2e-3 on a small gradient entry; 1e-6 by 2e-4.
      o.SetNumericValue("derivative_test_perturbation", 1e-6);
      o.SetIntegerValue("print_level", 4);
    }
    for (const auto& [name, value] : settings.ipopt_options) setPassThroughOption(o, name, value);
    // "" skips reading an ipopt.opt that happens to lie in the working directory.
    if (app_->Initialize("") != Ipopt::Solve_Succeeded) {
      throw std::runtime_error("RealTimeShooting: Ipopt failed to initialise");
    }
  }

  ShootingTnlp& tnlp() { return *tnlp_; }

  /// Solves from tnlp().start(). kWarm: primal and multipliers of a converged plan; kResume: the
  /// primal point of a solve that was cut short (its multipliers are not trusted); kCold: a fresh
  /// guess.
  Ipopt::ApplicationReturnStatus solve(RealTimeShooting::Start from, bool cold_iteration_cap) {
    const bool warm = from == RealTimeShooting::Start::kWarm;
    tnlp_->beginSolve();
    // Unused with MUMPS; cheap either way.
    const LdlScope ldl(primal_count_);
    Ipopt::OptionsList& o = *app_->Options();
    o.SetStringValue("warm_start_init_point", warm ? "yes" : "no");
    o.SetIntegerValue("max_iter",
                      warm && !cold_iteration_cap ? settings_.max_iterations : settings_.max_iterations_cold);
    if (warm) {
      o.SetNumericValue("mu_init", settings_.warm_mu_init);
      o.SetNumericValue("warm_start_bound_push", settings_.warm_bound_push);
      o.SetNumericValue("warm_start_bound_frac", settings_.warm_bound_frac);
      o.SetNumericValue("warm_start_mult_bound_push", settings_.warm_mult_bound_push);
    } else {
      o.SetNumericValue("mu_init",
                        from == RealTimeShooting::Start::kResume ? settings_.resume_mu_init : settings_.cold_mu_init);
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
  Ipopt::SmartPtr<ShootingTnlp> tnlp_;
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app_;
  bool solved_once_ = false;
};

RealTimeShooting::RealTimeShooting(const ShootingProblem& problem, const NmpcSettings& settings, const WorkCost& cost)
    : problem_(problem),
      settings_(settings),
      cost_(cost),
      solver_(std::make_unique<ShootingSolver>(problem, settings)),
      rollout_data_(problem.createData()) {
  const auto nz = static_cast<size_t>(problem_.variableCount());
  plan_z_.assign(nz, 0.0);
  plan_z_lower_.assign(nz, 0.0);
  plan_z_upper_.assign(nz, 0.0);
  plan_lambda_.assign(static_cast<size_t>(problem_.constraintCount()), 0.0);
  unfinished_z_.assign(nz, 0.0);
  rollout_z_.assign(nz, 0.0);
}

RealTimeShooting::~RealTimeShooting() = default;

void RealTimeShooting::failNextSolve() { solver_->tnlp().failNextSolve(); }

void RealTimeShooting::reset() {
  have_plan_ = false;
  have_unfinished_ = false;
  cost_changed_ = false;
}

double* RealTimeShooting::startPoint() { return solver_->tnlp().start().z.data(); }

void RealTimeShooting::rolloutStart() { problem_.rolloutStates(*rollout_data_, startPoint()); }

int RealTimeShooting::planIntervalAt(double s) const {
  const int n = problem_.intervals();
  for (int i = 0; i < n; ++i) {
    if (s < problem_.grid().nodeOffset(i + 1) - kTimeEpsilon) return i;
  }
  return n - 1;
}

RealTimeShooting::Start RealTimeShooting::prepare(double t_s) {
  const double horizon = problem_.grid().horizon();
  // A plan that no longer reaches t (after many failed cycles) is no start: begin cold.
  if (have_plan_ && t_s - plan_t_s_ < horizon - kTimeEpsilon) {
    shiftedGuess(t_s, plan_z_, plan_t_s_);
    return Start::kWarm;
  }
  // Without a plan, a solve cut short last cycle is continued from where it stopped: a cold
  // start may need more than one cycle's budget, and restarting it every cycle never ends.
  if (have_unfinished_ && t_s - unfinished_t_s_ < horizon - kTimeEpsilon) {
    shiftedGuess(t_s, unfinished_z_, unfinished_t_s_);
    return Start::kResume;
  }
  return Start::kCold;
}

void RealTimeShooting::shiftedGuess(double t_s, const std::vector<double>& from_z, double from_t_s) {
  ShootingPoint& start = solver_->tnlp().start();
  const int n = problem_.intervals();
  const int nx = problem_.stateSize();
  // Controls and slacks lead their stage, the states end it.
  const int stage_variables = kNumCoils + problem_.slackSize();
  for (int k = 0; k < n; ++k) {
    const double begin = t_s + problem_.grid().nodeOffset(k) - from_t_s;
    const double end = t_s + problem_.grid().nodeOffset(k + 1) - from_t_s;
    // Controls, slacks, their bound multipliers and the stage rows' multipliers from the old
    // interval in force at the new one's start; a multiplier of a stage's variable or row
    // scales with its interval's length, like the stage cost.
    const int j = planIntervalAt(begin);
    const double length_ratio = problem_.stepLength(k) / problem_.stepLength(j);
    for (int i = 0; i < stage_variables; ++i) {
      const auto from = static_cast<size_t>(problem_.controlOffset(j) + i);
      const auto to = static_cast<size_t>(problem_.controlOffset(k) + i);
      start.z[to] = from_z[from];
      start.z_lower[to] = length_ratio * plan_z_lower_[from];
      start.z_upper[to] = length_ratio * plan_z_upper_[from];
    }
    for (int r = nx; r < problem_.rowSize(); ++r) {
      start.lambda[static_cast<size_t>(problem_.rowOffset(k) + r)] =
          length_ratio * plan_lambda_[static_cast<size_t>(problem_.rowOffset(j) + r)];
    }
    // A dynamics multiplier is the costate at its interval's end node.
    const int e = planIntervalAt(end - kTimeEpsilon);
    for (int r = 0; r < nx; ++r) {
      start.lambda[static_cast<size_t>(problem_.rowOffset(k) + r)] =
          plan_lambda_[static_cast<size_t>(problem_.rowOffset(e) + r)];
      const auto state = static_cast<size_t>(problem_.stateOffset(k + 1) + r);
      start.z_lower[state] = 0.0;
      start.z_upper[state] = 0.0;
    }
  }
  // States (and the slacks that go with them) from the new initial state under the shifted
  // controls: the start is feasible.
  problem_.rolloutStates(*rollout_data_, start.z.data());
}

bool RealTimeShooting::planControlAt(double t_s, Currents& currents) const {
  if (!have_plan_) return false;
  const double s = t_s - plan_t_s_;
  if (s < -kTimeEpsilon || s >= problem_.grid().horizon() - kTimeEpsilon) return false;
  currents = Eigen::Map<const Currents>(plan_z_.data() + problem_.controlOffset(planIntervalAt(s)));
  return true;
}

void RealTimeShooting::acceptPlan(double t_s, const std::vector<double>& z) {
  ShootingTnlp& tnlp = solver_->tnlp();
  const ShootingPoint& solution = tnlp.solution();
  // 3.11 hands back zeroed multipliers after a stop from intermediate_callback; then the ones
  // the solve started from are the better warm start for the next cycle.
  const bool has_multipliers =
      std::any_of(solution.lambda.begin(), solution.lambda.end(), [](double v) { return v != 0.0; });
  const ShootingPoint& multipliers = has_multipliers ? solution : tnlp.start();
  std::copy(z.begin(), z.end(), plan_z_.begin());
  std::copy(multipliers.z_lower.begin(), multipliers.z_lower.end(), plan_z_lower_.begin());
  std::copy(multipliers.z_upper.begin(), multipliers.z_upper.end(), plan_z_upper_.begin());
  std::copy(multipliers.lambda.begin(), multipliers.lambda.end(), plan_lambda_.begin());
  plan_t_s_ = t_s;
  have_plan_ = true;
}

bool RealTimeShooting::rolloutImproves() {
  const std::vector<double>& reached = solver_->tnlp().solution().z;
  std::copy(reached.begin(), reached.end(), rollout_z_.begin());
  problem_.rolloutStates(*rollout_data_, rollout_z_.data());
  const double cost = problem_.objective(*rollout_data_, rollout_z_.data(), true);
  return std::isfinite(cost) && cost < problem_.objective(*rollout_data_, startPoint(), true);
}

void RealTimeShooting::solve(double t_s, Start from, std::chrono::steady_clock::time_point started, double budget_s,
                             control::Command& command) {
  ShootingTnlp& tnlp = solver_->tnlp();
  tnlp.setTimeoutIteration(timeout_iteration_next_);
  timeout_iteration_next_ = std::numeric_limits<int>::max();
  tnlp.setBudget(settings_.budget_mode, started, budget_s, cost_);
  const Ipopt::ApplicationReturnStatus status = solver_->solve(from, cost_changed_);
  cost_changed_ = false;
  command.iterations = tnlp.iterations();
  command.trial_points = tnlp.trialPoints();
  command.regularized = tnlp.regularized();
  command.virtual_ms = tnlp.virtualSeconds() * 1e3;
  command.fallback = false;
  const bool consistent = tnlp.constraintViolation() <= settings_.max_violation_to_accept;
  const bool converged =
      !tnlp.timedOut() && (status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level ||
                           (status == Ipopt::Maximum_Iterations_Exceeded && consistent));
  // Iteration 0 is the start itself: only an iterate that moved on from it is news.
  const bool moved = tnlp.iterations() >= 1;
  const std::vector<double>& reached = tnlp.solution().z;
  const bool reached_finite = std::all_of(reached.begin(), reached.end(), [](double v) { return std::isfinite(v); });
  // An unconverged iterate's controls are within the bounds: rolled out through the model they
  // are a plan, compared with this solve's start (the old plan, shifted and rolled out from
  // this cycle's state). Without one the old plan would be followed open-loop, cycle after
  // cycle, while the solves keep running out of time.
  const bool improves = !converged && moved && reached_finite && rolloutImproves();
  const IterateUse use = iterateUse(converged, tnlp.timedOut(), consistent, improves);
  if (use != IterateUse::kFallback) {
    acceptPlan(t_s, use == IterateUse::kRolledOut ? rollout_z_ : reached);
    have_unfinished_ = false;
    command.currents = Eigen::Map<const Currents>(plan_z_.data());
    const bool at_limit =
        command.currents.cwiseAbs().maxCoeff() >= problem_.currentLimit() * (1.0 - kSaturatedFraction);
    command.status = !converged ? control::SolveStatus::kPartial
                     : at_limit ? control::SolveStatus::kSaturated
                                : control::SolveStatus::kOk;
    return;
  }
  command.status = tnlp.timedOut() ? control::SolveStatus::kTimeout : control::SolveStatus::kFailed;
  if (reached_finite) {
    std::copy(reached.begin(), reached.end(), unfinished_z_.begin());
    unfinished_t_s_ = t_s;
    have_unfinished_ = true;
  }
  if (planControlAt(t_s, command.currents)) {
    command.fallback = true;
    ++fallbacks_;
  } else {
    command.currents.setZero();
  }
}

}  // namespace ferro::mpc

// Ipopt 3.11 times each task of every iteration (TimedTask::Start and End, about twenty a
// solve iteration) with two getrusage calls each, for its CPU and its system time, and has no
// option to turn that off (timing_statistics came with 3.12). On the 2-core VM a getrusage,
// which sums the times of every thread of the process, took 40 % of a transport solve among
// ten objects (BM_TransportWarmSolve/1: 2.23 ms, 1.35 ms without; perf: __getrusage and the
// kernel's task_sched_runtime). Ipopt calls both through its PLT, so these definitions, linked
// into every program that solves, take their place: Ipopt's "CPU time" is the monotonic clock
// (read in user space, no system call) and its system time none. Ipopt uses them only for its
// timing statistics, which Ferro never prints, and for max_cpu_time, which Ferro does not set
// (ShootingTnlp checks the budget itself). Defined here, in the file that owns the application,
// because a static library's member is linked only when something it defines is needed.
namespace Ipopt {

Number CpuTime() {
  timespec now{};
  ::clock_gettime(CLOCK_MONOTONIC, &now);
  return static_cast<Number>(now.tv_sec) + 1e-9 * static_cast<Number>(now.tv_nsec);
}

Number SysTime() { return 0.0; }

}  // namespace Ipopt
