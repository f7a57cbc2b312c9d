#pragma once
// The nonlinear MPC on the coil currents (design §5), solved by Ipopt 3.11 with exact
// derivatives and, by default, the SuiteSparse LDL as its linear solver
// (NmpcSettings::linear_solver). A ShootingController: each cycle it predicts the state at the
// time the currents take effect, previews the reference over the horizon, warm-starts from the
// shifted previous solution, solves within the budget, and falls back to the previous plan
// (then to zero currents) when a solve fails or runs out of time, so that the loop never misses
// a cycle. Its own part: the reference's preview and the cold guess from it.

#include <string>

#include "ferro/model/deformation.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/mpc/nmpc_problem.hpp"
#include "ferro/mpc/nmpc_settings.hpp"
#include "ferro/control/reference.hpp"
#include "ferro/control/reference_follower.hpp"
#include "ferro/mpc/shooting_controller.hpp"

namespace ferro::mpc {

class Nmpc final : public ShootingController, public control::ReferenceFollower {
 public:
  /// The map must outlive the controller.
  Nmpc(const Rig& rig, const FieldMap& controller_map, control::Reference reference, const NmpcSettings& settings);

  std::string name() const override { return "nmpc"; }
  const control::Reference* reference() const override { return &reference_; }
  /// A new reference, and a cold start from it in the next step within the cycle's budget.
  void follow(control::Reference reference) override;
  const NmpcProblem& problem() const { return problem_; }

 private:
  void setCycle(const Estimate& estimate, double t_s, const DropletState& x0) override;
  void coldGuess(const DropletState& x0, double* z) override;
  double askedSpeed(double t_s) const override;

  control::Reference reference_;
  DeformationLaw deformation_;
  NmpcProblem& problem_;
  FieldJet jet_;
};

}  // namespace ferro::mpc
