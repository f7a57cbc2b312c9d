// The task layer in closed loop on the plant (the controllers see the plant's true state; the
// camera and estimator have their own tests): a knocked object is planned for again, a lost
// one is waited for, and a task that cannot be done ends stuck with its reason, never hanging.

#include <gtest/gtest.h>

#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/plant.hpp"
#include "ferro/control/reference_follower.hpp"
#include "ferro/mpc/pid_baseline.hpp"
#include "ferro/mpc/pid_transport.hpp"
#include "ferro/tasks/task_controller.hpp"
#include "tasks/task_scenes.hpp"

namespace ferro::tasks {
namespace {

using test::mm;

/// A tracking controller that counts the references it is given.
class CountingMover final : public control::Controller, public control::ReferenceFollower {
 public:
  explicit CountingMover(std::unique_ptr<mpc::PidBaseline> pid) : pid_(std::move(pid)) {}
  const control::Command& step(const Estimate& estimate, double t_s) override { return pid_->step(estimate, t_s); }
  void reset() override { pid_->reset(); }
  std::string name() const override { return pid_->name(); }
  void follow(control::Reference reference) override {
    ++follows;
    pid_->follow(std::move(reference));
  }
  int follows = 0;

 private:
  std::unique_ptr<mpc::PidBaseline> pid_;
};

struct TaskLoop {
  Rig rig = loadRig("paper");
  MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  PlantSettings plant_settings;
  Scene scene;
  ManipulationTask task;
  TaskSettings settings;

  /// One 2 mm red ball, r1, to be arranged at `target`.
  void arrangeOneBall(const Vec2& target) {
    scene.objects = {test::object(rig, "r1", ObjectColour::kRed, 2.0)};
    task.kind = ManipulationKind::kArrange;
    task.targets = {{0, target}};
  }

  /// `counted`, when given, is set to the tracking controller, which counts its references.
  std::unique_ptr<TaskController> pidTask(const Vec2& droplet, CountingMover** counted = nullptr) const {
    const mpc::TransportSettings transport;
    const mpc::PidSettings pid = mpc::paperPidSettings(rig, mpc::PidTuning());
    auto push = std::make_unique<mpc::PidTransport>(rig, map, scene, control::makeLine(mm(0, 0), mm(2, 0), 2e-3), pid,
                                                    transport);
    auto mover = std::make_unique<CountingMover>(std::make_unique<mpc::PidBaseline>(
        rig, map, control::Reference(control::makeStationary(droplet), control::DeformationSpec()), pid));
    if (counted != nullptr) *counted = mover.get();
    return std::make_unique<TaskController>(rig, scene, task, settings, std::move(push), std::move(mover));
  }

  Plant makePlant(const Vec2& droplet, const std::vector<Vec2>& objects) const {
    PlantState initial;
    initial.droplet_position = droplet;
    initial.object_count = static_cast<int>(objects.size());
    for (std::size_t i = 0; i < objects.size(); ++i) initial.objects[i].position = objects[i];
    initial.has_ball = true;
    initial.ball_position = objects.front();
    return Plant(rig, plant_settings, initial, scene);
  }

