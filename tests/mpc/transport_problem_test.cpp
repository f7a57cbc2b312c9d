// The transport NMPC's optimal-control problem: every derivative against finite differences
// with the droplet pressing on the ball, also among other objects and obstacles that both must
// keep clear of, the rollout solving the implicit contact step, and the model's prediction of
// the pushed ball against the plant's.

#include <random>
#include <vector>

#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "ferro/model/actuation.hpp"
#include "ferro/model/deformation.hpp"
#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/object_contacts.hpp"
#include "ferro/model/plant.hpp"
#include "ferro/mpc/transport_problem.hpp"
#include "mpc/shooting_problem_checks.hpp"

namespace ferro::mpc {
namespace {

/// Currents that make the field `field` and the force `force` at p (the paper's (11)).
Currents pseudoInverse(const Actuation& actuation, const Vec2& p, const Vec2& force, const Vec2& field) {
  FieldJet jet;
  actuation.map().evaluate(p, 1, jet);
  Eigen::Matrix<double, 4, 1> demand;
  demand << force, field;
  return Eigen::JacobiSVD<GMatrix>(actuation.gMatrix(jet, field), Eigen::ComputeFullU | Eigen::ComputeFullV)
      .solve(demand);
}

/// The push of the tests: the droplet behind a ball 0.3 mm left of its line, long axis across
/// the line, pushing along +x at about 1 mm/s.
struct Push {
  Rig rig = loadRig("paper");
  MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  Actuation actuation{map, rig.droplet.forceCoefficient()};
  double field_t = DeformationLaw(rig.deformation).fieldForSigma(2.0);
  Vec2 droplet = Vec2(-2.8e-3, 0.0);
  Vec2 ball = Vec2(0.0, 0.3e-3);
  Currents currents = pseudoInverse(actuation, droplet, Vec2(1.5e-6, 0.0), Vec2(0.3e-3, field_t));
};

class TransportProblemTest : public ::testing::Test {
 protected:
  explicit TransportProblemTest(const std::vector<Obstacle>& obstacles = {})
      : problem(push.rig, push.map, steps(), TransportNmpcSettings{}, 2.0, obstacles) {
    problem.setInitialState(push.droplet, Vec2(1e-3, 0.0), push.ball);
    problem.setDisturbance(Vec2(3e-8, -2e-8));
    problem.setPreviousCurrents(push.currents * 0.9);
    for (int k = 1; k <= problem.intervals(); ++k) {
      TransportNodeReference& r = problem.reference(k);
      r.ball_mm = Vec2(0.2 * k, 0.05);
      r.ball_weight << 40.0, 3.0, 3.0, 400.0;
      r.droplet_mm = Vec2(-2.6 + 0.2 * k, 0.1);
      r.droplet_weight = 2.0;
      r.droplet_velocity_mm_s = Vec2(1.0, 0.0);
      r.velocity_weight = 0.5;
      r.push_direction = Vec2(std::cos(0.1 * k), std::sin(0.1 * k));
    }
    problem.setTerminalBallWeight(400.0 * Mat2::Identity());
    problem.setGapWeight(100.0);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    z.assign(static_cast<size_t>(problem.variableCount()), 0.0);
    for (int k = 0; k < problem.intervals(); ++k) {
      for (int i = 0; i < kNumCoils; ++i) {
        z[static_cast<size_t>(TransportProblem::controlIndex(k) + i)] = push.currents(i) + 0.05 * u(rng);
      }
    }
    problem.rolloutStates(z.data());
    // Off the model's trajectory a little, so that the multipliers' terms all count.
    for (int k = 1; k <= problem.intervals(); ++k) {
      for (int i = 0; i < TransportProblem::kNx; ++i)
        z[static_cast<size_t>(TransportProblem::stateIndex(k) + i)] += 0.01 * u(rng);
    }
    lambda.resize(static_cast<size_t>(problem.constraintCount()));
    for (double& l : lambda) l = 5.0 * u(rng);
  }

  static std::vector<double> steps() { return {0.02, 0.02, 0.04, 0.06}; }

