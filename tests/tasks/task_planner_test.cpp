#include "ferro/tasks/task_planner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

#include "ferro/tasks/clearance.hpp"
#include "tasks/task_scenes.hpp"

namespace ferro::tasks {
namespace {

using test::mm;

class TaskPlannerTest : public ::testing::Test {
 protected:
  Rig rig = loadRig("paper");
  TaskSettings settings;
  std::array<int, kMaxObjects> attempts{};

  /// The objects of scenarios/manip-sort-piles.yaml (paper's sort: three colours, two sizes).
  Scene sortOfEight() const {
    Scene scene;
    scene.objects = {test::object(rig, "r1", ObjectColour::kRed, 2.0),
                     test::object(rig, "r2", ObjectColour::kRed, 3.0),
                     test::object(rig, "r3", ObjectColour::kRed, 2.0, ObjectShape::kDisc),
                     test::object(rig, "g1", ObjectColour::kGreen, 2.0),
                     test::object(rig, "g2", ObjectColour::kGreen, 3.0, ObjectShape::kDisc),
                     test::object(rig, "g3", ObjectColour::kGreen, 2.0),
                     test::object(rig, "b1", ObjectColour::kBlue, 3.0),
                     test::object(rig, "b2", ObjectColour::kBlue, 2.0, ObjectShape::kDisc)};
    return scene;
  }
  /// Its task: each colour into its pile.
  static ManipulationTask sortOfEightIntoPiles() {
    ManipulationTask task;
    SortGoal red{{mm(-13, -9), 5e-3}, {}}, green{{mm(13, -9), 5e-3}, {}}, blue{{mm(0, 13), 5e-3}, {}};
    red.select.colour = ObjectColour::kRed;
    green.select.colour = ObjectColour::kGreen;
    blue.select.colour = ObjectColour::kBlue;
    task.goals = {red, green, blue};
    return task;
  }