  /// Runs until `until` says so or `duration_s`; `hook` may change the plant before each cycle.
  void run(Plant& plant, TaskController& controller, double duration_s, const std::function<bool()>& until,
           const std::function<void(Plant&)>& hook = {}) const {
    while (plant.state().t_s < duration_s && !until()) {
      if (hook) hook(plant);
      const PlantState& s = plant.state();
      const control::Command& c = controller.step(exactEstimate(s), s.t_s);
      ASSERT_LE(c.currents.cwiseAbs().maxCoeff(), rig.coils.max_current_a + 1e-12);
      plant.step(c.currents, rig.cycle_s);
    }
  }
};

TEST(TaskLoopTest, AnObjectKnockedOutOfItsPlaceIsPushedBack) {
  TaskLoop loop;
  loop.arrangeOneBall(mm(6, 0));
  std::unique_ptr<TaskController> controller = loop.pidTask(mm(-10, 0));
  Plant plant = loop.makePlant(mm(-10, 0), {mm(0, 0)});
  const auto done = [&] { return controller->status() == TaskController::Status::kDone; };
  loop.run(plant, *controller, 60.0, done);
  ASSERT_EQ(controller->status(), TaskController::Status::kDone) << controller->failure();
  // The push that delivered it made progress: it did not count against it.
  EXPECT_EQ(controller->attempts(0), 0);
  const int steps_before = controller->stepsStarted();
  // Knocked 4 mm aside once it is there.
  PlantState moved = plant.state();
  moved.objects[0].position += mm(0, 4);
  moved.ball_position = moved.objects[0].position;
  plant = Plant(loop.rig, loop.plant_settings, moved, loop.scene);
  const double knocked_at = plant.state().t_s;
  loop.run(plant, *controller, knocked_at + 2.0, [] { return false; });
  EXPECT_GT(controller->stepsStarted(), steps_before);
  loop.run(plant, *controller, knocked_at + 60.0, done);
  EXPECT_EQ(controller->status(), TaskController::Status::kDone) << controller->failure();
  EXPECT_LT((plant.state().objects[0].position - mm(6, 0)).norm(), loop.task.tolerance_m);
}

TEST(TaskLoopTest, AnObjectTheDropletCannotReachEndsStuckWithTheReasonAndTheDropletHeldStill) {
  TaskLoop loop;
  loop.scene.objects = {test::object(loop.rig, "r1", ObjectColour::kRed, 2.0)};
  // The object sits in a closed box of walls.
  loop.scene.obstacles = {test::wall(mm(-3, -3), mm(3, -3), 1.0), test::wall(mm(3, -3), mm(3, 3), 1.0),
                          test::wall(mm(3, 3), mm(-3, 3), 1.0), test::wall(mm(-3, 3), mm(-3, -3), 1.0)};
  loop.task.kind = ManipulationKind::kArrange;
  loop.task.targets = {{0, mm(10, 0)}};
  CountingMover* mover = nullptr;
  std::unique_ptr<TaskController> controller = loop.pidTask(mm(-12, 0), &mover);
  Plant plant = loop.makePlant(mm(-12, 0), {mm(0, 0)});
  loop.run(plant, *controller, 5.0, [] { return false; });
  EXPECT_EQ(controller->status(), TaskController::Status::kStuck);
  EXPECT_NE(controller->failure().find("r1"), std::string::npos) << controller->failure();
  EXPECT_LT((plant.state().droplet_position - mm(-12, 0)).norm(), 1e-3);
  EXPECT_EQ(controller->currentStep(), nullptr);
  // Planned again every second, still stuck, the droplet stays held as it was: not given its
  // shape anew from the estimate (that ratchets a stretched droplet longer), nor its
  // controller's integrators reset.
  const int follows = mover->follows;
  loop.run(plant, *controller, 15.0, [] { return false; });
  EXPECT_EQ(controller->status(), TaskController::Status::kStuck);
  EXPECT_EQ(mover->follows, follows);
}

TEST(TaskLoopTest, ALostObjectIsWaitedForWithTheDropletHeld) {
  TaskLoop loop;
  loop.arrangeOneBall(mm(6, 0));
  std::unique_ptr<TaskController> controller = loop.pidTask(mm(-10, 0));
  Plant plant = loop.makePlant(mm(-10, 0), {mm(0, 0)});
  // The first step starts with the object in view.
  const PlantState& s0 = plant.state();
  controller->step(exactEstimate(s0), s0.t_s);
  ASSERT_NE(controller->currentStep(), nullptr);
  Estimate lost = exactEstimate(plant.state());
  lost.objects[0].lost = true;
  controller->step(lost, 0.02);
  EXPECT_EQ(controller->status(), TaskController::Status::kWaiting);
  ASSERT_FALSE(controller->endedSteps().empty());
  EXPECT_EQ(controller->endedSteps().back().how, TaskController::StepEnd::kLost);
  EXPECT_EQ(controller->currentStep(), nullptr);
  // Seen again: planned afresh.
  controller->step(exactEstimate(plant.state()), 0.04);
  EXPECT_EQ(controller->status(), TaskController::Status::kRunning);
  EXPECT_NE(controller->currentStep(), nullptr);
}

TEST(TaskLoopTest, AKnockedObjectIsLetComeToRestBeforeThePlanIsMadeAgain) {
  TaskLoop loop;
  loop.scene.objects = {test::object(loop.rig, "r1", ObjectColour::kRed, 2.0),
                        test::object(loop.rig, "g1", ObjectColour::kGreen, 2.0)};
  loop.task.kind = ManipulationKind::kArrange;
  loop.task.targets = {{0, mm(6, 0)}};
  std::unique_ptr<TaskController> controller = loop.pidTask(mm(-10, 0));
  Plant plant = loop.makePlant(mm(-10, 0), {mm(0, 0), mm(0, 10)});
  const PlantState& s0 = plant.state();
  controller->step(exactEstimate(s0), s0.t_s);
  ASSERT_NE(controller->currentStep(), nullptr);
  // g1, which no step works on, is knocked and still slides.
  Estimate sliding = exactEstimate(plant.state());
  sliding.objects[1].position += mm(1, 0);
  sliding.objects[1].velocity = mm(2, 0);
  controller->step(sliding, 0.02);
  EXPECT_EQ(controller->status(), TaskController::Status::kSettling);
  EXPECT_EQ(controller->currentStep(), nullptr);
  ASSERT_EQ(controller->endedSteps().size(), 1u);
  EXPECT_EQ(controller->endedSteps()[0].how, TaskController::StepEnd::kKnocked);
  EXPECT_EQ(controller->endedSteps()[0].end_s, 0.02);
  sliding.objects[1].position += mm(0.5, 0);
  controller->step(sliding, 0.04);
  EXPECT_EQ(controller->status(), TaskController::Status::kSettling);
  // At rest: planned afresh from where it lies.
  Estimate rest = sliding;
  rest.objects[1].velocity.setZero();
  controller->step(rest, 0.06);
  EXPECT_EQ(controller->status(), TaskController::Status::kRunning);
  ASSERT_NE(controller->currentStep(), nullptr);
  // One that never comes to rest is planned for after settle_wait_s.
  Estimate drifting = rest;
  drifting.objects[1].position += mm(1, 0);
  drifting.objects[1].velocity = mm(2, 0);
  controller->step(drifting, 0.08);
  ASSERT_EQ(controller->status(), TaskController::Status::kSettling);
  controller->step(drifting, 0.08 + loop.settings.settle_wait_s / 2);
  EXPECT_EQ(controller->status(), TaskController::Status::kSettling);
  controller->step(drifting, 0.08 + loop.settings.settle_wait_s + 0.02);
  EXPECT_EQ(controller->status(), TaskController::Status::kRunning);
}

/// The push steps that have ended, in order.
std::vector<TaskController::EndedStep> endedPushes(const TaskController& controller) {
  std::vector<TaskController::EndedStep> pushes;
  for (const TaskController::EndedStep& e : controller.endedSteps())
    if (e.kind == StepKind::kPush) pushes.push_back(e);
  return pushes;
}

TEST(TaskLoopTest, APushThatStallsWithItsObjectInItsGoalEndsDoneWithoutWaitingToBeLate) {
  TaskLoop loop;
  loop.arrangeOneBall(mm(6, 0));
  // 0.25 mm short of its target the ball sticks to the floor: inside the task's 0.3 mm, short
  // of where the push is done.
  Scene stuck = loop.scene;
  stuck.objects[0].friction_n = 1e-3;
  const auto stickShortOfTarget = [&](Plant& plant) {
    if (plant.state().objects[0].position.x() < 5.75e-3 || plant.scene().objects[0].friction_n == 1e-3) return;
    plant = Plant(loop.rig, loop.plant_settings, plant.state(), stuck);
  };
  const auto firstPushEnded = [](const TaskController& c) { return !endedPushes(c).empty(); };
  std::unique_ptr<TaskController> controller = loop.pidTask(mm(-10, 0));
  Plant plant = loop.makePlant(mm(-10, 0), {mm(0, 0)});
  loop.run(
      plant, *controller, 60.0, [&] { return firstPushEnded(*controller); }, stickShortOfTarget);
  ASSERT_TRUE(firstPushEnded(*controller));
  const TaskController::EndedStep stalled = endedPushes(*controller).front();
  EXPECT_EQ(stalled.how, TaskController::StepEnd::kDone);
  EXPECT_LT((plant.state().objects[0].position - mm(6, 0)).norm(), loop.task.tolerance_m);
  const auto done = [&] { return controller->status() == TaskController::Status::kDone; };
  loop.run(plant, *controller, 60.0, done);
  EXPECT_EQ(controller->status(), TaskController::Status::kDone) << controller->failure();

  // Without the stall rule the same push is given up only when late, 3 x its 3 s + 10 s after
  // it began.
  loop.settings.push_stall_s = 1e3;
  std::unique_ptr<TaskController> patient = loop.pidTask(mm(-10, 0));
  Plant again = loop.makePlant(mm(-10, 0), {mm(0, 0)});
  loop.run(
      again, *patient, 60.0, [&] { return firstPushEnded(*patient); }, stickShortOfTarget);
  ASSERT_TRUE(firstPushEnded(*patient));
  EXPECT_EQ(endedPushes(*patient).front().how, TaskController::StepEnd::kLate);
  EXPECT_GT(endedPushes(*patient).front().end_s, stalled.end_s + 5.0);
}

TEST(TaskLoopTest, APushThatCannotMoveItsObjectIsGivenUpOnceStalledAndTheDropletBacksAwayFromIt) {
  TaskLoop loop;
  loop.arrangeOneBall(mm(6, 0));
  // Stuck to the floor: no push moves it.
  loop.scene.objects[0].friction_n = 1e-3;
  std::unique_ptr<TaskController> controller = loop.pidTask(mm(-10, 0));
  Plant plant = loop.makePlant(mm(-10, 0), {mm(0, 0)});
  loop.run(plant, *controller, 60.0, [&] { return !endedPushes(*controller).empty(); });
  ASSERT_FALSE(endedPushes(*controller).empty());
  const TaskController::EndedStep push = endedPushes(*controller).front();
  EXPECT_EQ(push.how, TaskController::StepEnd::kStalled);
  EXPECT_EQ(controller->attempts(0), 1);
  // Long before it would have been late (its 3 s planned, 19 s allowed).
  EXPECT_LT(push.end_s, 20.0);
  // The droplet, in touch, backs straight away from the object before anything is planned.
  const TaskStep* back = controller->currentStep();
  ASSERT_NE(back, nullptr);
  ASSERT_EQ(back->kind, StepKind::kBackOff);
  const Vec2 object = plant.state().objects[0].position;
  EXPECT_GT((back->points.back() - object).norm(),
            (back->points.front() - object).norm() + 0.9 * loop.settings.back_off_m);
}

TEST(TaskLoopTest, AnObjectPushedAsideToMakeRoomForAnotherIsChargedNoAttemptForIt) {
  // The planner's clutter (TaskPlannerTest.InClutterANeighbourIsPushedOffThePointBehind…): r1
  // is to go right between two posts, a disc n1 lies where the droplet would stand behind it and
  // is pushed aside first. That push leaves n1 no nearer a goal of its own, by design: counted
  // as an attempt, the sort of eight gave objects up that had only been moved aside for others.
  TaskLoop loop;
  loop.scene = test::discBehindBetweenPosts(loop.rig);
  loop.task.kind = ManipulationKind::kArrange;
  loop.task.targets = {{0, mm(12, 0)}};
  std::unique_ptr<TaskController> controller = loop.pidTask(mm(-15, 0));
  Plant plant = loop.makePlant(mm(-15, 0), {mm(0, 0), mm(-7, 0)});
  const auto asideEnded = [&] {
    for (const TaskController::EndedStep& e : endedPushes(*controller))
      if (e.object == 1) return true;
    return false;
  };
  loop.run(plant, *controller, 60.0, asideEnded);
  ASSERT_TRUE(asideEnded()) << controller->failure();
  EXPECT_EQ(endedPushes(*controller).front().object, 1);
  EXPECT_EQ(endedPushes(*controller).front().how, TaskController::StepEnd::kDone);
  EXPECT_EQ(controller->attempts(1), 0);
  EXPECT_GT((plant.state().objects[1].position - mm(-7, 0)).norm(), 1e-3);
}

TEST(TaskLoopTest, AnArrangeAimsItsNextPushPastTheTargetByWhatTheLastOneFellShort) {
  TaskLoop loop;
  loop.arrangeOneBall(mm(6, 0));
  // The first push stalls with the ball stuck short of its target (from 0.8 mm short on the floor
  // holds it; it ends outside the 0.3 mm); once that push has ended the floor lets it go.
  Scene stuck = loop.scene;
  stuck.objects[0].friction_n = 1e-3;
  std::unique_ptr<TaskController> controller = loop.pidTask(mm(-10, 0));
  const auto stickOnce = [&](Plant& plant) {
    const bool stuck_now = plant.scene().objects[0].friction_n == 1e-3;
    if (endedPushes(*controller).empty() && !stuck_now && plant.state().objects[0].position.x() >= 5.2e-3) {
      plant = Plant(loop.rig, loop.plant_settings, plant.state(), stuck);
    } else if (!endedPushes(*controller).empty() && stuck_now) {
      plant = Plant(loop.rig, loop.plant_settings, plant.state(), loop.scene);
    }
  };
  const auto pushing = [&] {
    return !endedPushes(*controller).empty() && controller->currentStep() != nullptr &&
           controller->currentStep()->kind == StepKind::kPush;
  };
  Plant plant = loop.makePlant(mm(-10, 0), {mm(0, 0)});
  loop.run(plant, *controller, 60.0, pushing, stickOnce);
  ASSERT_TRUE(pushing());
  ASSERT_EQ(endedPushes(*controller).front().how, TaskController::StepEnd::kStalled);
  // The next push aims past the target by the shortfall it left: target + (target - where it lay).
  const Vec2 lay = plant.state().objects[0].position;
  const Vec2 aim = controller->currentStep()->points.back();
  EXPECT_LT((aim - (mm(6, 0) + (mm(6, 0) - lay))).norm(), 0.02e-3) << aim.transpose() / 1e-3;
  EXPECT_GT(aim.x(), 6.3e-3);
}

TEST(TaskLoopTest, AnArrangeCarriedPastItsTargetIsPushedBackToTheTargetItself) {
  TaskLoop loop;
  loop.arrangeOneBall(mm(6, 0));
  std::unique_ptr<TaskController> controller = loop.pidTask(mm(-10, 0));
  Plant plant = loop.makePlant(mm(-10, 0), {mm(0, 0)});
  loop.run(plant, *controller, 60.0, [&] { return !endedPushes(*controller).empty(); });
  ASSERT_EQ(endedPushes(*controller).size(), 1u);
  ASSERT_NE(controller->currentStep(), nullptr);
  ASSERT_EQ(controller->currentStep()->kind, StepKind::kBackOff);
  // While the droplet backs off, the ball rolls on 0.5 mm past its target.
  PlantState rolled = plant.state();
  rolled.objects[0].position = mm(6.5, 0.1);
  rolled.ball_position = rolled.objects[0].position;
  plant = Plant(loop.rig, loop.plant_settings, rolled, loop.scene);
  const auto pushing = [&] {
    return controller->currentStep() != nullptr && controller->currentStep()->kind == StepKind::kPush;
  };
  loop.run(plant, *controller, rolled.t_s + 30.0, pushing);
  ASSERT_TRUE(pushing());
  // Pushed back from the other side, to the target: aiming 0.5 mm further back, by the miss,
  // would carry it past by as much the other way (a push that overshoots grows so push by push).
  EXPECT_LT((controller->currentStep()->points.back() - mm(6, 0)).norm(), 1e-9);
}

TEST(TaskLoopTest, AnObjectThatKeepsLeavingItsGoalIsGivenUpSayingTheFloorDoesNotHoldIt) {
  TaskLoop loop;
  loop.arrangeOneBall(mm(6, 0));
  std::unique_ptr<TaskController> controller = loop.pidTask(mm(-10, 0));
  // After every push that leaves it in its goal the ball rolls 0.4 mm on, away from the droplet
  // (a floor steeper than its rolling resistance all round the target).
  std::size_t handled = 0;
  const auto rollOn = [&](Plant& plant) {
    const std::vector<TaskController::EndedStep> pushes = endedPushes(*controller);
    if (pushes.size() == handled) return;
    handled = pushes.size();
    PlantState s = plant.state();
    if (pushes.back().how != TaskController::StepEnd::kDone ||
        (s.objects[0].position - mm(6, 0)).norm() > loop.task.tolerance_m) {
      return;
    }
    s.objects[0].position += 0.4e-3 * (s.objects[0].position - s.droplet_position).normalized();
    s.ball_position = s.objects[0].position;
    plant = Plant(loop.rig, loop.plant_settings, s, loop.scene);
  };
  Plant plant = loop.makePlant(mm(-10, 0), {mm(0, 0)});
  const auto stuck = [&] { return controller->status() == TaskController::Status::kStuck; };
  loop.run(plant, *controller, 150.0, stuck, rollOn);
  ASSERT_EQ(controller->status(), TaskController::Status::kStuck);
  EXPECT_NE(controller->failure().find("given up"), std::string::npos) << controller->failure();
  EXPECT_NE(controller->failure().find("the floor there does not hold it"), std::string::npos) << controller->failure();
}

}  // namespace
}  // namespace ferro::tasks
