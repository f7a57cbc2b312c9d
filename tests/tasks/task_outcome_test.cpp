#include "ferro/tasks/task_outcome.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "tasks/task_scenes.hpp"

namespace ferro::tasks {
namespace {

using test::mm;

class TaskOutcomeTest : public ::testing::Test {
 protected:
  Rig rig = loadRig("paper");
  Scene scene;
  ManipulationTask task;
  void SetUp() override {
    scene.objects = {test::object(rig, "r1", ObjectColour::kRed, 2.0),
                     test::object(rig, "g1", ObjectColour::kGreen, 2.0),
                     test::object(rig, "b1", ObjectColour::kBlue, 2.0)};
    task.kind = ManipulationKind::kArrange;
    task.targets = {{0, mm(5, 0)}, {1, mm(0, 5)}};
  }
  TaskStep push(int object, std::vector<Vec2> path) {
    TaskStep step;
    step.kind = StepKind::kPush;
    step.object = object;
    step.objects = 1u << object;
    step.points = std::move(path);
    return step;
  }
};

TEST_F(TaskOutcomeTest, AnObjectMovedWhileNoStepMeantItIsDisturbedOnlyBeyondTheThreshold) {
  const TaskGoals goals(scene, task);
  TaskOutcome outcome(scene, goals);
  const TaskStep step = push(0, {mm(0, 0), mm(5, 0)});
  outcome.observe(0.0, test::positions({mm(0, 0), mm(0, 10), mm(-10, 0)}), &step, 1);
  // r1 is pushed 5 mm (its own push), g1 nudged 0.4 mm, b1 0.6 mm.
  outcome.observe(1.0, test::positions({mm(5, 0), mm(0.4, 10), mm(-10.6, 0)}), &step, 1);
  EXPECT_EQ(outcome.disturbed(), 1);
  const std::vector<ObjectResult> objects = outcome.objects();
  EXPECT_FALSE(objects[0].disturbed);
  EXPECT_FALSE(objects[1].disturbed);
  EXPECT_TRUE(objects[2].disturbed);
  EXPECT_FALSE(objects[2].concerned);
  EXPECT_TRUE(objects[0].in_goal);
  EXPECT_FALSE(objects[1].in_goal);
  EXPECT_NEAR(objects[1].final_error_m, std::hypot(0.4e-3, 5e-3), 1e-12);
  EXPECT_EQ(outcome.objectsTotal(), 2);
  EXPECT_EQ(outcome.objectsDone(), 1);
  // After its push, r1 counts again: knocked later, it is disturbed.
  outcome.observe(2.0, test::positions({mm(5, 0), mm(0.4, 10), mm(-10.6, 0)}), nullptr, 1);
  outcome.observe(3.0, test::positions({mm(5.7, 0), mm(0.4, 10), mm(-10.6, 0)}), nullptr, 1);
  EXPECT_TRUE(outcome.objects()[0].disturbed);
}

TEST_F(TaskOutcomeTest, TheTaskIsCompleteFromTheLastTimeItBecameSo) {
  const TaskGoals goals(scene, task);
  TaskOutcome outcome(scene, goals);
  const ObjectPositions done = test::positions({mm(5, 0), mm(0, 5), mm(-10, 0)});
  const ObjectPositions undone = test::positions({mm(5, 0), mm(0, 6), mm(-10, 0)});
  outcome.observe(0.0, undone, nullptr, 0);
  EXPECT_FALSE(outcome.completed());
  EXPECT_TRUE(std::isnan(outcome.timeToComplete()));
  outcome.observe(4.0, done, nullptr, 0);
  outcome.observe(5.0, undone, nullptr, 0);
  outcome.observe(7.0, done, nullptr, 0);
  outcome.observe(8.0, done, nullptr, 0);
  EXPECT_TRUE(outcome.completed());
  EXPECT_DOUBLE_EQ(outcome.timeToComplete(), 7.0);
}

TEST_F(TaskOutcomeTest, APushsCrossTrackErrorCountsFromTheObjectsFirstMove) {
  const TaskGoals goals(scene, task);
  TaskOutcome outcome(scene, goals);
  const TaskStep first = push(0, {mm(0, 0), mm(5, 0)});
  outcome.observe(0.0, test::positions({mm(0, 0.1), mm(0, 10), mm(-10, 0)}), &first, 1);  // not moved yet
  outcome.observe(0.1, test::positions({mm(1, 0.3), mm(0, 10), mm(-10, 0)}), &first, 1);
  outcome.observe(0.2, test::positions({mm(2, -0.4), mm(0, 10), mm(-10, 0)}), &first, 1);
  const TaskStep second = push(1, {mm(0, 10), mm(0, 5)});
  outcome.observe(0.3, test::positions({mm(2, -0.4), mm(0, 10), mm(-10, 0)}), &second, 2);
  ASSERT_EQ(outcome.pushes().size(), 2u);
  const PushRecord& record = outcome.pushes()[0];
  EXPECT_EQ(record.object, 0);
  EXPECT_EQ(record.samples, 2);
  EXPECT_NEAR(record.cross_track_max_m, 0.4e-3, 1e-12);
  EXPECT_NEAR(record.cross_track_rms_m, std::sqrt((0.09 + 0.16) / 2.0) * 1e-3, 1e-12);
  EXPECT_DOUBLE_EQ(record.start_s, 0.0);
  EXPECT_DOUBLE_EQ(record.end_s, 0.2);
  EXPECT_EQ(outcome.pushes()[1].samples, 0);
}

}  // namespace
}  // namespace ferro::tasks
