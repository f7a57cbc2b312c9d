#pragma once
// The nonlinear MPC on the coil currents (design §5), solved by Ipopt 3.11 (MUMPS) with exact
// derivatives. Each cycle: predict the state at the time the currents take effect, preview the
// reference over the horizon, warm-start from the shifted previous solution, solve within a
// wall-clock budget, and fall back to the previous plan (then to zero currents) when a solve
// fails or runs out of time, so that the loop never misses a cycle.

#include <limits>
#include <memory>
#include <string>

#include "ferro/model/deformation.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/mpc/controller.hpp"
#include "ferro/mpc/latency_predictor.hpp"
#include "ferro/mpc/nmpc_problem.hpp"
#include "ferro/mpc/nmpc_settings.hpp"
#include "ferro/mpc/reference.hpp"

namespace ferro::mpc {

class NmpcSolver;

class Nmpc final : public Controller {
 public:
  /// The map must outlive the controller.
  Nmpc(const Rig& rig, const FieldMap& controller_map, Reference reference, const NmpcSettings& settings);
  ~Nmpc() override;

  const Command& step(const Estimate& estimate, double t_s) override;
  void reset() override;
  std::string name() const override { return "nmpc"; }

  /// Testing hooks: make the next solve fail in its evaluations, give it no time at all, or let
  /// it run out of time when it reaches the given iteration.
  void failNextSolve();
  void timeOutNextSolve() { zero_budget_next_ = true; }
  void timeOutNextSolveAtIteration(int iteration) { timeout_iteration_next_ = iteration; }

  const NmpcProblem& problem() const { return problem_; }
  /// Fallbacks so far (failed or timed-out solves whose previous plan was used).
  int fallbacks() const { return fallbacks_; }

 private:
  void fillReferences(double t_s);
  void coldGuess(const DropletState& x0);
  /// The solution `from_z` found at `from_t_s`, shifted in time to start at t_s (with its
  /// multipliers when it is the plan), its states rolled out from the new x_0.
  void shiftedGuess(double t_s, const std::vector<double>& from_z, double from_t_s);
  /// The old plan's interval at time s after its start (the last one beyond its end).
  int planIntervalAt(double s) const;
  /// The control of the last accepted plan in force at time t, if the plan reaches that far.
  bool planControlAt(double t_s, Currents& currents) const;
  void acceptPlan(double t_s);
  void safeStop();

  Rig rig_;
  NmpcSettings settings_;
  Reference reference_;
  DeformationLaw deformation_;
  Actuation actuation_;
  NmpcProblem problem_;
  LatencyPredictor predictor_;
  std::unique_ptr<NmpcSolver> solver_;
  Command command_;

  /// The last accepted plan: its start time and decision vector. Once there has been one, every
  /// solve gets the cycle's budget, also a cold one after the plan has run out.
  bool have_plan_ = false;
  double plan_t_s_ = 0.0;
  std::vector<double> plan_z_, plan_z_lower_, plan_z_upper_, plan_lambda_;
  std::vector<double> node_offsets_s_;
  /// The point a solve without a plan reached before it stopped, to continue from.
  bool have_unfinished_ = false;
  double unfinished_t_s_ = 0.0;
  std::vector<double> unfinished_z_;
  Currents last_sent_ = Currents::Zero();
  int timeout_iteration_next_ = std::numeric_limits<int>::max();
  bool zero_budget_next_ = false;
  int fallbacks_ = 0;
  FieldJet jet_;
};

}  // namespace ferro::mpc
