#include "ferro/tasks/task_goals.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

#include "ferro/model/rig.hpp"
#include "tasks/task_scenes.hpp"

namespace ferro::tasks {
namespace {

using test::mm;

class TaskGoalsTest : public ::testing::Test {
 protected:
  Rig rig = loadRig("paper");
  Scene scene;
  void SetUp() override {
    scene.objects = {test::object(rig, "r1", ObjectColour::kRed, 2.0),
                     test::object(rig, "g1", ObjectColour::kGreen, 3.0),
                     test::object(rig, "r2", ObjectColour::kRed, 3.0)};
  }
};

TEST_F(TaskGoalsTest, ASortTakesEachObjectToTheFirstGoalItMatches) {
  ManipulationTask task;
  task.kind = ManipulationKind::kSort;
  SortGoal red{{mm(-12, -12), 4e-3}, {}};
  red.select.colour = ObjectColour::kRed;
  SortGoal big{{mm(12, -12), 4e-3}, {}};
  big.select.diameter_m = std::array<double, 2>{2.5e-3, 4e-3};
  task.goals = {red, big};
  const TaskGoals goals(scene, task);
  EXPECT_EQ(goals.sortGoalOf(0), 0);
  EXPECT_EQ(goals.sortGoalOf(1), 1);
  EXPECT_EQ(goals.sortGoalOf(2), 0);  // red first, although it is big too
  EXPECT_EQ(goals.objectsTotal(), 3);
  const ObjectPositions at = test::positions({mm(-12, -9), mm(12, -20), mm(0, 0)});
  EXPECT_TRUE(goals.inGoal(0, at));
  EXPECT_FALSE(goals.inGoal(1, at));
  EXPECT_NEAR(goals.error(1, at), 4e-3, 1e-12);
  EXPECT_FALSE(goals.complete(at));
}

TEST_F(TaskGoalsTest, AnArrangedObjectIsThereWithinTheTolerance) {
  ManipulationTask task;
  task.kind = ManipulationKind::kArrange;
  task.targets = {{1, mm(5, 5)}};
  task.tolerance_m = 0.3e-3;
  const TaskGoals goals(scene, task);
  EXPECT_FALSE(goals.concerns(0));
  EXPECT_TRUE(goals.inGoal(1, test::positions({mm(0, 0), mm(5.2, 5)})));
  EXPECT_FALSE(goals.inGoal(1, test::positions({mm(0, 0), mm(5.4, 5)})));
  EXPECT_EQ(goals.error(0, test::positions({mm(0, 0), mm(5.4, 5)})), 0.0);
}

TEST_F(TaskGoalsTest, SeparatedObjectsLackTheGapToTheNearestNamedOne) {
  ManipulationTask task;
  task.kind = ManipulationKind::kSeparate;
  task.separate = {0, 1};
  task.min_gap_m = 2e-3;
  const TaskGoals goals(scene, task);
  // Touching: r1 (radius 1 mm) and g1 (1.5 mm) 2.5 mm apart.
  const ObjectPositions touching = test::positions({mm(0, 0), mm(2.5, 0), mm(-10, 0)});
  EXPECT_NEAR(goals.error(0, touching), 2e-3, 1e-12);
  EXPECT_FALSE(goals.complete(touching));
  const ObjectPositions apart = test::positions({mm(0, 0), mm(4.6, 0), mm(-10, 0)});
  EXPECT_TRUE(goals.complete(apart));
}

TEST_F(TaskGoalsTest, TasksThatCannotBeMeantAreRefused) {
  ManipulationTask arrange;
  arrange.kind = ManipulationKind::kArrange;
  arrange.targets = {{3, mm(0, 0)}};
  EXPECT_THROW(TaskGoals(scene, arrange), std::invalid_argument);
  arrange.targets = {{0, mm(0, 0)}, {0, mm(1, 0)}};
  EXPECT_THROW(TaskGoals(scene, arrange), std::invalid_argument);
  ManipulationTask separate;
  separate.kind = ManipulationKind::kSeparate;
  separate.separate = {0};
  EXPECT_THROW(TaskGoals(scene, separate), std::invalid_argument);
  ManipulationTask sort;
  SortGoal blue{{mm(0, 0), 4e-3}, {}};
  blue.select.colour = ObjectColour::kBlue;
  sort.goals = {blue};
  EXPECT_THROW(TaskGoals(scene, sort), std::invalid_argument);  // no blue object
}

}  // namespace
}  // namespace ferro::tasks
