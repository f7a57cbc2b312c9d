// The NMPC's optimal-control problem: every derivative against finite differences, the
// dynamics against DropletDynamics + Actuation, and the sparsity structure's consistency.

#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "ferro/model/actuation.hpp"
#include "ferro/model/droplet_dynamics.hpp"
#include "ferro/model/monopole_field_map.hpp"
#include "ferro/mpc/nmpc_problem.hpp"
#include "mpc/shooting_problem_checks.hpp"

namespace ferro::mpc {
namespace {

class NmpcProblemTest : public ::testing::TestWithParam<bool> {
 protected:
  NmpcProblemTest() : problem(rig, map, settings()) {
    problem.setInitialState(Vec2(0.011, -0.004), Vec2(0.002, 0.001));
    problem.setDisturbance(Vec2(3e-7, -2e-7));
    Currents previous;
    previous << 0.3, -0.2, 0.5, -0.1, 0.2;
    problem.setPreviousCurrents(previous);
    for (int k = 0; k <= problem.intervals(); ++k) {
      NodeReference& r = problem.reference(k);
      r.position_mm = Vec2(11.0 + 0.1 * k, -4.0 + 0.05 * k);
      r.velocity_mm_s = Vec2(2.0, 1.5);
      r.has_deformation = GetParam();
      r.axis = Vec2(std::cos(0.3 + 0.1 * k), std::sin(0.3 + 0.1 * k));
      r.field_mt = 3.5;
    }
    std::mt19937 rng(17);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    z.resize(static_cast<size_t>(problem.variableCount()));
    for (int k = 0; k < problem.intervals(); ++k) {
      for (int i = 0; i < kNumCoils; ++i) z[static_cast<size_t>(NmpcProblem::controlIndex(k) + i)] = 2.0 * u(rng);
      const int s = NmpcProblem::stateIndex(k + 1);
      z[static_cast<size_t>(s)] = 11.0 + 0.12 * k + 0.05 * u(rng);
      z[static_cast<size_t>(s + 1)] = -4.0 + 0.04 * k + 0.05 * u(rng);
      z[static_cast<size_t>(s + 2)] = 2.0 + u(rng);
      z[static_cast<size_t>(s + 3)] = 1.0 + u(rng);
    }
    lambda.resize(static_cast<size_t>(problem.constraintCount()));
    for (double& l : lambda) l = 5.0 * u(rng);
  }

  static NmpcSettings settings() {
    NmpcSettings s;
    s.steps_s = {0.02, 0.02, 0.04, 0.06};
    return s;
  }

  Rig rig = loadRig("paper");
  MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  NmpcProblem problem;
  std::vector<double> z;
  std::vector<double> lambda;
};

TEST_P(NmpcProblemTest, ObjectiveGradientMatchesFiniteDifferences) {
  shooting_checks::expectGradientMatchesFiniteDifferences(problem, z, 1e-6, 1e-5);
}

TEST_P(NmpcProblemTest, ConstraintJacobianMatchesFiniteDifferences) {
  shooting_checks::expectJacobianMatchesFiniteDifferences(problem, z, 1e-6, 1e-6);
}

TEST_P(NmpcProblemTest, LagrangianHessianMatchesFiniteDifferencesOfItsGradient) {
  shooting_checks::expectHessianMatchesFiniteDifferences(problem, z, lambda, 0.7, 1e-5, 1e-5);
}

TEST_P(NmpcProblemTest, StructuresHaveNoDuplicatesAndOnlyTheLowerTriangle) {
  shooting_checks::expectConsistentStructures(problem);
}

INSTANTIATE_TEST_SUITE_P(WithAndWithoutDeformation, NmpcProblemTest, ::testing::Bool());

TEST(NmpcProblemDynamicsTest, ConstraintsVanishOnTheModelsOwnTrajectory) {
  const Rig rig = loadRig("paper");
  const MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  NmpcSettings settings;
  settings.steps_s = {0.02, 0.04, 0.06};
  NmpcProblem problem(rig, map, settings);
  const Actuation actuation(map, rig.droplet.forceCoefficient());
  const DropletDynamics dynamics(rig.droplet.massKg(), rig.droplet.drag_n_s_per_m);
  const Vec2 disturbance(1e-7, 2e-7);
  DropletState x{Vec2(0.005, 0.002), Vec2(0.001, -0.002)};
  problem.setInitialState(x.position, x.velocity);
  problem.setDisturbance(disturbance);
  std::vector<double> z(static_cast<size_t>(problem.variableCount()));
  ActuationData data;
  for (int k = 0; k < problem.intervals(); ++k) {
    Currents u;
    u << 1.0, -0.5 * k, 0.3, 2.0, -1.0;
    Eigen::Map<Currents>(z.data() + NmpcProblem::controlIndex(k)) = u;
    actuation.evaluate(x.position, u, 0, data);
    x = dynamics.step(x, data.force + disturbance, settings.steps_s[static_cast<size_t>(k)]);
    const int s = NmpcProblem::stateIndex(k + 1);
    z[static_cast<size_t>(s)] = x.position.x() * 1e3;
    z[static_cast<size_t>(s + 1)] = x.position.y() * 1e3;
    z[static_cast<size_t>(s + 2)] = x.velocity.x() * 1e3;
    z[static_cast<size_t>(s + 3)] = x.velocity.y() * 1e3;
  }
  std::vector<double> c(static_cast<size_t>(problem.constraintCount()));
  problem.constraints(z.data(), c.data());
  for (double value : c) EXPECT_NEAR(value, 0.0, 1e-9);

  // The problem's own rollout lands on the same states.
  std::vector<double> rolled = z;
  for (int k = 1; k <= problem.intervals(); ++k) {
    for (int r = 0; r < NmpcProblem::kNx; ++r) rolled[static_cast<size_t>(NmpcProblem::stateIndex(k) + r)] = 0.0;
  }
  problem.rolloutStates(rolled.data());
  for (std::size_t i = 0; i < z.size(); ++i) EXPECT_NEAR(rolled[i], z[i], 1e-9) << i;
}

}  // namespace
}  // namespace ferro::mpc
