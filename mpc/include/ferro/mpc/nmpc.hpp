#pragma once
// The nonlinear MPC on the coil currents (design §5), solved by Ipopt 3.11 (MUMPS) with exact
// derivatives. Each cycle: predict the state at the time the currents take effect, preview the
// reference over the horizon, warm-start from the shifted previous solution, solve within a
// wall-clock budget, and fall back to the previous plan (then to zero currents) when a solve
// fails or runs out of time, so that the loop never misses a cycle.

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

class RealTimeShooting;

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
  void timeOutNextSolveAtIteration(int iteration);

  const NmpcProblem& problem() const { return problem_; }
  /// Fallbacks so far (failed or timed-out solves whose previous plan was used).
  int fallbacks() const;

 private:
  void fillReferences(double t_s);
  void coldGuess(const DropletState& x0);
  void safeStop();

  Rig rig_;
  NmpcSettings settings_;
  Reference reference_;
  DeformationLaw deformation_;
  Actuation actuation_;
  NmpcProblem problem_;
  LatencyPredictor predictor_;
  /// Warm start, deadline, acceptance and fallback (shared with the transport NMPC).
  std::unique_ptr<RealTimeShooting> solver_;
  Command command_;
  std::vector<double> node_offsets_s_;
  Currents last_sent_ = Currents::Zero();
  bool zero_budget_next_ = false;
  FieldJet jet_;
};

}  // namespace ferro::mpc
