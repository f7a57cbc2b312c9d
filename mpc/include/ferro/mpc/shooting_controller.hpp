#pragma once
// The real-time shooting controller core (design §5) that the tracking and the transport NMPC
// (and the many-object one to come) are; each adds only its own problem, references and cost.
// Every cycle, step():
//   - picks the budget: the cycle's once there has been a plan, the cold one before, none when
//     a test asks (timeOutNextSolve);
//   - checks the estimate: a lost or non-finite one, or one off the map, is a safe stop (zero
//     currents), as is one the controller refuses (acceptsEstimate);
//   - predicts the droplet at the time the currents take effect (LatencyPredictor), sets the
//     disturbance and the previous currents, and lets the controller set the rest (setCycle);
//   - starts from the shifted plan, a solve cut short, or the controller's cold guess, and
//     solves within the budget, falling back to the previous plan (RealTimeShooting);
//   - reports the plan's droplet positions, the currents sent and the step's wall time.

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ferro/model/masked_field_map.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/control/controller.hpp"
#include "ferro/mpc/latency_predictor.hpp"
#include "ferro/mpc/nmpc_settings.hpp"
#include "ferro/mpc/shooting_problem.hpp"

namespace ferro::mpc {

class RealTimeShooting;

/// A virtual base: the transport NMPC is also a PushController, which is a Controller too.
class ShootingController : public virtual control::Controller {
 public:
  ~ShootingController() override;

  const control::Command& step(const Estimate& estimate, double t_s) final;
  /// Forgets the plan, the predictor's history and the currents sent; a controller that
  /// overrides it calls it.
  void reset() override;
  /// Takes the coil out of the field map the problem and the latency predictor plan on.
  void takeOutCoil(int coil) override;

  /// Fallbacks so far (failed or timed-out solves whose previous plan was used).
  int fallbacks() const;
  /// Testing hooks: make the next solve fail in its evaluations, give it no time at all, or let
  /// it run out of time when it reaches the given iteration.
  void failNextSolve();
  void timeOutNextSolve() { zero_budget_next_ = true; }
  void timeOutNextSolveAtIteration(int iteration);

 protected:
  /// Builds a problem on the controller's own view of the field.
  using ProblemFactory = std::function<std::unique_ptr<ShootingProblem>(const FieldMap& map)>;

  /// Plans on `map` (which must outlive the controller) seen through the controller's mask of
  /// dead coils; `make_problem` builds the problem on that view. `time_budget_s` is the budget
  /// of a solve with a plan to start from, on the clock of settings.budget_mode; `cost` what the
  /// problem's work costs (the virtual clock). `owner` names the controller in errors. Throws
  /// std::invalid_argument when the first interval is not the control cycle or the budget is
  /// not > 0.
  ShootingController(const Rig& rig, const FieldMap& map, const ProblemFactory& make_problem,
                     const NmpcSettings& settings, double time_budget_s, const WorkCost& cost,
                     const std::string& owner);

  const Rig& rig() const { return rig_; }
  const NmpcSettings& settings() const { return settings_; }
  ShootingProblem& shootingProblem() { return *problem_; }
  const ShootingProblem& shootingProblem() const { return *problem_; }
  /// The command step() gives, for what a controller adds to it (a phase, its ball's plan);
  /// step() sets the currents, the status, the timings and the droplet's plan.
  control::Command& command() { return command_; }
  /// The cost changed (not just its references' progress): see RealTimeShooting::costChanged.
  void costChanged();
  /// A new task: forgets the plan and any unfinished solve, so that the next solve starts cold
  /// (coldGuess); it keeps the cycle's budget once there has been a plan, as after a plan that
  /// ran out: the droplet is under control, and the loop must not wait for a cold solve.
  void forgetPlan();
  /// The peak current of a cold guess [A] (NmpcSettings::cold_guess_current_fraction).
  double coldGuessLimit() const { return settings_.cold_guess_current_fraction * rig_.coils.max_current_a; }

 private:
  /// Called first in every step, also when the estimate will be refused.
  virtual void beginStep(double t_s);
  /// The controller's own checks, asked after the common ones passed; may update its state.
  virtual bool acceptsEstimate(const Estimate& estimate, double t_s);
  /// Sets the rest of the problem's parameters (x_0 from the predicted droplet `x0`) and its
  /// cost for this cycle.
  virtual void setCycle(const Estimate& estimate, double t_s, const DropletState& x0) = 0;
  /// Writes a cold start's controls into z (u_k at controlOffset(k)); the states are rolled out
  /// afterwards.
  virtual void coldGuess(const DropletState& x0, double* z) = 0;
  /// After the solve, with the plan now in force (after a fallback the old one).
  virtual void planned(const std::vector<double>& plan);
  /// The droplet's speed the controller asks for at t_s [m/s] (its reference's, its push's).
  virtual double askedSpeed(double t_s) const = 0;

  /// This cycle's parameters, cost and solve from the predicted droplet x0.
  void solveFrom(const Estimate& estimate, double t_s, const DropletState& x0,
                 std::chrono::steady_clock::time_point start, double budget_s);
  void safeStop();
  /// Zero currents and a cold start next (NmpcSettings::brake_speed_m_s).
  void brake(const DropletState& x0);

  Rig rig_;
  NmpcSettings settings_;
  double time_budget_s_;
  /// Declared before what plans on it.
  MaskedFieldMap map_;
  std::unique_ptr<ShootingProblem> problem_;
  LatencyPredictor predictor_;
  /// Warm start, deadline, acceptance and fallback.
  std::unique_ptr<RealTimeShooting> solver_;
  control::Command command_;
  Currents last_sent_ = Currents::Zero();
  bool zero_budget_next_ = false;
  /// There was a plan before forgetPlan().
  bool planned_before_ = false;
};

}  // namespace ferro::mpc
