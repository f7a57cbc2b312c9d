// The NMPC's optimal-control problem: every derivative against finite differences, the
// dynamics against DropletDynamics + Actuation, and the sparsity structure's consistency.

#include <algorithm>
#include <cmath>
#include <iterator>
#include <random>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "ferro/model/actuation.hpp"
#include "ferro/model/droplet_dynamics.hpp"
#include "ferro/model/monopole_field_map.hpp"
#include "ferro/mpc/nmpc_problem.hpp"
#include "mpc/shooting_problem_checks.hpp"

namespace ferro::mpc {
namespace {

/// What the reference asks of the axis and σ.
enum class Deformation { kNone, kWeightsOnly, kWithTolerances };

class NmpcProblemTest : public ::testing::TestWithParam<Deformation> {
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
      r.has_deformation = GetParam() != Deformation::kNone;
      r.field_axis = Vec2(std::cos(0.34 + 0.1 * k), std::sin(0.34 + 0.1 * k));
      r.field_mt = 3.5;
      if (GetParam() == Deformation::kWithTolerances) {
        r.axis_tolerance_rad = 0.05 + 0.01 * k;
        r.field_low_mt = 3.0;
        r.field_high_mt = 4.2;
      }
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
      for (int i = 0; i < NmpcProblem::kNs; ++i) z[static_cast<size_t>(NmpcProblem::slackIndex(k) + i)] = 0.3 * u(rng);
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

INSTANTIATE_TEST_SUITE_P(WithAndWithoutDeformation, NmpcProblemTest,
                         ::testing::Values(Deformation::kNone, Deformation::kWeightsOnly,
                                           Deformation::kWithTolerances));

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
  for (int k = 0; k < problem.intervals(); ++k) {
    for (int r = 0; r < NmpcProblem::kNx; ++r)
      EXPECT_NEAR(c[static_cast<size_t>(NmpcProblem::rowIndex(k) + r)], 0.0, 1e-9);
  }

