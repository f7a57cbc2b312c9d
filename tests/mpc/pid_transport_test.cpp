// The paper's transport state machine on the PID baseline, in closed loop with the plant: the
// push does what the critical angle predicts, a short line completes, a ball that is knocked
// away is approached again and still brought to the end, and a second push of another object
// (PushController::startPush) follows the first.

#include <cmath>
#include <memory>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/plant.hpp"
#include "ferro/mpc/pid_transport.hpp"
#include "mpc/transport_loop.hpp"

namespace ferro::mpc {
namespace {

using testing::runTransport;

using TransportRig = testing::TransportSetup;

/// Pushes along +x for `push_s` with the long axis held at theta from +y; returns the ball's
/// change of offset from the droplet's line (y = 0), starting `d` off it.
double lateralDrift(double theta, double d, double push_s) {
  TransportRig s;
  const double speed = 1e-3;
  // The droplet starts on its line, far enough behind the ball to be clear of it at any angle.
  Plant plant = s.makePlant(Vec2(-5e-3, 0.0), Vec2(0.0, d));
  control::DeformationSpec deformation;
  deformation.mode = control::DeformationMode::kFixed;
  deformation.sigma = 2.0;
  deformation.angle_rad = std::atan2(pushAxis(theta, Vec2::UnitX()).y(), pushAxis(theta, Vec2::UnitX()).x());
  std::shared_ptr<const control::Path> line(control::makeLine(Vec2(-5e-3, 0.0), Vec2(20e-3, 0.0), speed));
  PidBaseline pid(s.rig, s.map, control::Reference(line, deformation), paperPidSettings(s.rig));
  while (plant.state().t_s < push_s) {
    const control::Command& c = pid.step(exactEstimate(plant.state()), plant.state().t_s);
    plant.step(c.currents, s.rig.cycle_s);
  }
  EXPECT_GT(plant.state().ball_position.x(), 0.5e-3) << "the ball was not pushed";
  return plant.state().ball_position.y() - d;
}

TEST(PidTransportPush, TheBallMovesTheWayTheCriticalAngleSays) {
  // d = 0.6 mm, sigma = 2: the convergent angles are ≈ 7°..83° (eq. (12)).
  const Footprint f = Footprint::fromSigma(Vec2::Zero(), Vec2::UnitX(), 2.0, 2.5e-3);
  const double d = 0.6e-3;
  double t1 = 0.0, t2 = 0.0;
  ASSERT_TRUE(criticalAngles(d, f.a, f.b, t1, t2));
  EXPECT_LT(lateralDrift(0.5 * (t1 + t2), d, 8.0), -0.2e-3);
  EXPECT_GT(lateralDrift(-0.5 * (t1 + t2), -d, 8.0), 0.2e-3);
  EXPECT_GT(lateralDrift(0.0, d, 8.0), 0.2e-3);
}

PidTransport makeController(const TransportRig& s, std::shared_ptr<const control::Path> path) {
  return PidTransport(s.rig, s.map, oneBallScene(s.rig), std::move(path), paperPidSettings(s.rig), TransportSettings{});
}

TEST(PidTransport, ShortLineCompletes) {
  TransportRig s;
  std::shared_ptr<const control::Path> line(control::makeLine(Vec2(0.0, 0.0), Vec2(6e-3, 0.0), 1.1e-3));
  Plant plant = s.makePlant(Vec2(-5e-3, 4e-3), Vec2(0.0, 0.0));
  PidTransport controller = makeController(s, line);
  const auto result =
      runTransport(plant, controller, *line, 20.0, [&] { return controller.state() == PidTransport::State::kDone; });
  ASSERT_TRUE(result.done);
  EXPECT_EQ(controller.approaches(), 1);
  EXPECT_LT(result.max_cross_track_m, 0.5e-3);
  EXPECT_NEAR(result.ball.x(), 6e-3, 0.3e-3);
  EXPECT_LE(result.max_current_a, s.rig.coils.max_current_a);
}

TEST(PidTransport, ItsCommandsCarryThePapersPhasesInOrder) {
  TransportRig s;
  std::shared_ptr<const control::Path> line(control::makeLine(Vec2(0.0, 0.0), Vec2(6e-3, 0.0), 1.1e-3));
  Plant plant = s.makePlant(Vec2(-5e-3, 4e-3), Vec2(0.0, 0.0));
  PidTransport controller = makeController(s, line);
  std::vector<control::TaskPhase> seen;
  while (plant.state().t_s < 20.0 && controller.state() != PidTransport::State::kDone) {
    const control::Command& c = controller.step(exactEstimate(plant.state()), plant.state().t_s);
    ASSERT_EQ(c.phase, phaseOf(controller.state()));
    if (seen.empty() || seen.back() != c.phase) seen.push_back(c.phase);
    EXPECT_TRUE(c.predicted_ball.empty());  // the PID plans nothing
    plant.step(c.currents, s.rig.cycle_s);
  }
  // A, then B and C in turn (each push is one step), then done.
  ASSERT_GE(seen.size(), 4u);
  EXPECT_EQ(seen[0], control::TaskPhase::kApproach);
  EXPECT_EQ(seen[1], control::TaskPhase::kAdjust);
  EXPECT_EQ(seen[2], control::TaskPhase::kPush);
  for (std::size_t i = 1; i + 1 < seen.size(); ++i) {
    EXPECT_TRUE(seen[i] == control::TaskPhase::kAdjust || seen[i] == control::TaskPhase::kPush);
  }
  EXPECT_EQ(seen.back(), control::TaskPhase::kDone);
}

TEST(PidTransport, DetachedBallIsApproachedAgainAndStillBroughtToTheEnd) {
  TransportRig s;
  std::shared_ptr<const control::Path> line(control::makeLine(Vec2(0.0, 0.0), Vec2(14e-3, 0.0), 1.1e-3));
  Plant plant = s.makePlant(Vec2(-5e-3, 0.0), Vec2(0.0, 0.0));
  PidTransport controller = makeController(s, line);
  bool knocked = false;
  const auto knock = s.knockBallOnce(knocked);
  const auto result = runTransport(
      plant, controller, *line, 40.0, [&] { return controller.state() == PidTransport::State::kDone; }, knock);
  ASSERT_TRUE(knocked);
  ASSERT_TRUE(result.done);
  EXPECT_EQ(controller.approaches(), 2);
  EXPECT_NEAR(result.ball.x(), 14e-3, 0.3e-3);
  EXPECT_NEAR(result.ball.y(), 0.0, 0.5e-3);
}

TEST(PidTransport, StartPushRetargetsAnotherObjectAndBothArrive) {
  TransportRig s;
  const Scene scene = s.ballScene(2);
  Plant plant = s.makeScenePlant(Vec2(-5e-3, 3e-3), scene, {Vec2(0.0, 0.0), Vec2(0.0, -9e-3)});
  std::shared_ptr<const control::Path> first(control::makeLine(Vec2(0.0, 0.0), Vec2(4e-3, 0.0), 1.1e-3));
  std::shared_ptr<const control::Path> second(control::makeLine(Vec2(0.0, -9e-3), Vec2(4e-3, -9e-3), 1.1e-3));
  PidTransport controller(s.rig, s.map, scene, first, paperPidSettings(s.rig), TransportSettings{});
  const auto runUntilDone = [&](double until_s) {
    testing::Displacements moved(plant.state());
    while (plant.state().t_s < until_s && controller.state() != PidTransport::State::kDone) {
      const control::Command& c = controller.step(exactEstimate(plant.state()), plant.state().t_s);
      plant.step(c.currents, s.rig.cycle_s);
      moved.update(plant.state());
    }
    return moved;
  };
  runUntilDone(20.0);
  ASSERT_EQ(controller.state(), PidTransport::State::kDone);
  const Vec2 first_at = plant.state().objects[0].position;
  EXPECT_NEAR(first_at.x(), 4e-3, 0.3e-3);

  const double fine_m = 0.05e-3;
  EXPECT_THROW(controller.startPush(second, 2, fine_m), std::invalid_argument);
  EXPECT_THROW(controller.startPush(second, 1, -fine_m), std::invalid_argument);
  EXPECT_EQ(controller.task().object(), 0);
  // Done finer than the settings' 0.2 mm, as an arrange's pushes are (docs/tasks.md).
  controller.startPush(second, 1, fine_m);
  EXPECT_EQ(controller.state(), PidTransport::State::kApproach);
  EXPECT_EQ(controller.task().object(), 1);
  const testing::Displacements moved = runUntilDone(plant.state().t_s + 25.0);
  ASSERT_EQ(controller.state(), PidTransport::State::kDone);
  EXPECT_EQ(controller.approaches(), 1);
  EXPECT_NEAR(plant.state().objects[1].position.x(), 4e-3 - 0.5 * fine_m, 0.5 * fine_m + 0.02e-3);
  EXPECT_NEAR(plant.state().objects[1].position.y(), -9e-3, 0.5e-3);
  EXPECT_LT(moved.max_m[0], 0.5e-3);
}

}  // namespace
}  // namespace ferro::mpc
