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
// detaches (BallTask::detached). Real time as the tracking NMPC: budget, warm start, fallback.

#include <memory>
#include <string>
#include <vector>

#include "ferro/model/actuation.hpp"
#include "ferro/model/contact.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/mpc/ball_task.hpp"
#include "ferro/mpc/controller.hpp"
#include "ferro/mpc/latency_predictor.hpp"
#include "ferro/mpc/nmpc_settings.hpp"
#include "ferro/mpc/transport_problem.hpp"
#include "ferro/mpc/transport_settings.hpp"

namespace ferro::mpc {

class RealTimeShooting;

class TransportNmpc final : public Controller {
 public:
  enum class Mode { kApproach, kPush, kDone };

  /// The map must outlive the controller. `nmpc` gives the grid and the real-time limits (its
  /// tracking weights are not used). Throws std::invalid_argument for settings that cannot work.
  TransportNmpc(const Rig& rig, const FieldMap& controller_map, std::shared_ptr<const Path> path,
                const NmpcSettings& nmpc, const TransportSettings& transport);
  ~TransportNmpc() override;

  const Command& step(const Estimate& estimate, double t_s) override;
  void reset() override;
  std::string name() const override { return "nmpc"; }

  Mode mode() const { return mode_; }
  /// Times the approach was entered: 1 for the first, more after detachments.
  int approaches() const { return approaches_; }
  int fallbacks() const;
  const BallTask& task() const { return task_; }
  const TransportProblem& problem() const { return problem_; }
  /// The last accepted plan's predicted ball positions (x_0 first) [m].
  const std::vector<Vec2>& predictedBall() const { return predicted_ball_; }

  /// Testing hooks: make the next solve fail in its evaluations, or give it no time at all.
  void failNextSolve();
  void timeOutNextSolve() { zero_budget_next_ = true; }

 private:
  void enter(Mode mode);
  /// The mode and the references' progress for this cycle.
  void supervise(double dt_s);
  /// The mode's transitions, and the approach's carrot.
  void switchMode(double dt_s);
  void fillCost();
  void coldGuess(const Vec2& droplet);
  void safeStop();

  Rig rig_;
  NmpcSettings nmpc_;
  TransportSettings settings_;
  BallTask task_;
  Actuation actuation_;
  TransportProblem problem_;
  LatencyPredictor predictor_;
  std::unique_ptr<RealTimeShooting> solver_;
  std::vector<double> node_offsets_s_;
  Mode mode_ = Mode::kApproach;
  bool started_ = false;
  int approaches_ = 0;
  double last_t_s_ = 0.0;
  Vec2 carrot_ = Vec2::Zero();
  /// Arc length of the ball's reference at this cycle (see reference_window_m).
  double reference_s_m_ = 0.0;
  Currents last_sent_ = Currents::Zero();
  bool zero_budget_next_ = false;
  double push_field_t_ = 0.0;
  Command command_;
  std::vector<Vec2> predicted_ball_;
  FieldJet jet_;
};

const char* toString(TransportNmpc::Mode mode);

}  // namespace ferro::mpc
