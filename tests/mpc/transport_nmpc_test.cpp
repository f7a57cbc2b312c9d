// The contact-aware transport NMPC in closed loop with the plant: a short line completes with
// the ball near its path, a ball knocked away is approached again, and a solve that fails or runs
// out of time falls back to the previous plan. Among other objects (issue 15) a push leaves them
// where they were, and a second push of another object follows the first. The solves get all the time they need here
// (the wall-clock budget is for the rig, and would make the tests depend on the machine's load).

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/plant.hpp"
#include "ferro/mpc/transport_nmpc.hpp"
#include "mpc/transport_loop.hpp"

namespace ferro::mpc {
namespace {

using testing::runTransport;

struct TransportRig : testing::TransportSetup {
  std::shared_ptr<const control::Path> line{control::makeLine(Vec2(0.0, 0.0), Vec2(6e-3, 0.0), 1.1e-3)};

  std::unique_ptr<TransportNmpc> makeController(std::shared_ptr<const control::Path> path, const Scene& scene = Scene{},
                                                const TransportSettings& transport = unbounded()) const {
    NmpcSettings nmpc;
    nmpc.cold_time_budget_s = 10.0;
    return std::make_unique<TransportNmpc>(rig, map, scene.objects.empty() ? oneBallScene(rig) : scene, std::move(path),
                                           nmpc, transport);
  }