  /// The droplet's route keeps the route clearance from every seen object and obstacle.
  void expectRouteClear(TaskPlanner& planner, const TaskStep& route, const Scene& scene, const ObjectPositions& at) {
    std::vector<Obstacle> bodies = scene.obstacles;
    for (std::size_t i = 0; i < scene.objects.size(); ++i)
      bodies.push_back(discBody(at[i], scene.objects[i].diameter_m / 2));
    ASSERT_EQ(route.kind, StepKind::kRoute);
    for (std::size_t i = 1; i < route.points.size(); ++i) {
      EXPECT_GE(
          planner.routes().legClearance(route.points[i - 1], route.points[i], rig.droplet.footprint_radius_m, bodies),
          settings.route_clearance_m - 1e-9);
    }
  }
};

TEST_F(TaskPlannerTest, ASortPushesTheNearestWorkIntoAFreePlaceOfItsPile) {
  Scene scene;
  scene.objects = {test::object(rig, "r1", ObjectColour::kRed, 2.0), test::object(rig, "r2", ObjectColour::kRed, 2.0),
                   test::object(rig, "g1", ObjectColour::kGreen, 2.0)};
  ManipulationTask task;
  SortGoal red{{mm(-12, -12), 4e-3}, {}};
  red.select.colour = ObjectColour::kRed;
  task.goals = {red};
  const TaskGoals goals(scene, task);
  TaskPlanner planner(rig, scene, goals, settings);
  // r1 lies in the pile's centre already; r2 is left of g1, which the droplet must go round.
  const ObjectPositions at = test::positions({mm(-12, -12), mm(-4, 0), mm(-4, 8.5)});
  const Plan plan = planner.plan(mm(-4, 14), at, test::allSeen(3), attempts);
  ASSERT_EQ(plan.status, Plan::Status::kSteps) << plan.reason;
  ASSERT_EQ(plan.steps.size(), 2u);
  expectRouteClear(planner, plan.steps[0], scene, at);
  const TaskStep& push = plan.steps[1];
  EXPECT_EQ(push.kind, StepKind::kPush);
  EXPECT_EQ(push.object, 1);
  EXPECT_EQ(push.objects, 2u);
  EXPECT_EQ(push.points.front(), at[1]);
  // A sort's push ends where the transport's own done tolerance says.
  EXPECT_EQ(push.done_tolerance_m, std::numeric_limits<double>::infinity());
  // Its place is inside the region and clear of r1.
  EXPECT_TRUE(task.goals[0].region.contains(push.points.back()));
  EXPECT_GE((push.points.back() - at[0]).norm(), 2e-3 + settings.pile_gap_m / 2 - 1e-9);
  // The route ends behind r2, on the far side from its goal.
  const Vec2 direction = (push.points[1] - push.points[0]).normalized();
  EXPECT_LT((plan.steps[0].points.back() - at[1]).dot(direction), -(1e-3 + rig.droplet.footprint_radius_m));
}

TEST_F(TaskPlannerTest, APilePlaceANeighbourEndedTooCloseToIsPassedOverForTheNextFreeOne) {
  // The sort round a wall and a post (seed 1, 2026-12-25): w1, in its pile, ended its push 0.47 mm
  // from the place nearest y1 — free by the pile's gap, but within the push clearance, so no way
  // led there; planned again and again, y1 was never pushed.
  Scene scene;
  scene.objects = {test::object(rig, "y1", ObjectColour::kYellow, 3.0),
                   test::object(rig, "w1", ObjectColour::kWhite, 3.0, ObjectShape::kDisc)};
  ManipulationTask task;
  SortGoal big{{mm(12, -10), 5e-3}, {}};
  big.select.diameter_m = {2.5e-3, 4e-3};
  task.goals = {big};
  const TaskGoals goals(scene, task);
  TaskPlanner planner(rig, scene, goals, settings);
  const Vec2 y1 = mm(-4, -3);
  const std::vector<Vec2> places = planner.pilePlaces(big.region, 1.5e-3);
  const Vec2 nearest = *std::min_element(
      places.begin(), places.end(), [&](const Vec2& a, const Vec2& b) { return (a - y1).norm() < (b - y1).norm(); });
  const double gap = 0.47e-3;
  ASSERT_GT(gap, settings.pile_gap_m / 2);
  ASSERT_LT(gap, settings.push_clearance_m);
  const Vec2 w1 = nearest + (nearest - y1).normalized() * (3e-3 + gap);
  ASSERT_TRUE(big.region.contains(w1));
  const ObjectPositions at = test::positions({y1, w1});
  const Plan plan = planner.plan(mm(-4, 6), at, test::allSeen(2), attempts);
  ASSERT_EQ(plan.status, Plan::Status::kSteps) << plan.reason;
  const TaskStep& push = plan.steps.back();
  ASSERT_EQ(push.kind, StepKind::kPush);
  EXPECT_EQ(push.object, 0);
  EXPECT_NE(push.points.back(), nearest);
  EXPECT_TRUE(big.region.contains(push.points.back()));
  EXPECT_GE((push.points.back() - w1).norm() - 3e-3, settings.push_clearance_m - 1e-9);
}

TEST_F(TaskPlannerTest, APushRoundAWallKeepsTheObjectClearOfIt) {
  Scene scene;
  scene.objects = {test::object(rig, "r1", ObjectColour::kRed, 2.0)};
  scene.obstacles = {test::wall(mm(0, -10), mm(0, 10), 1.0)};
  ManipulationTask task;
  task.kind = ManipulationKind::kArrange;
  task.targets = {{0, mm(8, 0)}};
  const TaskGoals goals(scene, task);
  TaskPlanner planner(rig, scene, goals, settings);
  const ObjectPositions at = test::positions({mm(-8, 0)});
  const Plan plan = planner.plan(mm(-16, 0), at, test::allSeen(1), attempts);
  ASSERT_EQ(plan.status, Plan::Status::kSteps) << plan.reason;
  const TaskStep& push = plan.steps.back();
  ASSERT_EQ(push.kind, StepKind::kPush);
  EXPECT_GT(push.points.size(), 2u);
  for (std::size_t i = 1; i < push.points.size(); ++i) {
    EXPECT_GE(sweptGap(push.points[i - 1], push.points[i], 1e-3, scene.obstacles), settings.push_clearance_m - 1e-9);
  }
  expectRouteClear(planner, plan.steps[0], scene, at);
}

TEST_F(TaskPlannerTest, ABallInASlotNarrowerThanTheDropletIsPokedOutByTheStretchedTip) {
  Scene scene;
  scene.objects = {test::object(rig, "r1", ObjectColour::kRed, 2.0)};
  // A channel 3.4 mm wide between wall centres' inner faces (the droplet is 5 mm across).
  scene.obstacles = {test::wall(mm(-6, 2.2), mm(6, 2.2), 1.0), test::wall(mm(-6, -2.2), mm(6, -2.2), 1.0)};
  ManipulationTask task;
  task.kind = ManipulationKind::kArrange;
  task.targets = {{0, mm(10, 0)}};
  const TaskGoals goals(scene, task);
  TaskPlanner planner(rig, scene, goals, settings);
  const ObjectPositions at = test::positions({mm(1, 0)});
  const Plan plan = planner.plan(mm(-15, 8), at, test::allSeen(1), attempts);
  ASSERT_EQ(plan.status, Plan::Status::kSteps) << plan.reason;
  ASSERT_EQ(plan.steps.size(), 2u);
  const TaskStep& sweep = plan.steps[1];
  ASSERT_EQ(sweep.kind, StepKind::kSweep);
  EXPECT_EQ(sweep.object, 0);
  EXPECT_DOUBLE_EQ(sweep.sigma, settings.sweep_sigma);
  // Along the slot, from outside its mouth, towards the goal.
  EXPECT_NEAR(sweep.points.front().y(), 0.0, 1e-9);
  EXPECT_NEAR(sweep.points.back().y(), 0.0, 1e-9);
  EXPECT_LT(sweep.points.front().x(), -6e-3);
  EXPECT_GT(sweep.points.back().x(), at[0].x());
  expectRouteClear(planner, plan.steps[0], scene, at);
}

TEST_F(TaskPlannerTest, TouchingBallsAreSplitBySweepingAcrossTheLineOfTheirCentres) {
  Scene scene;
  scene.objects = {test::object(rig, "a", ObjectColour::kRed, 2.0), test::object(rig, "b", ObjectColour::kBlue, 2.0)};
  ManipulationTask task;
  task.kind = ManipulationKind::kSeparate;
  task.separate = {0, 1};
  const TaskGoals goals(scene, task);
  TaskPlanner planner(rig, scene, goals, settings);
  const ObjectPositions at = test::positions({mm(-1, 0), mm(1, 0)});
  const Plan plan = planner.plan(mm(0, 12), at, test::allSeen(2), attempts);
  ASSERT_EQ(plan.status, Plan::Status::kSteps) << plan.reason;
  const TaskStep& sweep = plan.steps.back();
  ASSERT_EQ(sweep.kind, StepKind::kSweep);
  EXPECT_EQ(sweep.objects, 3u);
  // Through the contact point, across the line of centres, from the droplet's side.
  EXPECT_NEAR(sweep.points.front().x(), 0.0, 1e-9);
  EXPECT_NEAR(sweep.points.back().x(), 0.0, 1e-9);
  EXPECT_GT(sweep.points.front().y(), 0.0);
  EXPECT_LT(sweep.points.back().y(), 0.0);
  // A separation's split is its work, not a preparation.
  EXPECT_FALSE(sweep.prepares);
  expectRouteClear(planner, plan.steps[0], scene, at);
}

TEST_F(TaskPlannerTest, InClutterANeighbourIsPushedOffThePointBehindTheObjectFirst) {
  // r1 is to go right; a disc lies where the droplet would stand behind it, and two posts
  // keep r1 from being pushed out sideways or poked: the disc is pushed out of the way first.
  const Scene scene = test::discBehindBetweenPosts(rig);
  ManipulationTask task;
  task.kind = ManipulationKind::kArrange;
  task.targets = {{0, mm(12, 0)}};
  const TaskGoals goals(scene, task);
  TaskPlanner planner(rig, scene, goals, settings);
  ObjectPositions at = test::positions({mm(0, 0), mm(-4.5, 0)});
  const Vec2 staging = at[0] - Vec2::UnitX() * (1e-3 + rig.droplet.footprint_radius_m + settings.staging_gap_m);
  const double blocked = (staging - at[1]).norm() - 1.5e-3 - rig.droplet.footprint_radius_m;
  ASSERT_LT(blocked, settings.route_clearance_m);
  const Plan room = planner.plan(mm(-15, 0), at, test::allSeen(2), attempts);
  ASSERT_EQ(room.status, Plan::Status::kSteps) << room.reason;
  const TaskStep& aside = room.steps.back();
  ASSERT_EQ(aside.kind, StepKind::kPush);
  ASSERT_EQ(aside.object, 1);
  // It prepares r1's push: done, it costs the disc no attempt (TaskController).
  EXPECT_TRUE(aside.prepares);
  expectRouteClear(planner, room.steps[0], scene, at);
  // The disc ends off that point, clear of r1 and the posts.
  const Vec2 moved = aside.points.back();
  EXPECT_GE((staging - moved).norm() - 1.5e-3 - rig.droplet.footprint_radius_m, settings.route_clearance_m - 1e-9);
  std::vector<Obstacle> others = scene.obstacles;
  others.push_back(discBody(at[0], 1e-3));
  EXPECT_GE(sweptGap(moved, moved, 1.5e-3, others), settings.push_clearance_m - 1e-9);
  // Then r1 is pushed to its target.
  at[1] = moved;
  const Plan push = planner.plan(moved + mm(-6, 0), at, test::allSeen(2), attempts);
  ASSERT_EQ(push.status, Plan::Status::kSteps) << push.reason;
  EXPECT_EQ(push.steps.back().kind, StepKind::kPush);
  EXPECT_EQ(push.steps.back().object, 0);
  EXPECT_EQ(push.steps.back().points.back(), task.targets[0].to);
  EXPECT_FALSE(push.steps.back().prepares);
}

TEST_F(TaskPlannerTest, ANeighbourInItsOwnGoalIsNotPushedOutOfItToMakeRoom) {
  // As above, but the disc has been put where it is to be (an arrange of a row: a correction of
  // one object pushed its placed neighbour 5 mm off its target to make room).
  const Scene scene = test::discBehindBetweenPosts(rig);
  ManipulationTask task;
  task.kind = ManipulationKind::kArrange;
  const ObjectPositions at = test::positions({mm(0, 0), mm(-4.5, 0)});
  task.targets = {{0, mm(12, 0)}, {1, at[1]}};
  const TaskGoals goals(scene, task);
  TaskPlanner planner(rig, scene, goals, settings);
  const Plan plan = planner.plan(mm(-15, 0), at, test::allSeen(2), attempts);
  for (const TaskStep& step : plan.steps) {
    if (step.kind == StepKind::kPush && step.object == 1) {
      EXPECT_LE((step.points.back() - at[1]).norm(), task.tolerance_m) << "n1 pushed out of its place";
    }
  }
  // Were it not placed, it would be pushed aside (the test above).
  task.targets[1].to = at[1] + mm(0, 8);
  const TaskGoals unplaced(scene, task);
  TaskPlanner planner_unplaced(rig, scene, unplaced, settings);
  const Plan room = planner_unplaced.plan(mm(-15, 0), at, test::allSeen(2), attempts);
  ASSERT_EQ(room.status, Plan::Status::kSteps) << room.reason;
  EXPECT_EQ(room.steps.back().object, 1);
}

TEST_F(TaskPlannerTest, ACorrectionANeighbourBlocksIsPushedFromTheSideThatEndsItInItsGoal) {
  // The arrange of four on seed 2: g1 ended 0.33 mm right of its place, its placed neighbour b1
  // 6 mm to the right leaves the droplet no room behind it towards the place. The push from a
  // side must end it in its goal — the point of its line nearest the place, from a side within
  // the tolerance's reach — and an arrange's push is done finer than the transport's 0.2 mm.
  Scene scene;
  scene.objects = {test::object(rig, "r1", ObjectColour::kRed, 2.0), test::object(rig, "g1", ObjectColour::kGreen, 2.0),
                   test::object(rig, "b1", ObjectColour::kBlue, 3.0, ObjectShape::kDisc)};
  ManipulationTask task;
  task.kind = ManipulationKind::kArrange;
  task.targets = {{0, mm(-9, -8)}, {1, mm(-3, -8)}, {2, mm(3, -8)}};
  const TaskGoals goals(scene, task);
  TaskPlanner planner(rig, scene, goals, settings);
  const ObjectPositions at = test::positions({mm(-9, -8), mm(-2.67, -7.98), mm(2.93, -7.92)});
  const Plan plan = planner.plan(mm(0, 5), at, test::allSeen(3), attempts);
  ASSERT_EQ(plan.status, Plan::Status::kSteps) << plan.reason;
  const TaskStep& push = plan.steps.back();
  ASSERT_EQ(push.kind, StepKind::kPush);
  EXPECT_EQ(push.object, 1);
  EXPECT_LE((push.points.back() - task.targets[1].to).norm(), task.tolerance_m);
  EXPECT_DOUBLE_EQ(push.done_tolerance_m, settings.arrange_done_fraction * task.tolerance_m);
  expectRouteClear(planner, plan.steps[plan.steps.size() - 2], scene, at);
}

TEST_F(TaskPlannerTest, AGoalNoWayLeadsToIsStuckWithAReasonNamingTheObject) {
  Scene scene;
  scene.objects = {test::object(rig, "r1", ObjectColour::kRed, 2.0)};
  for (int k = 0; k < 8; ++k) {
    const double a0 = k * M_PI / 4.0, a1 = (k + 1) * M_PI / 4.0;
    scene.obstacles.push_back(
        test::wall(mm(8 + 5 * std::cos(a0), 5 * std::sin(a0)), mm(8 + 5 * std::cos(a1), 5 * std::sin(a1)), 1.0));
  }
  ManipulationTask task;
  task.kind = ManipulationKind::kArrange;
  task.targets = {{0, mm(8, 0)}};
  const TaskGoals goals(scene, task);
  TaskPlanner planner(rig, scene, goals, settings);
  const Plan plan = planner.plan(mm(-15, 0), test::positions({mm(-8, 0)}), test::allSeen(1), attempts);
  EXPECT_EQ(plan.status, Plan::Status::kStuck);
  EXPECT_NE(plan.reason.find("r1"), std::string::npos) << plan.reason;
}

TEST_F(TaskPlannerTest, AnArrangePushAimsPastItsTargetByTheObjectsAimOffset) {
  Scene scene;
  scene.objects = {test::object(rig, "r1", ObjectColour::kRed, 2.0)};
  ManipulationTask task;
  task.kind = ManipulationKind::kArrange;
  task.targets = {{0, mm(8, 0)}};
  const TaskGoals goals(scene, task);
  TaskPlanner planner(rig, scene, goals, settings);
  ObjectPositions aims;
  aims.fill(Vec2::Zero());
  aims[0] = mm(0.4, -0.1);
  const Plan plan = planner.plan(mm(-15, 0), test::positions({mm(-8, 0)}), test::allSeen(1), attempts, aims);
  ASSERT_EQ(plan.status, Plan::Status::kSteps) << plan.reason;
  const TaskStep& push = plan.steps.back();
  ASSERT_EQ(push.kind, StepKind::kPush);
  EXPECT_LT((push.points.back() - mm(8.4, -0.1)).norm(), 1e-12);
  // Without offsets, to the target itself.
  const Plan plain = planner.plan(mm(-15, 0), test::positions({mm(-8, 0)}), test::allSeen(1), attempts);
  EXPECT_LT((plain.steps.back().points.back() - mm(8, 0)).norm(), 1e-12);
}

TEST_F(TaskPlannerTest, AClusterNoObjectOfWhichCanBePushedIsSplitByTheDropletsTip) {
  // Where the sort of eight ended stuck (paper profile, seed 1, 4b534db): four objects about
  // 1 mm apart, the droplet's place behind each within a neighbour's clearance, the other four
  // in their piles.
  const Scene scene = sortOfEight();
  const ManipulationTask task = sortOfEightIntoPiles();
  const TaskGoals goals(scene, task);
  TaskPlanner planner(rig, scene, goals, settings);
  const ObjectPositions at = test::positions({mm(-1.8, 0.2), mm(3.1, -1.5), mm(-12.5, -7.2), mm(10.2, -8.9),
                                              mm(5.0, 2.0), mm(12.0, -6.7), mm(-0.6, 3.5), mm(-1.3, 11.5)});
  const Plan plan = planner.plan(mm(-3.4, -3.7), at, test::allSeen(8), attempts);
  ASSERT_EQ(plan.status, Plan::Status::kSteps) << plan.reason;
  const TaskStep& sweep = plan.steps.back();
  ASSERT_EQ(sweep.kind, StepKind::kSweep);
  // The tightest pair of the cluster: r1 and b1 (1.0 mm apart) or r2 and g2 (0.98 mm).
  const unsigned r1b1 = 1u << 0 | 1u << 6, r2g2 = 1u << 1 | 1u << 4;
  EXPECT_TRUE(sweep.objects == r1b1 || sweep.objects == r2g2) << sweep.objects;
  EXPECT_DOUBLE_EQ(sweep.sigma, settings.sweep_sigma);
  // A sort's split prepares the pushes after it.
  EXPECT_TRUE(sweep.prepares);
}

TEST_F(TaskPlannerTest, ASplitHasDoneWhatItWasForOnlyWhenItsPairEndsFurtherApart) {
  Scene scene;
  scene.objects = {test::object(rig, "a", ObjectColour::kRed, 2.0), test::object(rig, "b", ObjectColour::kBlue, 2.0),
                   test::object(rig, "c", ObjectColour::kGreen, 2.0)};
  const ManipulationTask task = sortOfEightIntoPiles();
  const TaskGoals goals(scene, task);
  TaskStep split;
  split.kind = StepKind::kSweep;
  split.object = 0;
  split.objects = 1u << 0 | 1u << 1;
  split.prepares = true;
  const ObjectPositions touching = test::positions({mm(-1, 0), mm(1, 0), mm(5, 5)});
  const double progress = 0.5e-3;
  // Apart by 0.8 mm: split. Closed up again to 0.3 mm (c moved far, which is no matter): not.
  EXPECT_TRUE(madeProgress(split, goals, touching, test::positions({mm(-1.4, 0), mm(1.4, 0), mm(5, 5)}), progress));
  EXPECT_FALSE(madeProgress(split, goals, touching, test::positions({mm(-1.15, 0), mm(1.15, 0), mm(9, 9)}), progress));
  // A push that ended done is where it was planned to end.
  TaskStep aside;
  aside.kind = StepKind::kPush;
  aside.object = 2;
  aside.objects = 1u << 2;
  aside.prepares = true;
  EXPECT_TRUE(madeProgress(aside, goals, touching, touching, progress));
}

TEST_F(TaskPlannerTest, ABackOffTurnsAwayFromAnObjectStraightBackWouldEndItBeside) {
  // r1 pushed right; the droplet behind it backs off. Straight back in open space; with a disc
  // where the round droplet would end up (it relaxes as the next route begins), turned from it.
  Scene scene;
  scene.objects = {test::object(rig, "r1", ObjectColour::kRed, 2.0),
                   test::object(rig, "n1", ObjectColour::kWhite, 3.0, ObjectShape::kDisc)};
  ManipulationTask task;
  task.kind = ManipulationKind::kArrange;
  task.targets = {{0, mm(12, 0)}};
  const TaskGoals goals(scene, task);
  TaskPlanner planner(rig, scene, goals, settings);
  const double droplet = rig.droplet.footprint_radius_m;
  const Vec2 from = mm(-1, 0) - Vec2::UnitX() * droplet;
  const Vec2 straight = from - Vec2::UnitX() * settings.back_off_m;
  std::array<bool, kMaxObjects> only_r1{};
  only_r1[0] = true;
  const ObjectPositions at = test::positions({mm(0, 0), straight + Vec2(0.0, droplet + 1.2e-3)});
  EXPECT_EQ(planner.backOffEnd(from, -Vec2::UnitX(), settings.back_off_m, at, only_r1), straight);
  const std::vector<Obstacle> n1 = {discBody(at[1], 1.5e-3)};
  ASSERT_LT(sweptGap(straight, straight, droplet, n1), 0.0);
  const Vec2 turned = planner.backOffEnd(from, -Vec2::UnitX(), settings.back_off_m, at, test::allSeen(2));
  EXPECT_NEAR((turned - from).norm(), settings.back_off_m, 1e-12);
  EXPECT_GE(sweptGap(turned, turned, droplet, n1), settings.push_clearance_m);
  EXPECT_LT(turned.x(), from.x());
  EXPECT_LT(turned.y(), 0.0);
}

TEST_F(TaskPlannerTest, NoPushShorterThanTheTransportsDoneToleranceIsPlanned) {
  // The sort of eight (paper profile, seed 5, ec5ee5e) at 72.6 s: g2, blocked towards its pile,
  // was planned a side push of 0.198 mm — done before it began, four times in 2 s, and given up.
  const Scene scene = sortOfEight();
  const ManipulationTask task = sortOfEightIntoPiles();
  const TaskGoals goals(scene, task);
  TaskPlanner planner(rig, scene, goals, settings);
  const ObjectPositions at = test::positions({mm(-3.18, 2.00), mm(4.07, -2.99), mm(-3.50, 4.55), mm(10.01, -9.01),
                                              mm(4.29, 1.38), mm(1.39, -3.54), mm(-0.52, 2.07), mm(-1.52, 10.78)});
  attempts[4] = 1;
  const Plan plan = planner.plan(mm(8.41, 5.58), at, test::allSeen(8), attempts);
  for (const TaskStep& step : plan.steps) {
    if (step.kind != StepKind::kPush) continue;
    EXPECT_GE(polylineLength(step.points), settings.min_push_m) << scene.objects[static_cast<size_t>(step.object)].id;
  }
}

TEST_F(TaskPlannerTest, AnObjectOutOfAttemptsIsGivenUpAndAFinishedTaskIsDone) {
  Scene scene;
  scene.objects = {test::object(rig, "r1", ObjectColour::kRed, 2.0)};
  ManipulationTask task;
  task.kind = ManipulationKind::kArrange;
  task.targets = {{0, mm(8, 0)}};
  const TaskGoals goals(scene, task);
  TaskPlanner planner(rig, scene, goals, settings);
  attempts[0] = settings.max_attempts;
  const Plan given_up = planner.plan(mm(-15, 0), test::positions({mm(-8, 0)}), test::allSeen(1), attempts);
  EXPECT_EQ(given_up.status, Plan::Status::kStuck);
  EXPECT_NE(given_up.reason.find("given up"), std::string::npos) << given_up.reason;
  EXPECT_EQ(planner.plan(mm(-15, 0), test::positions({mm(8.1, 0)}), test::allSeen(1), attempts).status,
            Plan::Status::kDone);
  // Not seen: neither done nor planned for.
  const Plan unseen = planner.plan(mm(-15, 0), test::positions({mm(8.1, 0)}), test::allSeen(0), {});
  EXPECT_EQ(unseen.status, Plan::Status::kStuck);
  EXPECT_NE(unseen.reason.find("not in view"), std::string::npos);
}

TEST_F(TaskPlannerTest, APileHasPlacesOnlyWhereNoObstacleReaches) {
  Scene scene;
  scene.objects = {test::object(rig, "r1", ObjectColour::kRed, 2.0)};
  scene.obstacles = {test::wall(mm(-20, -12), mm(20, -12), 2.0)};
  ManipulationTask task;
  SortGoal goal{{mm(0, -12), 6e-3}, {}};
  task.goals = {goal};
  const TaskGoals goals(scene, task);
  TaskPlanner planner(rig, scene, goals, settings);
  const std::vector<Vec2> places = planner.pilePlaces(task.goals[0].region, 1e-3);
  ASSERT_FALSE(places.empty());
  for (const Vec2& q : places) {
    EXPECT_TRUE(task.goals[0].region.contains(q));
    EXPECT_GE(sweptGap(q, q, 1e-3, scene.obstacles), settings.push_clearance_m - 1e-9);
  }
  Region inside_wall{mm(0, -12), 1e-3};
  EXPECT_TRUE(planner.pilePlaces(inside_wall, 1e-3).empty());
}

TEST_F(TaskPlannerTest, AnObjectTheDropletCannotGetBehindIsFirstMovedToWhereItCan) {
  // The sort round a wall and a post (scenarios/manip-sort-obstacles.yaml): y1 lies 5 mm right
  // of the wall, which leaves the droplet no room behind it towards its pile on the right, and
  // below it the camera's view ends. Pushes that only bring it nearer walk it down into that
  // corner; it must go up, past the wall's end, first.
  Scene scene;
  scene.objects = {test::object(rig, "y1", ObjectColour::kYellow, 3.0)};
  scene.obstacles = {test::wall(mm(-9, -16), mm(-9, -2), 1.0), test::post(mm(9, -5), 3.0)};
  ManipulationTask task;
  task.goals = {SortGoal{{mm(16, -10), 5e-3}, {}}};
  const TaskGoals goals(scene, task);
  TaskPlanner planner(rig, scene, goals, settings);
  ObjectPositions at = test::positions({mm(-3.84, -3.1)});
  Vec2 droplet = mm(-3, 6);
  int pushes = 0;
  for (; pushes < 6 && !goals.inGoal(0, at); ++pushes) {
    const Plan plan = planner.plan(droplet, at, test::allSeen(1), attempts);
    ASSERT_EQ(plan.status, Plan::Status::kSteps) << "push " << pushes << ": " << plan.reason;
    const TaskStep& push = plan.steps.back();
    ASSERT_EQ(push.kind, StepKind::kPush);
    // The first push, up and away from the pile, prepares the others; they take y1 to its pile.
    EXPECT_EQ(push.prepares, pushes == 0) << "push " << pushes;
    // The pushed object as far as its path, the droplet behind it.
    const Vec2 last = (push.points.back() - push.points[push.points.size() - 2]).normalized();
    at[0] = push.points.back();
    droplet = at[0] - last * (1.5e-3 + rig.droplet.footprint_radius_m + settings.staging_gap_m);
    ASSERT_GE(rig.usableView().insideDistance(at[0]), 0.0);
  }
  EXPECT_TRUE(goals.inGoal(0, at)) << "y1 at " << at[0].transpose() * 1e3 << " mm after " << pushes << " pushes";
  EXPECT_LE(pushes, 3);
}

}  // namespace
}  // namespace ferro::tasks
