// The contact-aware transport NMPC in closed loop with the plant: a short line completes with
// the ball near its path, a ball knocked away is approached again, and a solve that fails or runs
// out of time falls back to the previous plan. The solves get all the time they need here (the
// wall-clock budget is for the rig, and would make the tests depend on the machine's load).

#include <cmath>
#include <memory>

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

  std::unique_ptr<TransportNmpc> makeController(std::shared_ptr<const control::Path> path) const {
    NmpcSettings nmpc;
    nmpc.cold_time_budget_s = 10.0;
    TransportSettings transport;
    transport.nmpc.time_budget_s = 10.0;
    return std::make_unique<TransportNmpc>(rig, map, std::move(path), nmpc, transport);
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
  e.has_ball = false;
  EXPECT_EQ(controller->step(e, 0.0).status, control::SolveStatus::kSafeStop);
  EXPECT_EQ(controller->step(e, 0.0).currents, Currents::Zero());
  e = exactEstimate(plant.state());
  e.lost = true;
  EXPECT_EQ(controller->step(e, 0.0).status, control::SolveStatus::kSafeStop);
}

}  // namespace
}  // namespace ferro::mpc
