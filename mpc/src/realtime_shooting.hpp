#pragma once
// The real-time solve of a ShootingProblem, one per control cycle (design §5): start from the
// previous plan shifted in time (warm: its controls, multipliers and a rollout of its states),
// or continue a solve that was cut short when there is no plan, or from the caller's cold
// guess; solve with Ipopt within a budget (wall clock or virtual, NmpcSettings::budget_mode);
// use the result when it converged, else the reached iterate when its controls, rolled out
// through the model, cost less than the start (iterateUse); else fall back to the previous
// plan's control for this time (then to zero currents).

#include <chrono>
#include <limits>
#include <memory>
#include <vector>

#include "ferro/control/controller.hpp"
#include "ferro/mpc/nmpc_settings.hpp"
#include "ferro/mpc/shooting_problem.hpp"

namespace ferro::mpc {

class ShootingSolver;

/// What becomes of a solve's end. kSolution: it converged (or reached the iteration cap with a
/// consistent iterate). kPartial: cut short by the budget with a consistent iterate whose
/// controls, rolled out, cost less than the start; used as it is. kRolledOut: any other
/// iterate that moved and whose rollout costs less than the start; its rollout is used.
/// kFallback: the previous plan's control (then zero currents).
enum class IterateUse { kSolution, kPartial, kRolledOut, kFallback };

/// The rule: an interior-point iterate far from converged can be consistent and still a worse
/// plan than the one the solve started from, so only a converged one is used without the
/// comparison. `improves` is asked only of an unconverged iterate that moved (iteration >= 1).
IterateUse iterateUse(bool converged, bool timed_out, bool consistent, bool improves);

class RealTimeShooting {
 public:
  enum class Start { kCold, kResume, kWarm };

  /// The problem must outlive this object; `cost` is what its work costs on the reference
  /// machine (the virtual budget's clock). Throws std::invalid_argument for a linear solver
  /// that is not ldl or mumps, std::runtime_error when Ipopt does not initialise.
  RealTimeShooting(const ShootingProblem& problem, const NmpcSettings& settings, const WorkCost& cost);
  ~RealTimeShooting();

  /// Prepares this cycle's starting point with the problem's parameters already set. With
  /// kCold, the caller writes the controls into startPoint() and calls rolloutStart().
  Start prepare(double t_s);
  double* startPoint();
  void rolloutStart();
  /// Solves from the prepared start within `budget_s` of `started` (on the settings' budget
  /// clock) and writes what to apply from t_s into the command: currents, status, fallback (the
  /// previous plan's control; zero currents when no plan reaches t_s), iterations and the work
  /// done (trial points, regularisations, its modelled time).
  void solve(double t_s, Start from, std::chrono::steady_clock::time_point started, double budget_s,
             control::Command& command);

  /// The last accepted plan and when it started.
  bool hasPlan() const { return have_plan_; }
  const std::vector<double>& plan() const { return plan_z_; }
  double planTime() const { return plan_t_s_; }
  /// The control of the last accepted plan in force at t, if the plan reaches that far.
  bool planControlAt(double t_s, Currents& currents) const;
  int fallbacks() const { return fallbacks_; }
  /// Forgets the plan and any unfinished solve.
  void reset();

  /// The caller changed the cost (not just its references' progress): the next solve starts
  /// warm but may take the cold iteration cap, since the plan is no longer near an optimum.
  void costChanged() { cost_changed_ = true; }

  /// Testing hooks: make the next solve fail in its evaluations, or run out of time when it
  /// reaches the given iteration.
  void failNextSolve();
  void timeOutNextSolveAtIteration(int iteration) { timeout_iteration_next_ = iteration; }

 private:
  /// The solution `from_z` found at `from_t_s`, shifted to start at t_s (with the plan's
  /// multipliers), its states rolled out from the new x_0.
  void shiftedGuess(double t_s, const std::vector<double>& from_z, double from_t_s);
  /// The old plan's interval at time s after its start (the last one beyond its end).
  int planIntervalAt(double s) const;
  /// Rolls the controls of the (finite) iterate the solve reached out through the model into
  /// rollout_z_; true when that plan costs less than the solve's start.
  bool rolloutImproves();
  void acceptPlan(double t_s, const std::vector<double>& z);

  const ShootingProblem& problem_;
  NmpcSettings settings_;
  WorkCost cost_;
  std::unique_ptr<ShootingSolver> solver_;
  /// The rollouts' evaluations, apart from the solver's (whose data stays at Ipopt's point).
  std::unique_ptr<ShootingData> rollout_data_;
  bool have_plan_ = false;
  double plan_t_s_ = 0.0;
  std::vector<double> plan_z_, plan_z_lower_, plan_z_upper_, plan_lambda_;
  bool have_unfinished_ = false;
  double unfinished_t_s_ = 0.0;
  std::vector<double> unfinished_z_;
  std::vector<double> rollout_z_;
  int timeout_iteration_next_ = std::numeric_limits<int>::max();
  bool cost_changed_ = false;
  int fallbacks_ = 0;
};

}  // namespace ferro::mpc
