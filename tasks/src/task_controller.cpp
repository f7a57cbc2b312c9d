#include "ferro/tasks/task_controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

namespace ferro::tasks {
namespace {

/// Once stuck, the task looks again this often for something that has become possible (an
/// object back in view, one moved out of the way) [s].
constexpr double kStuckRetryS = 1.0;
/// A droplet less stretched than this is held round; a held shape stays this far below the
/// rig's largest aspect ratio (the controllers refuse to be asked for it).
constexpr double kRoundSigma = 1.05;
/// A push or a sweep that brought its object this much nearer its goal made progress [m]: as
/// much as a knock, so that an object pushed about on the spot does not count as progress.
constexpr double kProgressM = 0.5e-3;
constexpr double kSigmaMargin = 0.05;

control::ReferenceFollower* followerOf(control::Controller* mover) {
  auto* follower = dynamic_cast<control::ReferenceFollower*>(mover);
  if (follower == nullptr) {
    throw std::invalid_argument("TaskController: the tracking controller cannot be given a new reference");
  }
  return follower;
}

}  // namespace

const char* toString(TaskController::Status status) {
  switch (status) {
    case TaskController::Status::kRunning:
      return "running";
    case TaskController::Status::kWaiting:
      return "waiting";
    case TaskController::Status::kSettling:
      return "settling";
    case TaskController::Status::kDone:
      return "done";
    case TaskController::Status::kStuck:
      return "stuck";
  }
  return "unknown";
}

const char* toString(TaskController::StepEnd how) {
  switch (how) {
    case TaskController::StepEnd::kDone:
      return "done";
    case TaskController::StepEnd::kKnocked:
      return "knocked";
    case TaskController::StepEnd::kLate:
      return "late";
    case TaskController::StepEnd::kLostGrip:
      return "lost grip";
    case TaskController::StepEnd::kStalled:
      return "stalled";
    case TaskController::StepEnd::kLost:
      return "lost";
  }
  return "unknown";
}

TaskController::TaskController(const Rig& rig, const Scene& scene, const ManipulationTask& task,
                               const TaskSettings& settings, std::unique_ptr<mpc::PushController> push,
                               std::unique_ptr<control::Controller> mover)
    : rig_(rig),
      scene_(scene),
      goals_(scene_, task),
      settings_(settings),
      planner_(rig_, scene_, goals_, settings_),
      push_(std::move(push)),
      mover_(std::move(mover)),
      follower_(mover_ ? followerOf(mover_.get()) : nullptr) {
  if (!push_ || !mover_) throw std::invalid_argument("TaskController: both controllers are needed");
  if (settings.max_attempts < 1 || settings.max_approaches < 1 || settings.max_steps < 1 ||
      !(settings.step_time_factor >= 1.0) || !(settings.step_extra_s >= 0.0) || !(settings.lost_wait_s >= 0.0) ||
      !(settings.knock_distance_m > 0.0) || !(settings.arrive_tolerance_m > 0.0) ||
      !(settings.settle_speed_m_s > 0.0) || !(settings.settle_wait_s >= 0.0) || !(settings.push_stall_s > 0.0) ||
      !(settings.push_stall_progress_m > 0.0) || !(settings.arrange_aim_limit_m >= 0.0)) {
    throw std::invalid_argument("TaskController: settings that cannot work");
  }
  active_ = mover_.get();
  ended_.reserve(static_cast<size_t>(settings.max_steps));
  aim_.fill(Vec2::Zero());
}

void TaskController::reset() {
  push_->reset();
  mover_->reset();
  active_ = mover_.get();
  status_ = Status::kRunning;
  failure_.clear();
  started_ = false;
  holding_ = false;
  plan_.clear();
  next_ = 0;
  stepping_ = false;
  steps_started_ = 0;
  lost_since_s_ = -1.0;
  attempts_.fill(0);
  aim_.fill(Vec2::Zero());
  aim_pending_ = -1;
  left_goal_.fill(0);
  placed_.fill(false);
  ended_.clear();
}

void TaskController::takeOutCoil(int coil) {
  push_->takeOutCoil(coil);
  mover_->takeOutCoil(coil);
}

const TaskStep* TaskController::currentStep() const { return stepping_ ? &plan_[next_] : nullptr; }

unsigned TaskController::activeObjects() const { return stepping_ ? plan_[next_].objects : 0u; }

void TaskController::updateAim() {
  if (aim_pending_ < 0) return;
  const std::size_t k = static_cast<size_t>(aim_pending_);
  aim_pending_ = -1;
  if (!seen_[k]) return;
  const Vec2 shortfall = goals_.task().targets[static_cast<size_t>(goals_.targetOf(static_cast<int>(k)))].to - at_[k];
  // A push that got nowhere near (lost its grip, ran out of time) says nothing about the floor.
  if (shortfall.norm() > settings_.arrange_aim_limit_m) return;
  // An object carried past its target is pushed back from the other side, where what stopped
  // it short (or carried it on) acts the other way: aiming further back by the miss would grow
  // it push by push (the paper's state machine, which overshoots, placed one object of four so on two seeds).
  if (shortfall.dot(aim_push_direction_) < 0.0) {
    aim_[k].setZero();
    return;
  }
  const Vec2 aim = aim_[k] + shortfall;
  aim_[k] = aim.norm() > settings_.arrange_aim_limit_m ? Vec2(aim.normalized() * settings_.arrange_aim_limit_m) : aim;
}

void TaskController::countLeftGoals() {
  for (int i = 0; i < goals_.objectCount(); ++i) {
    const std::size_t k = static_cast<size_t>(i);
    if (!placed_[k] || !seen_[k] || goals_.inGoal(i, at_)) continue;
    placed_[k] = false;
    // Moved less than a knock: it rolled (a knock is another step's doing).
    if ((at_[k] - placed_at_[k]).norm() < settings_.knock_distance_m) ++left_goal_[k];
  }
}

void TaskController::observe(const Estimate& estimate) {
  for (int i = 0; i < goals_.objectCount(); ++i) {
    const ObjectEstimate& object = estimate.objects[static_cast<size_t>(i)];
    at_[static_cast<size_t>(i)] = object.position;
    seen_[static_cast<size_t>(i)] = object.tracked && !object.lost;
  }
}

control::DeformationSpec TaskController::currentShape(const Estimate& estimate) const {
  control::DeformationSpec shape;
  if (estimate.droplet_sigma < kRoundSigma) return shape;
  shape.mode = control::DeformationMode::kFixed;
  shape.sigma = std::min(estimate.droplet_sigma, rig_.deformation.sigma_max - kSigmaMargin);
  shape.angle_rad = std::atan2(estimate.droplet_axis.y(), estimate.droplet_axis.x());
  return shape;
}

void TaskController::hold(const Estimate& estimate, double) {
  stepping_ = false;
  // A droplet already held stays held as it was: a stuck task plans again every second, and
  // holding the shape the estimate shows anew each time ratchets it — the plant's droplet ends a
  // little longer than the shape asked for, the next hold asks for that — and forgets the
  // controller's integrators (in the arrange of four, sigma 2 grew to 3 in 50 s and the
  // droplet's tip pushed a placed neighbour off its target).
  if (holding_) return;
  holding_ = true;
  // Kept as it is: turning or relaxing beside an object would push it.
  follower_->follow(control::Reference(control::makeStationary(estimate.droplet_position), currentShape(estimate)));
  active_ = mover_.get();
}

TaskStep TaskController::backOff(const TaskStep& done, const Estimate& estimate, bool gave_up) const {
  TaskStep back;
  back.kind = StepKind::kBackOff;
  back.objects = done.objects;
  back.object = done.object;
  const control::DeformationSpec shape = currentShape(estimate);
  back.sigma = shape.mode == control::DeformationMode::kFixed ? shape.sigma : 1.0;
  back.axis_rad = shape.angle_rad;
  const Vec2& at = estimate.droplet_position;
  const Vec2 last = done.points.back() - done.points[done.points.size() - 2];
  if (done.kind == StepKind::kSweep) {
    back.points = {at, done.points.front()};
  } else {
    // A push given up may have left the droplet anywhere round its object (approaching again,
    // beside it): back along the path could be into it.
    const Vec2 from_object = at - at_[static_cast<size_t>(done.object)];
    const Vec2 away = gave_up && from_object.norm() > 0.0 ? from_object.normalized() : Vec2(-last.normalized());
    // Straight back may end beside another object, which the droplet relaxing to round as the
    // next route begins would knock (7 of the 16 knocks of the sort of eight over seeds 1-6 came
    // in the first 0.6 s of such a route).
    back.points = {at, planner_.backOffEnd(at, away, settings_.back_off_m, at_, seen_)};
  }
  back.planned_s = (back.points.back() - at).norm() / settings_.route_speed_m_s;
  return back;
}

void TaskController::replan(const Estimate& estimate, double t_s) {
  stepping_ = false;
  planned_at_ = at_;
  planned_seen_ = seen_;
  step_start_s_ = t_s;
  if (steps_started_ >= settings_.max_steps) {
    status_ = Status::kStuck;
    failure_ = fmt::format("gave up after {} steps", steps_started_);
    hold(estimate, t_s);
    return;
  }
  updateAim();
  countLeftGoals();
  Plan plan = planner_.plan(estimate.droplet_position, at_, seen_, attempts_, aim_);
  switch (plan.status) {
    case Plan::Status::kDone:
      status_ = Status::kDone;
      failure_.clear();
      hold(estimate, t_s);
      return;
    case Plan::Status::kStuck:
      status_ = Status::kStuck;
      failure_ = std::move(plan.reason);
      // An object given up that kept leaving its goal after pushes that ended in it: no push
      // can help where the floor does not hold it (docs/tasks.md, "Where no push can help").
      for (int i = 0; i < goals_.objectCount(); ++i) {
        const std::size_t k = static_cast<size_t>(i);
        if (attempts_[k] < settings_.max_attempts || left_goal_[k] < 2) continue;
        failure_ += fmt::format(
            "; object {} left its goal after {} pushes that ended in it: the floor there does "
            "not hold it",
            scene_.objects[k].id, left_goal_[k]);
      }
      hold(estimate, t_s);
      return;
    case Plan::Status::kSteps:
      status_ = Status::kRunning;
      failure_.clear();
      plan_ = std::move(plan.steps);
      next_ = 0;
      startStep(estimate, t_s);
      return;
  }
}

void TaskController::startStep(const Estimate&, double t_s) {
  const TaskStep& step = plan_[next_];
  stepping_ = true;
  holding_ = false;
  ++steps_started_;
  step_start_s_ = t_s;
  if (step.kind == StepKind::kPush) {
    push_best_m_ = std::numeric_limits<double>::infinity();
    push_stall_since_s_ = t_s;
    push_->startPush(control::makePolyline(step.points, goals_.task().speed_m_s, false), step.object,
                     std::min(step.done_tolerance_m, push_->task().settings().done_tolerance_m));
    active_ = push_.get();
    return;
  }
  control::DeformationSpec shape;
  if (step.sigma > 1.0) {
    shape.mode = control::DeformationMode::kFixed;
    shape.sigma = step.sigma;
    shape.angle_rad = step.axis_rad;
  }
  const double speed = step.kind == StepKind::kSweep ? goals_.task().speed_m_s : settings_.route_speed_m_s;
  if ((step.points.back() - step.points.front()).norm() > 0.0) {
    follower_->follow(
        control::Reference(control::delayPath(control::makePolyline(step.points, speed, false), t_s), shape));
  } else {
    follower_->follow(control::Reference(control::makeStationary(step.points.front()), shape));
  }
  active_ = mover_.get();
}

bool TaskController::stepFinished(const Estimate& estimate, double t_s) const {
  const TaskStep& step = plan_[next_];
  if (step.kind == StepKind::kPush) return push_->task().done();
  return t_s - step_start_s_ >= step.planned_s &&
         (estimate.droplet_position - step.points.back()).norm() <= settings_.arrive_tolerance_m;
}

bool TaskController::pushStalled(double t_s) {
  const TaskStep& step = plan_[next_];
  // Nearness to the push's end, not progress along its path: an arrange's push converges on
  // its end sideways too, and judged by progress alone it ended pushes as soon as their object
  // was inside the tolerance (the arrange of four then completed on one seed of three, not two).
  const double distance = (at_[static_cast<size_t>(step.object)] - step.points.back()).norm();
  // Only time in contact counts (pushing, or the paper's state machine adjusting the object's
  // offset): an approach leaves the object where it is by design. The phase is the push
  // controller's of the last cycle.
  const bool contact = command_.phase == control::TaskPhase::kPush || command_.phase == control::TaskPhase::kAdjust;
  if (!contact || distance < push_best_m_ - settings_.push_stall_progress_m) {
    push_best_m_ = std::min(push_best_m_, distance);
    push_stall_since_s_ = t_s;
    return false;
  }
  return t_s - push_stall_since_s_ > settings_.push_stall_s;
}

bool TaskController::knocked(const Estimate&) const {
  const unsigned working = activeObjects();
  for (int i = 0; i < goals_.objectCount(); ++i) {
    const std::size_t k = static_cast<size_t>(i);
    if ((working >> i) & 1u || !planned_seen_[k] || !seen_[k]) continue;
    if ((at_[k] - planned_at_[k]).norm() > settings_.knock_distance_m) return true;
  }
  return false;
}

bool TaskController::workLost(const Estimate&) const {
  unsigned working = activeObjects();
  // A route leads to the object of the step after it.
  if (stepping_ && plan_[next_].kind == StepKind::kRoute && next_ + 1 < plan_.size()) {
    working |= plan_[next_ + 1].objects;
  }
  for (int i = 0; i < goals_.objectCount(); ++i) {
    if ((working >> i) & 1u && !seen_[static_cast<size_t>(i)]) return true;
  }
  return false;
}

void TaskController::countAttempt() {
  const TaskStep& step = plan_[next_];
  // A route serves the step after it: its failure counts against that step's object.
  const int object = step.kind == StepKind::kRoute && next_ + 1 < plan_.size() ? plan_[next_ + 1].object : step.object;
  for (int i = 0; i < goals_.objectCount(); ++i) {
    if (((step.objects >> i) & 1u) || i == object) ++attempts_[static_cast<size_t>(i)];
  }
}

bool TaskController::settled(const Estimate& estimate) const {
  for (int i = 0; i < goals_.objectCount(); ++i) {
    const ObjectEstimate& object = estimate.objects[static_cast<size_t>(i)];
    if (seen_[static_cast<size_t>(i)] && object.velocity.norm() > settings_.settle_speed_m_s) return false;
  }
  return true;
}

void TaskController::endStep(double t_s, StepEnd how) {
  const TaskStep& step = plan_[next_];
  if (ended_.size() < static_cast<size_t>(settings_.max_steps)) {
    ended_.push_back({steps_started_, step.kind, step.object, t_s, how});
  }
}

void TaskController::nextStep(const Estimate& estimate, double t_s, StepEnd how) {
  endStep(t_s, how);
  const bool failed = how != StepEnd::kDone;
  const TaskStep& step = plan_[next_];
  const bool work = step.kind == StepKind::kPush || step.kind == StepKind::kSweep;
  // A push that brought its object nearer its goal made progress (a side push, one of several
  // towards a far pile): it does not count against it, or an object pushed in short steps would
  // be given up on its way. Nor does a step that prepares and did what it was for: an object
  // moved aside for others is no nearer its own goal. max_steps bounds a task that keeps making
  // such progress and losing it.
  const bool progress = work && !failed && step.object >= 0 && madeProgress(step, goals_, planned_at_, at_, kProgressM);
  if ((work && !progress) || failed) countAttempt();
  // A push that delivered as far as it could: where it left its object tells the next plans
  // whether the floor holds it there and, in an arrange, how far past the target to aim.
  if (step.kind == StepKind::kPush && (how == StepEnd::kDone || how == StepEnd::kStalled)) {
    const std::size_t k = static_cast<size_t>(step.object);
    placed_[k] = goals_.inGoal(step.object, at_);
    placed_at_[k] = at_[k];
    if (goals_.task().kind == ManipulationKind::kArrange) {
      aim_pending_ = step.object;
      aim_push_direction_ = (step.points.back() - step.points[step.points.size() - 2]).normalized();
    }
  }
  if (!failed && step.kind == StepKind::kRoute && next_ + 1 < plan_.size()) {
    ++next_;
    startStep(estimate, t_s);
    return;
  }
  // A push given up in contact leaves the droplet touching its object: the next plan's route
  // would start by rolling it aside (the arrange of four knocked a placed ball 0.9 mm so).
  const bool touching = step.kind == StepKind::kPush && step.object >= 0 &&
                        (estimate.droplet_position - at_[static_cast<size_t>(step.object)]).norm() <
                            goals_.radius(step.object) + rig_.droplet.footprint_radius_m + settings_.back_off_m;
  if ((!failed && work) || (failed && touching)) {
    plan_ = {backOff(step, estimate, failed)};
    next_ = 0;
    startStep(estimate, t_s);
    return;
  }
  replan(estimate, t_s);
}

const control::Command& TaskController::step(const Estimate& estimate, double t_s) {
  observe(estimate);
  if (!started_) {
    started_ = true;
    replan(estimate, t_s);
  } else {
    switch (status_) {
      case Status::kRunning: {
        if (workLost(estimate)) {
          endStep(t_s, StepEnd::kLost);
          status_ = Status::kWaiting;
          lost_since_s_ = t_s;
          hold(estimate, t_s);
          break;
        }
        if (knocked(estimate)) {
          // A knock in a push or a sweep counts against its work; one while the droplet only
          // moved between them does not. Planned again once the objects have come to rest:
          // planned among objects still sliding, the next step would see them knocked at once.
          endStep(t_s, StepEnd::kKnocked);
          const StepKind kind = plan_[next_].kind;
          if (kind == StepKind::kPush || kind == StepKind::kSweep) countAttempt();
          status_ = Status::kSettling;
          settle_since_s_ = t_s;
          hold(estimate, t_s);
          break;
        }
        if (stepFinished(estimate, t_s)) {
          nextStep(estimate, t_s, StepEnd::kDone);
          break;
        }
        if (plan_[next_].kind == StepKind::kPush && pushStalled(t_s)) {
          nextStep(estimate, t_s, goals_.inGoal(plan_[next_].object, at_) ? StepEnd::kDone : StepEnd::kStalled);
          break;
        }
        const TaskStep& step = plan_[next_];
        const bool late = t_s - step_start_s_ > step.planned_s * settings_.step_time_factor + settings_.step_extra_s;
        const bool lost_grip = step.kind == StepKind::kPush && push_->approaches() > settings_.max_approaches;
        if (late || lost_grip) nextStep(estimate, t_s, late ? StepEnd::kLate : StepEnd::kLostGrip);
        break;
      }
      case Status::kWaiting: {
        bool all_back = true;
        for (int i = 0; i < goals_.objectCount(); ++i) {
          all_back = all_back && (!planned_seen_[static_cast<size_t>(i)] || seen_[static_cast<size_t>(i)]);
        }
        if (all_back || t_s - lost_since_s_ > settings_.lost_wait_s) replan(estimate, t_s);
        break;
      }
      case Status::kSettling:
        if (settled(estimate) || t_s - settle_since_s_ > settings_.settle_wait_s) replan(estimate, t_s);
        break;
      case Status::kDone:
        // An object knocked out of its goal after the end is put back.
        if (!goals_.complete(at_)) replan(estimate, t_s);
        break;
      case Status::kStuck:
        if (t_s - step_start_s_ >= kStuckRetryS) replan(estimate, t_s);
        break;
    }
  }
  command_ = active_->step(estimate, t_s);
  const TaskStep* step = currentStep();
  if (status_ == Status::kDone) {
    command_.phase = control::TaskPhase::kDone;
  } else if (step == nullptr) {
    command_.phase = control::TaskPhase::kNone;
  } else if (step->kind == StepKind::kRoute) {
    command_.phase = control::TaskPhase::kApproach;
  } else if (step->kind == StepKind::kSweep) {
    command_.phase = control::TaskPhase::kPush;
  } else if (step->kind == StepKind::kBackOff) {
    command_.phase = control::TaskPhase::kDone;
  }
  return command_;
}

}  // namespace ferro::tasks
