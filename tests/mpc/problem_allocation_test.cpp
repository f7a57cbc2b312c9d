// The NMPCs' own evaluations allocate nothing: after a first solve, the objective, gradient,
// constraints, Jacobian, Hessian and rollout of the tracking and the transport problem, at a
// new point and at the same point again, run on the data made for them and nothing else.

#include <algorithm>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "ferro/model/plant.hpp"
#include "ferro/mpc/nmpc.hpp"
#include "ferro/mpc/transport_nmpc.hpp"
#include "mpc/transport_loop.hpp"
#include "support/allocation_counter.hpp"

namespace ferro::mpc {
namespace {

/// One round of every evaluation, as Ipopt makes them: a new point, then the same one.
void evaluateAll(const ShootingProblem& problem, ShootingData& data, std::vector<double>& z,
                 const std::vector<double>& lambda, std::vector<double>& out) {
  problem.rolloutStates(data, z.data());
  out[0] = problem.objective(data, z.data(), true);
  problem.objectiveGradient(data, z.data(), false, out.data());
  problem.constraints(data, z.data(), false, out.data());
  problem.jacobianValues(data, z.data(), false, out.data());
  problem.hessianValues(data, z.data(), false, 0.7, lambda.data(), out.data());
  problem.hessianValues(data, z.data(), true, 0.7, lambda.data(), out.data());
}

long allocationsOfEvaluations(const ShootingProblem& problem) {
  const auto data = problem.createData();
  std::vector<double> z(static_cast<size_t>(problem.variableCount()), 0.0);
  for (int k = 0; k < problem.intervals(); ++k) {
    for (int i = 0; i < kNumCoils; ++i) z[static_cast<size_t>(problem.controlOffset(k) + i)] = 0.3 * (i - 2) + 0.1 * k;
  }
  const std::vector<double> lambda(static_cast<size_t>(problem.constraintCount()), 0.5);
  const auto size =
      static_cast<size_t>(std::max({problem.variableCount(), problem.jacobianNonZeros(), problem.hessianNonZeros()}));
  std::vector<double> out(size, 0.0);
  evaluateAll(problem, *data, z, lambda, out);
  // The next round at other controls, as Ipopt's next iterate: nothing is served from the cache.
  for (int k = 0; k < problem.intervals(); ++k) z[static_cast<size_t>(problem.controlOffset(k))] += 0.05;
  test_support::startCountingAllocations();
  evaluateAll(problem, *data, z, lambda, out);
  return test_support::stopCountingAllocations();
}

TEST(ProblemAllocation, TrackingProblemEvaluatesWithoutAllocatingAfterTheFirstSolve) {
  const testing::TransportSetup s;
  const std::shared_ptr<const control::Path> circle(control::makeCircle(Vec2::Zero(), 0.0132, 0.4, 0.0, 0.0));
  NmpcSettings settings;
  settings.time_budget_s = 10.0;
  Nmpc nmpc(s.rig, s.map, control::Reference(circle, control::DeformationSpec{control::DeformationMode::kRadial, 2.0}),
            settings);
  Estimate e;
  e.droplet_position = circle->sample(0.0).position;
  ASSERT_NE(nmpc.step(e, 0.0).status, control::SolveStatus::kSafeStop);
  EXPECT_EQ(allocationsOfEvaluations(nmpc.problem()), 0);
}

TEST(ProblemAllocation, TransportProblemEvaluatesWithoutAllocatingAfterTheFirstSolve) {
  const testing::TransportSetup s;
  const std::shared_ptr<const control::Path> line(control::makeLine(Vec2(0.0, 0.0), Vec2(6e-3, 0.0), 1.1e-3));
  TransportNmpc nmpc(s.rig, s.map, oneBallScene(s.rig), line, NmpcSettings{}, TransportSettings{});
  const Plant plant = s.makePlant(Vec2(-5e-3, 4e-3), Vec2(0.0, 0.0));
  ASSERT_NE(nmpc.step(exactEstimate(plant.state()), 0.0).status, control::SolveStatus::kSafeStop);
  EXPECT_EQ(allocationsOfEvaluations(nmpc.problem()), 0);
}

TEST(ProblemAllocation, AmongObjectsAndObstaclesTheTransportProblemAndANewPushAllocateNothing) {
  // Two other objects near the push's way, a wall and a post: the clearance's evaluations run on
  // the data too, and startPush only retargets.
  const testing::TransportSetup s;
  Scene scene = s.ballScene(3);
  scene.obstacles = {Obstacle{Obstacle::Kind::kWall, Vec2(-4e-3, -4.5e-3), Vec2(8e-3, -4.5e-3), 0.5e-3},
                     Obstacle{Obstacle::Kind::kPost, Vec2(-3e-3, 5e-3), Vec2(-3e-3, 5e-3), 1e-3}};
  const Plant plant =
      s.makeScenePlant(Vec2(-5e-3, 1e-3), scene, {Vec2(0.0, 0.0), Vec2(1.5e-3, 4.2e-3), Vec2(4e-3, 2.5e-3)});
  const std::shared_ptr<const control::Path> line(control::makeLine(Vec2(0.0, 0.0), Vec2(6e-3, 0.0), 1.1e-3));
  TransportNmpc nmpc(s.rig, s.map, scene, line, NmpcSettings{}, TransportSettings{});
  ASSERT_NE(nmpc.step(exactEstimate(plant.state()), 0.0).status, control::SolveStatus::kSafeStop);
  ASSERT_EQ(nmpc.problem().otherObjectCount(), 2);
  EXPECT_EQ(allocationsOfEvaluations(nmpc.problem()), 0);
  const std::shared_ptr<const control::Path> next(control::makeLine(Vec2(1.5e-3, 4.2e-3), Vec2(6e-3, 6e-3), 1.1e-3));
  test_support::startCountingAllocations();
  nmpc.startPush(next, 1, TransportSettings{}.approach.done_tolerance_m);
  EXPECT_EQ(test_support::stopCountingAllocations(), 0);
}

}  // namespace
}  // namespace ferro::mpc
