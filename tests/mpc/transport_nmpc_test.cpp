// The contact-aware transport NMPC in closed loop with the plant: a short line completes with
// the ball near its path, a ball knocked away is approached again, and a solve that fails or runs
// out of time falls back to the previous plan. The solves get all the time they need here (the
// wall-clock budget is for the rig, and would make the tests depend on the machine's load).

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
  const auto result = runTransport(plant, *controller, *s.line, 12.0,
                                   [&] { return controller->mode() == TransportNmpc::Mode::kDone; });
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
  const auto result = runTransport(plant, *controller, *line, 20.0,
                                   [&] { return controller->mode() == TransportNmpc::Mode::kDone; }, knock);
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
