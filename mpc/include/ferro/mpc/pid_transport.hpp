#pragma once
// The paper's automatic transport (III.B) on the PID baseline: a state machine that moves the
// PID's reference point and deformation, as the paper describes it:
//   A (approach): go round the ball to the staging point behind it (BallTask); then B.
//   B (adjust): choose the deformation angle theta and the lateral shift D from the ball's offset
//     d by the rule [theta, D] = f(d) of PidTransportSettings, built on the critical convergence
//     angle (12)/(16); turn to theta and move to D, waiting short of the ball; then C.
//   C (push): move one step along the path's tangent at the ball (on curves the tangent's
//     azimuth stands for the line's), pushing the ball; then B again.
//   From B or C back to A when the ball detaches; done when the ball reaches the path's end.
// Angles: theta turns the long axis from the path's left normal n towards its tangent t,
// e = cos(theta) n + sin(theta) t, so a positive theta corrects a ball left of the path (d > 0).
// "The ball" is the scene's object being pushed (PushController::startPush; object 0 at first).
// As the paper's, the state machine knows nothing of the other objects and the obstacles.

#include <memory>

#include "ferro/mpc/ball_task.hpp"
#include "ferro/control/controller.hpp"
#include "ferro/model/scene.hpp"
#include "ferro/mpc/pid_baseline.hpp"
#include "ferro/mpc/push_controller.hpp"
#include "ferro/mpc/transport_settings.hpp"

namespace ferro::mpc {

/// The rule [theta, D] = f(d) for a push with semi-axes a > b: see PidTransportSettings.
struct PushDecision {
  double theta_rad = 0.0;
  /// Lateral offset of the droplet's centre from the path, along n [m].
  double shift_m = 0.0;
};
PushDecision decidePush(double offset_m, double a_m, double b_m, const PidTransportSettings& settings);

/// The long axis for theta in the path frame (t, n).
Vec2 pushAxis(double theta_rad, const Vec2& tangent);

class PidTransport final : public PushController {
 public:
  enum class State { kApproach, kAdjust, kPush, kDone };

  /// The map must outlive the controller; the scene is copied (the objects' sizes). Pushes
  /// object 0 along `path` until startPush. Throws std::invalid_argument for settings that
  /// cannot work (see BallTask, PidBaseline), a scene without objects or with more than
  /// kMaxObjects.
  PidTransport(const Rig& rig, const FieldMap& controller_map, const Scene& scene,
               std::shared_ptr<const control::Path> path, const PidSettings& pid, const TransportSettings& settings);

  const control::Command& step(const Estimate& estimate, double t_s) override;
  /// Starts the current push again (its object and path) from state A; the PID's own state too.
  void reset() override;
  std::string name() const override { return "pid"; }
  /// The PID keeps its state: the droplet stays under control through the switch.
  void startPush(std::shared_ptr<const control::Path> path, int object, double done_tolerance_m) override;

  State state() const { return state_; }
  /// Times state A was entered in the current push: 1 for the first approach, more after
  /// detachments.
  int approaches() const override { return approaches_; }
  const PushDecision& decision() const { return decision_; }
  const BallTask& task() const override { return task_; }

 private:
  void enter(State state, double t_s);
  /// The droplet's centre that leaves `gap` between the footprint for the decision and the ball.
  Vec2 holdPoint(double gap_m) const;

  Rig rig_;
  Scene scene_;
  TransportSettings settings_;
  BallTask task_;
  PidBaseline pid_;
  State state_ = State::kApproach;
  bool started_ = false;
  int approaches_ = 0;
  double entered_s_ = 0.0;
  double last_t_s_ = 0.0;
  PushDecision decision_;
  /// The push of state C: from where, along which direction, how far.
  Vec2 push_start_ = Vec2::Zero();
  Vec2 push_direction_ = Vec2::UnitX();
  double push_length_m_ = 0.0;
  Vec2 carrot_ = Vec2::Zero();
  Vec2 axis_ = Vec2::UnitY();
  control::Command command_;
};

const char* toString(PidTransport::State state);
/// The state as the paper's phase, for the commands it gives (Command::phase).
control::TaskPhase phaseOf(PidTransport::State state);

}  // namespace ferro::mpc