  // The problem's own rollout lands on the same states, with slacks that satisfy every row.
  std::vector<double> rolled = z;
  for (int k = 1; k <= problem.intervals(); ++k) {
    for (int r = 0; r < NmpcProblem::kNx; ++r) rolled[static_cast<size_t>(NmpcProblem::stateIndex(k) + r)] = 0.0;
  }
  problem.rolloutStates(rolled.data());
  for (int k = 1; k <= problem.intervals(); ++k) {
    for (int r = 0; r < NmpcProblem::kNx; ++r) {
      const auto i = static_cast<size_t>(NmpcProblem::stateIndex(k) + r);
      EXPECT_NEAR(rolled[i], z[i], 1e-9) << i;
    }
  }
  problem.constraints(rolled.data(), c.data());
  for (double value : c) EXPECT_NEAR(value, 0.0, 1e-9);
}

/// One interval's reference asking for the field along x within `tolerance_rad` and |B| in
/// [3, 4] mT (|B_ref| 3.5 mT), and the tolerance rows' values with currents `u` held from the
/// origin.
struct ToleranceRows {
  double axis = 0.0, field = 0.0;
};

ToleranceRows toleranceRowsAt(const Currents& u, double tolerance_rad, const double (&slacks)[NmpcProblem::kNs]) {
  const Rig rig = loadRig("paper");
  const MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  NmpcSettings settings;
  settings.steps_s = {0.02};
  NmpcProblem problem(rig, map, settings);
  for (int k = 0; k <= 1; ++k) {
    NodeReference& r = problem.reference(k);
    r.has_deformation = true;
    r.field_axis = Vec2::UnitX();
    r.field_mt = 3.5;
    r.axis_tolerance_rad = tolerance_rad;
    r.field_low_mt = 3.0;
    r.field_high_mt = 4.0;
  }
  std::vector<double> z(static_cast<size_t>(problem.variableCount()), 0.0);
  Eigen::Map<Currents>(z.data()) = u;
  std::copy(std::begin(slacks), std::end(slacks), z.begin() + NmpcProblem::slackIndex(0));
  std::vector<double> c(static_cast<size_t>(problem.constraintCount()));
  problem.constraints(z.data(), c.data());
  return {c[NmpcProblem::kAxisRow], c[NmpcProblem::kFieldRow]};
}

TEST(NmpcProblemToleranceTest, APenaltyThatIsNotPositiveIsRefused) {
  const Rig rig = loadRig("paper");
  const MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  NmpcSettings settings;
  settings.weights.axis_beyond_tolerance = 0.0;
  EXPECT_THROW(NmpcProblem(rig, map, settings), std::invalid_argument);
  settings.weights.axis_beyond_tolerance = 1.0;
  settings.weights.field_beyond_band = -1.0;
  EXPECT_THROW(NmpcProblem(rig, map, settings), std::invalid_argument);
}

TEST(NmpcProblemToleranceTest, TheAxisRowIsTheAngleBeyondTheToleranceAndTheFieldRowTheBand) {
  const Rig rig = loadRig("paper");
  const MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  const Actuation actuation(map, rig.droplet.forceCoefficient());
  // Currents that make a field at the centre 10° off x, of 3.5 mT.
  const double angle = 10.0 * M_PI / 180.0;
  const Vec2 wanted = 3.5e-3 * Vec2(std::cos(angle), std::sin(angle));
  FieldJet jet;
  map.evaluate(Vec2::Zero(), 0, jet);
  const Currents u = jet.b.completeOrthogonalDecomposition().solve(wanted);
  ActuationData a;
  actuation.evaluate(Vec2::Zero(), u, 0, a);
  ASSERT_NEAR((a.b - wanted).norm(), 0.0, 1e-9);
  // Within a 15° tolerance: the row holds with e_a = 0, w_a = (sin²10° − sin²15°) (|B| = |B_ref|).
  const double within = std::pow(std::sin(angle), 2) - std::pow(std::sin(15.0 * M_PI / 180.0), 2);
  EXPECT_NEAR(toleranceRowsAt(u, 15.0 * M_PI / 180.0, {within, 0.0, 0.5, 0.0, 0.0}).axis, 0.0, 1e-9);
  // Beyond a 5° tolerance only a positive excess satisfies it: e_a = ρ_a times how far.
  const NmpcWeights weights;
  const double beyond = std::pow(std::sin(angle), 2) - std::pow(std::sin(5.0 * M_PI / 180.0), 2);
  EXPECT_GT(beyond, 0.0);
  EXPECT_NEAR(toleranceRowsAt(u, 5.0 * M_PI / 180.0, {0.0, weights.axis_beyond_tolerance * beyond, 0.5, 0.0, 0.0}).axis,
              0.0, 1e-9);
  // The opposite field is the same axis.
  EXPECT_NEAR(
      toleranceRowsAt(-u, 5.0 * M_PI / 180.0, {0.0, weights.axis_beyond_tolerance * beyond, 0.5, 0.0, 0.0}).axis, 0.0,
      1e-9);
  // |B| = 3.5 mT in [3, 4]: m = (3.5² − 3²)/(4² − 3²).
  const double band = (3.5 * 3.5 - 9.0) / 7.0;
  EXPECT_NEAR(toleranceRowsAt(u, 0.1, {0.0, 0.0, band, 0.0, 0.0}).field, 0.0, 1e-9);
  // Twice the field is above the band: the excess e_+ = ρ_m (m − 1) takes the rest.
  const double above = (7.0 * 7.0 - 9.0) / 7.0;
  EXPECT_NEAR(toleranceRowsAt(2.0 * u, 0.1, {0.0, 0.0, 1.0, weights.field_beyond_band * (above - 1.0), 0.0}).field, 0.0,
              1e-9);
}

}  // namespace
}  // namespace ferro::mpc
