// The approach both transport controllers share: which way the ball is pushed, and with it where
// the staging point is and what "behind the ball" means. Along the path's tangent for the paper's
// state machine; turned back towards the path for a ball off it, for the NMPC.

#include <cmath>
#include <memory>

#include <gtest/gtest.h>

#include "ferro/model/estimate.hpp"
#include "ferro/mpc/ball_task.hpp"

namespace ferro::mpc {
namespace {

struct BallOffItsPath {
  Rig rig = loadRig("paper");
  std::shared_ptr<const control::Path> line{control::makeLine(Vec2(-10e-3, 0.0), Vec2(10e-3, 0.0), 1.1e-3)};

  /// A task that has seen the ball at `ball` and the droplet at `droplet`, stretched to push.
  BallTask seen(double return_lookahead_m, const Vec2& droplet, const Vec2& ball, double dead_band_m = 0.0) const {
    TransportApproachSettings settings;
    settings.return_lookahead_m = return_lookahead_m;
    settings.return_dead_band_m = dead_band_m;
    BallTask task(rig, line, settings, 1.8e-3, 0, 0.5 * rig.ball.diameter_m);
    Estimate e;
    e.droplet_position = droplet;
    e.droplet_sigma = settings.push_sigma;
    e.droplet_axis = Vec2::UnitY();
    e.object_count = 1;
    e.objects[0].tracked = true;
    e.objects[0].position = ball;
    e.objects[0].velocity.setZero();
    EXPECT_TRUE(task.observe(e, 0.0));
    return task;
  }
};

TEST(BallTask, WithoutALookaheadTheBallIsPushedAlongThePathsTangent) {
  const BallOffItsPath s;
  const BallTask task = s.seen(0.0, Vec2(-2e-3, 0.5e-3), Vec2(0.0, 5e-3));
  EXPECT_NEAR((task.pushDirection() - Vec2::UnitX()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(task.stagingPoint().y(), 5e-3, 1e-12);
  // Beside the ball, 2 mm upstream along the tangent: "behind" it, although a push from there
  // cannot bring it back to its path.
  EXPECT_TRUE(task.behind());
}

TEST(BallTask, WithALookaheadABallOffItsPathIsPushedBackTowardsIt) {
  const BallOffItsPath s;
  const double lookahead = 2e-3, offset = 5e-3;
  const BallTask task = s.seen(lookahead, Vec2(-2e-3, 0.5e-3), Vec2(0.0, offset));
  // Towards the path point 2 mm ahead of the ball's nearest one: atan(d / lookahead) off the tangent.
  const Vec2 expected = Vec2(lookahead, -offset).normalized();
  EXPECT_NEAR((task.pushDirection() - expected).norm(), 0.0, 1e-12);
  // The staging point lies behind the ball on that line, on the far side from the path.
  const Vec2 staging = task.stagingPoint();
  EXPECT_NEAR((staging - Vec2(0.0, offset)).normalized().dot(expected), -1.0, 1e-12);
  EXPECT_GT(staging.y(), offset);
  // The droplet beside the ball on the path's side is not behind it: the push is given up and the
  // ball approached again from the staging point.
  EXPECT_FALSE(task.behind());
  const BallTask above = s.seen(lookahead, Vec2(-1e-3, 8e-3), Vec2(0.0, offset));
  EXPECT_TRUE(above.behind());
}

TEST(BallTask, ABallOnItsPathIsPushedAlongItWithOrWithoutALookahead) {
  const BallOffItsPath s;
  const BallTask task = s.seen(2e-3, Vec2(-4e-3, 0.0), Vec2(0.0, 0.0));
  EXPECT_NEAR((task.pushDirection() - Vec2::UnitX()).norm(), 0.0, 1e-12);
}

TEST(BallTask, WithinItsDeadBandABallIsPushedAlongThePathAndBeyondItByTheExcess) {
  const BallOffItsPath s;
  const double lookahead = 2e-3, band = 0.5e-3;
  const BallTask near = s.seen(lookahead, Vec2(-4e-3, 0.0), Vec2(0.0, 0.4e-3), band);
  EXPECT_NEAR((near.pushDirection() - Vec2::UnitX()).norm(), 0.0, 1e-12);
  const BallTask far = s.seen(lookahead, Vec2(-4e-3, 0.0), Vec2(0.0, -1.5e-3), band);
  EXPECT_NEAR((far.pushDirection() - Vec2(lookahead, 1e-3).normalized()).norm(), 0.0, 1e-12);
}

TEST(BallTask, ANegativeLookaheadOrDeadBandIsRefused) {
  const BallOffItsPath s;
  TransportApproachSettings settings;
  settings.return_lookahead_m = -1e-3;
  EXPECT_THROW(BallTask(s.rig, s.line, settings, 1.8e-3, 0, 1e-3), std::invalid_argument);
  settings.return_lookahead_m = 2e-3;
  settings.return_dead_band_m = -1e-3;
  EXPECT_THROW(BallTask(s.rig, s.line, settings, 1.8e-3, 0, 1e-3), std::invalid_argument);
}

}  // namespace
}  // namespace ferro::mpc