  Push push;
  TransportProblem problem;
  std::vector<double> z;
  std::vector<double> lambda;
};

TEST_F(TransportProblemTest, TheDropletPressesOnTheBall) {
  // The derivative tests below mean something only in contact.
  std::vector<double> c(static_cast<size_t>(problem.constraintCount()));
  FieldContactJet jet;
  problem.contact().evaluate(push.ball - push.droplet, Vec2(0.3e-3, push.field_t), 0, jet);
  EXPECT_LT(jet.gap_m, 0.1e-3);
  EXPECT_GT(jet.force.x(), 1e-7);
}

TEST_F(TransportProblemTest, ObjectiveGradientMatchesFiniteDifferences) {
  shooting_checks::expectGradientMatchesFiniteDifferences(problem, z, 1e-6, 1e-5);
}

TEST_F(TransportProblemTest, ConstraintJacobianMatchesFiniteDifferences) {
  shooting_checks::expectJacobianMatchesFiniteDifferences(problem, z, 1e-7, 1e-6);
}

TEST_F(TransportProblemTest, LagrangianHessianMatchesFiniteDifferencesOfItsGradient) {
  shooting_checks::expectHessianMatchesFiniteDifferences(problem, z, lambda, 0.7, 1e-6, 1e-4);
}

TEST_F(TransportProblemTest, StructuresHaveNoDuplicatesAndOnlyTheLowerTriangle) {
  shooting_checks::expectConsistentStructures(problem);
}

TEST_F(TransportProblemTest, RolloutSolvesTheImplicitStep) {
  problem.rolloutStates(z.data());
  std::vector<double> c(static_cast<size_t>(problem.constraintCount()));
  problem.constraints(z.data(), c.data());
  for (double value : c) EXPECT_NEAR(value, 0.0, 1e-9);
  // And the ball was pushed: it moved along +x.
  const int last = TransportProblem::stateIndex(problem.intervals()) + 4;
  EXPECT_GT(z[static_cast<size_t>(last)], 0.05);
}

Obstacle capsule(Obstacle::Kind kind, const Vec2& from_mm, const Vec2& to_mm, double radius_mm) {
  return Obstacle{kind, from_mm * 1e-3, to_mm * 1e-3, radius_mm * 1e-3};
}

/// The push of TransportProblemTest among three other objects, a wall below the ball's way and a
/// post ahead of it, each within reach of the droplet's footprint or the ball (or both) over the
/// horizon; the pushed object is smaller and lighter than the rig's ball.
class CrowdedTransportProblemTest : public TransportProblemTest {
 protected:
  CrowdedTransportProblemTest()
      : TransportProblemTest({capsule(Obstacle::Kind::kWall, Vec2(-1.0, -2.2), Vec2(5.0, -1.9), 0.5),
                              capsule(Obstacle::Kind::kPost, Vec2(2.0, -1.5), Vec2(2.0, -1.5), 0.5)}) {
    problem.setPushedObject(0.9e-3, 1.7e-4);
    for (const Vec2& at_mm : others_mm) problem.addOtherObject(at_mm * 1e-3, radius_mm * 1e-3);
    // Iterates off the plan: the same point moved a little, where every term is near.
    problem.rolloutStates(z.data());
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int k = 1; k <= problem.intervals(); ++k) {
      for (int i = 0; i < TransportProblem::kNx; ++i)
        z[static_cast<size_t>(TransportProblem::stateIndex(k) + i)] += 0.01 * u(rng);
    }
  }

