#pragma once
// The contact-aware NMPC for ball transport (design §5). One optimal-control problem,
// TransportProblem, whose model holds the droplet, the ball and their contact through the
// deformed footprint; a small supervisor only chooses its cost:
//   push: the ball tracks a reference that starts at its own progress along the path and runs
//     ahead at the path's speed (across-track weighted ten times along-track); the droplet is
//     free — where it goes, how it is turned and how hard it pushes are the optimiser's choice —
//     but for a light pull to the point behind the ball's reference, without which a droplet out
//     of contact feels no gradient at all;
//   approach: the droplet follows the approach carrot round the ball (BallTask, state A of the
//     paper), and the ball is held where it is, so the optimiser itself keeps clear of it;
//   done: as approach, to the staging point behind the ball at the end of the path.
// approach -> push when the droplet has arrived behind the ball; push -> approach when the ball
// detaches (BallTask::detached). Real time as the tracking NMPC (ShootingController: budget,
// warm start, fallback).
// "The ball" is the scene's object being pushed (PushController::startPush; object 0 at first);
// every other tracked object of the scene, where the estimate has it, and the scene's
// obstacles are kept clear of, by the droplet and by the pushed object (TransportProblem).

#include <memory>
#include <string>
#include <vector>

#include "ferro/model/rig.hpp"
#include "ferro/model/scene.hpp"
#include "ferro/mpc/ball_task.hpp"
#include "ferro/mpc/nmpc_settings.hpp"
#include "ferro/mpc/push_controller.hpp"
#include "ferro/mpc/shooting_controller.hpp"
#include "ferro/mpc/transport_problem.hpp"
#include "ferro/mpc/transport_settings.hpp"

namespace ferro::mpc {

class TransportNmpc final : public ShootingController, public PushController {
 public:
  enum class Mode { kApproach, kPush, kDone };

  /// The map must outlive the controller; the scene is copied (its objects' sizes and the
  /// obstacles are fixed for the controller's life). Pushes object 0 along `path` until
  /// startPush. `nmpc` gives the grid and the real-time limits (its tracking weights are not
  /// used). Throws std::invalid_argument for settings that cannot work, a scene without objects
  /// or with more than kMaxObjects.
  TransportNmpc(const Rig& rig, const FieldMap& controller_map, const Scene& scene,
                std::shared_ptr<const control::Path> path, const NmpcSettings& nmpc,
                const TransportSettings& transport);

  /// Starts the current push again (its object and path), from the approach and cold.
  void reset() override;
  std::string name() const override { return "nmpc"; }
  void startPush(std::shared_ptr<const control::Path> path, int object, double done_tolerance_m) override;

  Mode mode() const { return mode_; }
  int approaches() const override { return approaches_; }
  const BallTask& task() const override { return task_; }
  const TransportProblem& problem() const { return problem_; }
  /// The last accepted plan's predicted ball positions (x_0 first) [m]: the command's.
  const std::vector<Vec2>& predictedBall() const { return predicted_ball_; }

 private:
  void beginStep(double t_s) override;
  bool acceptsEstimate(const Estimate& estimate, double t_s) override;
  void setCycle(const Estimate& estimate, double t_s, const DropletState& x0) override;
  void coldGuess(const DropletState& x0, double* z) override;
  /// The push's pace, or the approach's where that is faster.
  double askedSpeed(double t_s) const override;
  void planned(const std::vector<double>& plan) override;

  void enter(Mode mode);
  /// The mode and the references' progress for this cycle.
  void supervise(double dt_s);
  /// The mode's transitions, and the approach's carrot.
  void switchMode(double dt_s);
  void fillCost();
  /// The pushed object's size and drag into the problem.
  void setPushed();
  /// The problem's other objects: every tracked object of the estimate but the pushed one.
  void fillClearance(const Estimate& estimate);

  Scene scene_;
  TransportSettings settings_;
  BallTask task_;
  TransportProblem& problem_;
  Mode mode_ = Mode::kApproach;
  bool started_ = false;
  int approaches_ = 0;
  double last_t_s_ = 0.0;
  /// This cycle's step of the references [s].
  double dt_s_ = 0.0;
  Vec2 carrot_ = Vec2::Zero();
  /// Arc length of the ball's reference at this cycle (see reference_window_m).
  double reference_s_m_ = 0.0;
  double push_field_t_ = 0.0;
  /// The ball at the time the currents take effect [m].
  Vec2 ball0_ = Vec2::Zero();
  /// The command's ball plan (Command::predicted_ball), sized once.
  std::vector<Vec2>& predicted_ball_;
  FieldJet jet_;
};

const char* toString(TransportNmpc::Mode mode);
/// The mode as the paper's phase (Command::phase): the NMPC has no separate adjust.
control::TaskPhase phaseOf(TransportNmpc::Mode mode);

}  // namespace ferro::mpc
