#pragma once
// The task layer's controller (issue 15): a manipulation task run as a sequence of planned steps
// (TaskPlanner) by two controllers built once — a push controller (the transport NMPC or the
// paper's state machine) for pushes, and a tracking controller (the tracking NMPC or the
// paper's PID) for the droplet's routes and sweeps — watched every cycle and planned again
// when a step ends, fails, stalls or runs out of time, when an object nobody works on is knocked, or
// when an object worked on is lost (the droplet holds still meanwhile; after a knock, until
// the objects have come to rest). After each push or
// sweep, and after a push given up in contact, the droplet backs off, keeping its shape and
// turning clear of the other objects, before the next plan; an arrange's next push of an object
// aims past its target by what the last fell short. A push or sweep that fails, or that brings
// its object no nearer its goal, costs the object an attempt — one that only prepares a later
// push (TaskStep::prepares) only when it fails. Planning happens inside
// the cycle in which a step ends: a plan costs about a millisecond on the grid of the route
// planner (bench/micro: BM_TaskPlan), within the cycle's margin; steady cycles allocate
// nothing, a new step allocates its path.

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "ferro/control/controller.hpp"
#include "ferro/control/reference_follower.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/model/scene.hpp"
#include "ferro/mpc/push_controller.hpp"
#include "ferro/tasks/task_goals.hpp"
#include "ferro/tasks/task_planner.hpp"
#include "ferro/tasks/task_settings.hpp"

namespace ferro::tasks {

class TaskController final : public control::Controller {
 public:
  /// How a step ended: it did what it was for; an object no step worked on moved (knocked); it
  /// ran out of time (late); its push had to approach too often (lost grip); its push, in
  /// contact, stopped moving its object short of the goal (stalled); an object it works on left
  /// the view (lost).
  enum class StepEnd { kDone, kKnocked, kLate, kLostGrip, kStalled, kLost };
  struct EndedStep {
    int number = 0;
    StepKind kind = StepKind::kRoute;
    /// The step's object (-1 for none).
    int object = -1;
    double end_s = 0.0;
    StepEnd how = StepEnd::kDone;
  };

  /// kWaiting: for an object worked on that is lost; kSettling: after a knock, for the objects
  /// to come to rest.
  enum class Status { kRunning, kWaiting, kSettling, kDone, kStuck };

  /// `mover` must also be a control::ReferenceFollower. Throws std::invalid_argument when it
  /// is not, for a null controller, or for a task or settings that cannot work (TaskGoals,
  /// TaskPlanner).
  TaskController(const Rig& rig, const Scene& scene, const ManipulationTask& task, const TaskSettings& settings,
                 std::unique_ptr<mpc::PushController> push, std::unique_ptr<control::Controller> mover);

  const control::Command& step(const Estimate& estimate, double t_s) override;
  void reset() override;
  void takeOutCoil(int coil) override;
  /// The family of the controllers it runs ("nmpc", "pid"): a study compares them by it.
  std::string name() const override { return push_->name(); }

  Status status() const { return status_; }
  /// Why the task cannot go on (kStuck), else empty.
  const std::string& failure() const { return failure_; }
  /// The step under way, null when none (waiting, done, stuck).
  const TaskStep* currentStep() const;
  /// Steps started so far; the current one's number.
  int stepsStarted() const { return steps_started_; }
  /// The steps counted against object i so far (max_attempts gives it up).
  int attempts(int object) const { return attempts_[static_cast<size_t>(object)]; }
  /// The objects the current step is meant to move, bit i for object i.
  unsigned activeObjects() const;
  /// Every step that has ended, in order (at most max_steps).
  const std::vector<EndedStep>& endedSteps() const { return ended_; }
  const TaskGoals& goals() const { return goals_; }

 private:
  /// Plans from this estimate and starts the plan's first step (or holds).
  void replan(const Estimate& estimate, double t_s);
  void startStep(const Estimate& estimate, double t_s);
  /// The droplet holds where it is, keeping its shape.
  void hold(const Estimate& estimate, double t_s);
  /// The estimated shape as a fixed deformation (none for a droplet about round).
  control::DeformationSpec currentShape(const Estimate& estimate) const;
  /// The back-off after `done` (a push or a sweep); after a push given up, straight away from
  /// its object.
  TaskStep backOff(const TaskStep& done, const Estimate& estimate, bool gave_up) const;
  /// The push under way has stalled (TaskSettings::push_stall_s); updates its progress.
  bool pushStalled(double t_s);
  /// The current step's work counts against its objects (a route's, against the next step's).
  void countAttempt();
  /// Every object in view moves slower than the settle speed.
  bool settled(const Estimate& estimate) const;
  /// The current step has ended `how`: recorded.
  void endStep(double t_s, StepEnd how);
  /// The current step is over (done or given up): the next of the plan, or a new plan.
  void nextStep(const Estimate& estimate, double t_s, StepEnd how);
  /// The current step has done what it was for.
  bool stepFinished(const Estimate& estimate, double t_s) const;
  /// An object nobody works on has moved since the plan was made.
  bool knocked(const Estimate& estimate) const;
  /// An object the current step works on, or its route leads to, is lost.
  bool workLost(const Estimate& estimate) const;
  void observe(const Estimate& estimate);
  /// Adds the shortfall of the push that has just ended to its object's aim.
  void updateAim();
  /// Counts the objects placed by their last push that have rolled out of their goals since.
  void countLeftGoals();

  Rig rig_;
  Scene scene_;
  TaskGoals goals_;
  TaskSettings settings_;
  TaskPlanner planner_;
  std::unique_ptr<mpc::PushController> push_;
  std::unique_ptr<control::Controller> mover_;
  control::ReferenceFollower* follower_;
  control::Controller* active_ = nullptr;

  Status status_ = Status::kRunning;
  std::string failure_;
  bool started_ = false;
  std::vector<TaskStep> plan_;
  std::size_t next_ = 0;
  bool stepping_ = false;
  /// The droplet is held where a step ended (hold), not stepping.
  bool holding_ = false;
  int steps_started_ = 0;
  double step_start_s_ = 0.0;
  double lost_since_s_ = -1.0;
  double settle_since_s_ = -1.0;
  /// The push's object's least distance to the push's end so far, and since when it has been in
  /// contact without coming nearer by push_stall_progress_m.
  double push_best_m_ = 0.0;
  double push_stall_since_s_ = 0.0;
  ObjectPositions at_{};
  std::array<bool, kMaxObjects> seen_{};
  ObjectPositions planned_at_{};
  std::array<bool, kMaxObjects> planned_seen_{};
  std::array<int, kMaxObjects> attempts_{};
  /// An arrange's aim past each object's target (TaskSettings::arrange_aim_limit_m), and the
  /// object whose push has just ended (-1: none), whose shortfall the next plan adds to it, with
  /// that push's last direction.
  ObjectPositions aim_{};
  int aim_pending_ = -1;
  Vec2 aim_push_direction_ = Vec2::Zero();
  /// Each object's last push ended with it in its goal, there; the times it was seen out of its
  /// goal since, moved less than a knock (it rolled off).
  std::array<bool, kMaxObjects> placed_{};
  ObjectPositions placed_at_{};
  std::array<int, kMaxObjects> left_goal_{};
  std::vector<EndedStep> ended_;
  control::Command command_;
};

const char* toString(TaskController::Status status);
const char* toString(TaskController::StepEnd how);

}  // namespace ferro::tasks