  /// Beside the ball, above the droplet and below it.
  const std::vector<Vec2> others_mm{Vec2(1.5, 2.6), Vec2(-3.0, 4.6), Vec2(-1.5, -4.0)};
  const double radius_mm = 0.75;
};

TEST_F(CrowdedTransportProblemTest, EveryObjectAndObstacleIsNearTheDropletOrTheBall) {
  // Within 1.5 mm: inside the barrier's reach (the margin 0.5 mm and a few widths of 0.1 mm), so
  // the derivative tests below see every term.
  const TransportNmpcSettings settings;
  FieldContact footprint = problem.contact();
  const Vec2 field(0.3e-3, push.field_t);
  std::vector<Obstacle> all = problem.obstacles();
  for (const Vec2& at : others_mm) all.push_back(capsule(Obstacle::Kind::kPost, at, at, radius_mm));
  for (const Obstacle& o : all) {
    FootprintGapJet droplet;
    footprint.capsuleGap(push.droplet, field, o.from, o.to, o.radius_m, 0, droplet);
    const double ball = discCapsuleGap(push.ball, 0.9e-3, o.from, o.to, o.radius_m).gap_m;
    EXPECT_LT(std::min(droplet.gap_m, ball), settings.droplet_clearance_m + 1.0e-3) << o.from.transpose();
  }
  EXPECT_EQ(problem.otherObjectCount(), 3);
}

TEST_F(CrowdedTransportProblemTest, ObjectiveGradientMatchesFiniteDifferences) {
  shooting_checks::expectGradientMatchesFiniteDifferences(problem, z, 1e-6, 1e-5);
}

TEST_F(CrowdedTransportProblemTest, ConstraintJacobianMatchesFiniteDifferences) {
  shooting_checks::expectJacobianMatchesFiniteDifferences(problem, z, 1e-7, 1e-6);
}

TEST_F(CrowdedTransportProblemTest, LagrangianHessianMatchesFiniteDifferencesOfItsGradient) {
  shooting_checks::expectHessianMatchesFiniteDifferences(problem, z, lambda, 0.7, 1e-6, 1e-4);
}

/// The objective at z on a data of its own: a problem's parameters change between solves, and
/// a data evaluated at the same z before holds what it computed with the old ones.
double freshObjective(const TransportProblem& problem, const std::vector<double>& z) {
  return problem.objective(*problem.createData(), z.data(), true);
}

TEST_F(CrowdedTransportProblemTest, TheClearanceCostsWhereTheyAreNear) {
  // The same point without the others: cheaper by what keeping clear of them costs.
  const double crowded = freshObjective(problem, z);
  problem.clearOtherObjects();
  const double without_objects = freshObjective(problem, z);
  EXPECT_GT(crowded, without_objects + 1e-3);
  TransportProblem plain(push.rig, push.map, steps(), TransportNmpcSettings{}, 2.0);
  plain.setPushedObject(0.9e-3, 1.7e-4);
  plain.setInitialState(push.droplet, Vec2(1e-3, 0.0), push.ball);
  plain.setDisturbance(Vec2(3e-8, -2e-8));
  plain.setPreviousCurrents(push.currents * 0.9);
  for (int k = 1; k <= plain.intervals(); ++k) plain.reference(k) = problem.reference(k);
  plain.setTerminalBallWeight(400.0 * Mat2::Identity());
  plain.setGapWeight(100.0);
  EXPECT_GT(without_objects, freshObjective(plain, z) + 1e-3) << "the obstacles cost nothing";
}

TEST_F(CrowdedTransportProblemTest, AnInvalidatedDataSeesTheNewObjectsAtTheSamePoint) {
  // As the solver's data at a new solve (ShootingTnlp::beginSolve): the clearance it holds for
  // the same inputs is recomputed once the objects changed.
  const auto data = problem.createData();
  const double crowded = problem.objective(*data, z.data(), true);
  std::vector<double> g(z.size());
  problem.objectiveGradient(*data, z.data(), false, g.data());
  problem.clearOtherObjects();
  problem.addOtherObject(Vec2(-3.0e-3, 4.4e-3), radius_mm * 1e-3);
  data->invalidate();
  const double moved = problem.objective(*data, z.data(), true);
  EXPECT_NE(moved, crowded);
  EXPECT_EQ(moved, freshObjective(problem, z));
  std::vector<double> h1(static_cast<size_t>(problem.hessianNonZeros())), h2(h1.size());
  problem.hessianValues(*data, z.data(), false, 0.7, lambda.data(), h1.data());
  problem.hessianValues(*problem.createData(), z.data(), true, 0.7, lambda.data(), h2.data());
  EXPECT_EQ(h1, h2);
}

TEST_F(TransportProblemTest, FarObjectsAndObstaclesLeaveTheProblemAsItWasBitForBit) {
  // Beyond the barrier's cutoff, 20 widths past the margin: not one bit of any evaluation
  // changes, so a scene's far corner costs a push nothing.
  TransportProblem far(push.rig, push.map, steps(), TransportNmpcSettings{}, 2.0,
                       {capsule(Obstacle::Kind::kWall, Vec2(-20.0, 12.0), Vec2(20.0, 12.0), 0.5),
                        capsule(Obstacle::Kind::kPost, Vec2(15.0, -9.0), Vec2(15.0, -9.0), 1.5)});
  far.addOtherObject(Vec2(-12e-3, -10e-3), 1e-3);
  far.setInitialState(push.droplet, Vec2(1e-3, 0.0), push.ball);
  far.setDisturbance(Vec2(3e-8, -2e-8));
  far.setPreviousCurrents(push.currents * 0.9);
  for (int k = 1; k <= far.intervals(); ++k) far.reference(k) = problem.reference(k);
  far.setTerminalBallWeight(400.0 * Mat2::Identity());
  far.setGapWeight(100.0);
  EXPECT_EQ(far.objective(z.data()), problem.objective(z.data()));
  const size_t n = z.size();
  std::vector<double> g1(n), g2(n);
  far.objectiveGradient(z.data(), g1.data());
  problem.objectiveGradient(z.data(), g2.data());
  EXPECT_EQ(g1, g2);
  std::vector<double> h1(static_cast<size_t>(problem.hessianNonZeros())), h2(h1.size());
  far.hessianValues(z.data(), 0.7, lambda.data(), h1.data());
  problem.hessianValues(z.data(), 0.7, lambda.data(), h2.data());
  EXPECT_EQ(h1, h2);
}

TEST(TransportProblemPlantTest, TheBallMovesTheWayTheModelPredicts) {
  // The plant with every effect the model leaves out switched off; what remains is the time
  // step: the plant's explicit 0.5 ms sub-steps against the model's implicit 20-60 ms intervals.
  Push push;
  const PlantSettings reduced = reducedPlantSettings();
  PlantState initial;
  initial.droplet_position = push.droplet;
  initial.has_ball = true;
  initial.ball_position = push.ball;
  initial.droplet_sigma = DeformationLaw(push.rig.deformation).sigma(push.field_t);
  initial.droplet_axis = Vec2::UnitY();
  Plant plant(push.rig, reduced, initial);

  const std::vector<double> steps{0.02, 0.02, 0.02, 0.02, 0.04, 0.04, 0.04, 0.04, 0.06, 0.06, 0.06, 0.06, 0.06};
  // The plant's own contact (the controller's default is softer, on purpose).
  TransportNmpcSettings rig_contact;
  rig_contact.contact_smoothing_m = 0.0;
  TransportProblem problem(push.rig, push.map, steps, rig_contact, 2.0);
  problem.setInitialState(push.droplet, Vec2::Zero(), push.ball);
  std::vector<double> z(static_cast<size_t>(problem.variableCount()), 0.0);
  for (int k = 0; k < problem.intervals(); ++k) {
    Eigen::Map<Currents>(z.data() + TransportProblem::controlIndex(k)) = push.currents;
  }
  problem.rolloutStates(z.data());
  for (int k = 0; k < problem.intervals(); ++k) {
    plant.step(push.currents, steps[static_cast<size_t>(k)]);
    const int i = TransportProblem::stateIndex(k + 1);
    const Vec2 predicted_ball = Vec2(z[static_cast<size_t>(i + 4)], z[static_cast<size_t>(i + 5)]) * 1e-3;
    const Vec2 predicted_droplet = Vec2(z[static_cast<size_t>(i)], z[static_cast<size_t>(i + 1)]) * 1e-3;
    EXPECT_NEAR((predicted_ball - plant.state().ball_position).norm(), 0.0, 20e-6) << "interval " << k;
    EXPECT_NEAR((predicted_droplet - plant.state().droplet_position).norm(), 0.0, 20e-6) << "interval " << k;
  }
  // Over the horizon the ball went forward, and towards its side of the droplet's line.
  EXPECT_GT(plant.state().ball_position.x(), 0.2e-3);
}

}  // namespace
}  // namespace ferro::mpc