  static TransportSettings unbounded() {
    TransportSettings transport;
    transport.nmpc.time_budget_s = 10.0;
    return transport;
  }
};

TEST(TransportNmpc, ShortLineCompletesWithTheBallOnItsPath) {
  TransportRig s;
  Plant plant = s.makePlant(Vec2(-5e-3, 4e-3), Vec2(0.0, 0.0));
  const auto controller = s.makeController(s.line);
  const auto result =
      runTransport(plant, *controller, *s.line, 12.0, [&] { return controller->mode() == TransportNmpc::Mode::kDone; });
  ASSERT_TRUE(result.done);
  EXPECT_EQ(controller->approaches(), 1);
  EXPECT_LT(result.max_cross_track_m, 0.2e-3);
  EXPECT_NEAR(result.ball.x(), 6e-3, 0.3e-3);
  EXPECT_LE(result.max_current_a, s.rig.coils.max_current_a);
  // At the path's pace: 6 mm at 1.1 mm/s after an approach of a couple of seconds.
  EXPECT_GT(result.done_s, 5.0);
  EXPECT_LT(result.done_s, 10.0);
  EXPECT_EQ(controller->fallbacks(), 0);
}

TEST(TransportNmpc, DetachedBallIsApproachedAgainAndStillBroughtToTheEnd) {
  TransportRig s;
  std::shared_ptr<const control::Path> line(control::makeLine(Vec2(0.0, 0.0), Vec2(14e-3, 0.0), 1.1e-3));
  Plant plant = s.makePlant(Vec2(-5e-3, 0.0), Vec2(0.0, 0.0));
  const auto controller = s.makeController(line);
  bool knocked = false;
  const auto knock = s.knockBallOnce(knocked);
  const auto result = runTransport(
      plant, *controller, *line, 20.0, [&] { return controller->mode() == TransportNmpc::Mode::kDone; }, knock);
  ASSERT_TRUE(knocked);
  ASSERT_TRUE(result.done);
  EXPECT_EQ(controller->approaches(), 2);
  EXPECT_NEAR(result.ball.x(), 14e-3, 0.3e-3);
  EXPECT_NEAR(result.ball.y(), 0.0, 0.3e-3);
}

// The offset line's deadlock (paper profile, seed 3, 2026-12-25): the ball knocked 5 mm off its
// path, the droplet beside it and upstream along the tangent. Pushed along the tangent, the
// droplet stayed there, "behind" the ball and in touch by the detach rule, for the rest of the
// run; pushed back towards the path, it goes round the ball and brings it back.
TEST(TransportNmpc, ABallKnockedFarOffItsPathIsPushedBackOntoIt) {
  TransportRig s;
  std::shared_ptr<const control::Path> line(control::makeLine(Vec2(-10e-3, 0.0), Vec2(10e-3, 0.0), 1.1e-3));
  Plant plant = s.makePlant(Vec2(-1.8e-3, 0.5e-3), Vec2(0.3e-3, 4.9e-3));
  const auto controller = s.makeController(line);
  const auto result =
      runTransport(plant, *controller, *line, 30.0, [&] { return controller->mode() == TransportNmpc::Mode::kDone; });
  ASSERT_TRUE(result.done);
  EXPECT_NEAR(result.ball.x(), 10e-3, 0.3e-3);
  EXPECT_NEAR(result.ball.y(), 0.0, 0.3e-3);
}

TEST(TransportNmpc, FailedOrLateSolvesFallBackToThePreviousPlan) {
  TransportRig s;
  Plant plant = s.makePlant(Vec2(-5e-3, 0.0), Vec2(0.0, 0.0));
  const auto controller = s.makeController(s.line);
  for (int k = 0; k < 150; ++k) {
    const control::Command& c = controller->step(exactEstimate(plant.state()), plant.state().t_s);
    ASSERT_FALSE(c.fallback);
    plant.step(c.currents, s.rig.cycle_s);
  }
  ASSERT_EQ(controller->mode(), TransportNmpc::Mode::kPush);
  controller->timeOutNextSolve();
  const control::Command& late = controller->step(exactEstimate(plant.state()), plant.state().t_s);
  EXPECT_EQ(late.status, control::SolveStatus::kTimeout);
  EXPECT_TRUE(late.fallback);
  EXPECT_GT(late.currents.cwiseAbs().maxCoeff(), 0.0);
  plant.step(late.currents, s.rig.cycle_s);
  controller->failNextSolve();
  const control::Command& failed = controller->step(exactEstimate(plant.state()), plant.state().t_s);
  EXPECT_EQ(failed.status, control::SolveStatus::kFailed);
  EXPECT_TRUE(failed.fallback);
  EXPECT_EQ(controller->fallbacks(), 2);
  plant.step(failed.currents, s.rig.cycle_s);
  // And the next solve is back to normal, warm from the plan.
  const control::Command& next = controller->step(exactEstimate(plant.state()), plant.state().t_s);
  EXPECT_FALSE(next.fallback);
  EXPECT_GT(next.iterations, 0);
}

TEST(TransportNmpc, ItsCommandsCarryThePhaseAndABallPlanThePlantFollows) {
  TransportRig s;
  std::shared_ptr<const control::Path> line(control::makeLine(Vec2(0.0, 0.0), Vec2(10e-3, 0.0), 1.1e-3));
  Plant plant = s.makePlant(Vec2(-5e-3, 0.0), Vec2(0.0, 0.0));
  const auto controller = s.makeController(line);
  const int n = controller->problem().intervals();
  const double horizon_s = controller->problem().grid().nodeOffset(n);
  const auto step = [&] {
    const control::Command& c = controller->step(exactEstimate(plant.state()), plant.state().t_s);
    EXPECT_EQ(c.phase, phaseOf(controller->mode()));
    plant.step(c.currents, s.rig.cycle_s);
    return c;
  };
  bool approached = false;
  double pushing_since_s = -1.0;
  // A second into the push: the plan is one of pushing.
  while (plant.state().t_s < 10.0 && (pushing_since_s < 0.0 || plant.state().t_s < pushing_since_s + 1.0)) {
    const control::Command c = step();
    approached = approached || c.phase == control::TaskPhase::kApproach;
    if (c.phase == control::TaskPhase::kPush && pushing_since_s < 0.0) pushing_since_s = plant.state().t_s;
  }
  ASSERT_TRUE(approached);
  ASSERT_GE(pushing_since_s, 0.0) << "the push never began";
  const Vec2 ball_now = plant.state().ball_position;
  const control::Command planned = step();
  ASSERT_EQ(planned.phase, control::TaskPhase::kPush);
  ASSERT_EQ(planned.predicted_ball.size(), static_cast<size_t>(n + 1));
  EXPECT_EQ(planned.predicted_ball, controller->predictedBall());
  // x_0 is the ball as seen (exact, no latency here); the plan pushes it on along the line.
  EXPECT_LT((planned.predicted_ball.front() - ball_now).norm(), 1e-9);
  const Vec2 planned_move = planned.predicted_ball.back() - planned.predicted_ball.front();
  EXPECT_GT(planned_move.x(), 0.3 * 1.1e-3 * horizon_s);
  // Where the plan has the ball at the horizon's end is where the closed loop takes it, to a
  // fraction of the push's contact distance (the droplet's plan, a ball's radius and more
  // behind, would be far off).
  const long cycles = std::lround(horizon_s / s.rig.cycle_s) - 1;
  for (long k = 0; k < cycles; ++k) step();
  EXPECT_LT((plant.state().ball_position - planned.predicted_ball.back()).norm(), 0.3e-3)
      << "planned " << planned.predicted_ball.back().transpose() << ", reached "
      << plant.state().ball_position.transpose();
  EXPECT_GT((planned.predicted.back() - planned.predicted_ball.back()).norm(), 1e-3);
}

TEST(TransportNmpc, NoBallOrALostDropletIsASafeStop) {
  TransportRig s;
  const auto controller = s.makeController(s.line);
  Plant plant = s.makePlant(Vec2(-5e-3, 0.0), Vec2(0.0, 0.0));
  Estimate e = exactEstimate(plant.state());
  // has_ball mirrors object 0, the one pushed.
  e.has_ball = false;
  e.objects[0].tracked = false;
  EXPECT_EQ(controller->step(e, 0.0).status, control::SolveStatus::kSafeStop);
  EXPECT_EQ(controller->step(e, 0.0).currents, Currents::Zero());
  e = exactEstimate(plant.state());
  e.lost = true;
  EXPECT_EQ(controller->step(e, 0.0).status, control::SolveStatus::kSafeStop);
}

/// Runs `controller` on `plant` until it is done with its push or `until_s`; the others' (and
/// the pushed one's) displacements from where they were at the start.
testing::Displacements pushUntilDone(Plant& plant, TransportNmpc& controller, double until_s) {
  testing::Displacements moved(plant.state());
  while (plant.state().t_s < until_s && controller.mode() != TransportNmpc::Mode::kDone) {
    const control::Command& c = controller.step(exactEstimate(plant.state()), plant.state().t_s);
    plant.step(c.currents, plant.rig().cycle_s);
    moved.update(plant.state());
  }
  return moved;
}

/// Object 0 pushed 6 mm along +x between two others that the pushing droplet, its long axis
/// across the path (3.54 mm each side at sigma = 2), would overlap if it pushed on the path's
/// line: object 1 above the path by 0.34 mm, object 2 below it by 0.54 mm. Blind to them, the
/// push moves both by more than 0.5 mm (the next test); the clearance keeps 0.3 mm or more
/// between them and the footprint, narrowing it (sigma down to ≈ 1.1), tilting it and passing
/// them off-centre.
struct ThreeBalls : TransportRig {
  Scene scene = ballScene(3);
  std::vector<Vec2> at{Vec2(0.0, 0.0), Vec2(1.5e-3, 4.2e-3), Vec2(3.5e-3, -4.0e-3)};
};

TEST(TransportNmpcScene, APushAmongOthersLeavesThemWhereTheyWere) {
  ThreeBalls s;
  Plant plant = s.makeScenePlant(Vec2(-5e-3, 4e-3), s.scene, s.at);
  const auto controller = s.makeController(s.line, s.scene);
  const testing::Displacements moved = pushUntilDone(plant, *controller, 14.0);
  ASSERT_EQ(controller->mode(), TransportNmpc::Mode::kDone);
  EXPECT_NEAR(plant.state().objects[0].position.x(), 6e-3, 0.3e-3);
  EXPECT_NEAR(plant.state().objects[0].position.y(), 0.0, 0.3e-3);
  EXPECT_LT(moved.max_m[1], 0.5e-3);
  EXPECT_LT(moved.max_m[2], 0.5e-3);
  EXPECT_EQ(controller->approaches(), 1);
  EXPECT_EQ(controller->problem().otherObjectCount(), 2);
}

TEST(TransportNmpcScene, WithoutTheClearanceTheSamePushDisturbsTheOthers) {
  // What makes the test above mean something: the same push, blind to the others, moves them.
  ThreeBalls s;
  Plant plant = s.makeScenePlant(Vec2(-5e-3, 4e-3), s.scene, s.at);
  TransportSettings blind = TransportRig::unbounded();
  blind.nmpc.weights.droplet_clearance_per_mm2 = 0.0;
  blind.nmpc.weights.ball_clearance_per_mm2 = 0.0;
  const auto controller = s.makeController(s.line, s.scene, blind);
  const testing::Displacements moved = pushUntilDone(plant, *controller, 14.0);
  EXPECT_GT(std::max(moved.max_m[1], moved.max_m[2]), 0.5e-3);
}

TEST(TransportNmpcScene, StartPushRetargetsAnotherObjectAndBothArrive) {
  TransportRig s;
  const Scene scene = s.ballScene(2);
  Plant plant = s.makeScenePlant(Vec2(-5e-3, 3e-3), scene, {Vec2(0.0, 0.0), Vec2(0.0, -9e-3)});
  std::shared_ptr<const control::Path> first(control::makeLine(Vec2(0.0, 0.0), Vec2(5e-3, 0.0), 1.1e-3));
  std::shared_ptr<const control::Path> second(control::makeLine(Vec2(0.0, -9e-3), Vec2(5e-3, -9e-3), 1.1e-3));
  const auto controller = s.makeController(first, scene);
  pushUntilDone(plant, *controller, 12.0);
  ASSERT_EQ(controller->mode(), TransportNmpc::Mode::kDone);
  const Vec2 first_at = plant.state().objects[0].position;
  EXPECT_NEAR(first_at.x(), 5e-3, 0.3e-3);

  // The second push is done finer than the settings' 0.2 mm, as an arrange's are (docs/tasks.md).
  const double fine_m = 0.1e-3;
  controller->startPush(second, 1, fine_m);
  EXPECT_EQ(controller->mode(), TransportNmpc::Mode::kApproach);
  EXPECT_EQ(controller->task().object(), 1);
  EXPECT_EQ(controller->approaches(), 0);
  // The first solve of the new push starts cold, from the pseudo-inverse: a plan, not a stop.
  const control::Command& c = controller->step(exactEstimate(plant.state()), plant.state().t_s);
  EXPECT_NE(c.status, control::SolveStatus::kSafeStop);
  plant.step(c.currents, s.rig.cycle_s);
  const testing::Displacements moved = pushUntilDone(plant, *controller, plant.state().t_s + 14.0);
  ASSERT_EQ(controller->mode(), TransportNmpc::Mode::kDone);
  EXPECT_EQ(controller->approaches(), 1);
  EXPECT_NEAR(plant.state().objects[1].position.x(), 5e-3 - 0.5 * fine_m, 0.5 * fine_m + 0.02e-3);
  EXPECT_NEAR(plant.state().objects[1].position.y(), -9e-3, 0.3e-3);
  EXPECT_TRUE(controller->task().done());
  // The first object stays where the first push left it.
  EXPECT_LT((plant.state().objects[0].position - first_at).norm(), 0.5e-3);
  EXPECT_LT(moved.max_m[0], 0.5e-3);
}

TEST(TransportNmpcScene, StartPushRefusesAnObjectOutsideTheSceneAPathWithoutAnEndAndNoTolerance) {
  TransportRig s;
  const auto controller = s.makeController(s.line, s.ballScene(2));
  const double done_m = TransportSettings{}.approach.done_tolerance_m;
  EXPECT_THROW(controller->startPush(s.line, 2, done_m), std::invalid_argument);
  EXPECT_THROW(controller->startPush(s.line, -1, done_m), std::invalid_argument);
  EXPECT_THROW(controller->startPush(nullptr, 1, done_m), std::invalid_argument);
  std::shared_ptr<const control::Path> endless(control::makeCircle(Vec2::Zero(), 5e-3, 0.2, 0.0, 0.0));
  EXPECT_THROW(controller->startPush(endless, 1, done_m), std::invalid_argument);
  EXPECT_THROW(controller->startPush(s.line, 1, 0.0), std::invalid_argument);
  EXPECT_THROW(controller->startPush(s.line, 1, std::nan("")), std::invalid_argument);
  // A refused push changes nothing.
  EXPECT_EQ(controller->task().object(), 0);
  EXPECT_THROW(TransportNmpc(s.rig, s.map, Scene{}, s.line, NmpcSettings{}, TransportSettings{}),
               std::invalid_argument);
}

}  // namespace
}  // namespace ferro::mpc
