#include "ferro/model/plant.hpp"

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "ferro/model/actuation.hpp"
#include "ferro/model/droplet_dynamics.hpp"
#include "ferro/model/monopole_field_map.hpp"

namespace ferro {
namespace {

Rig paperRig() { return loadRig("paper"); }

/// The defaults without the random disturbance, for tests that look at one effect exactly.
PlantSettings quietSettings() {
  PlantSettings s;
  s.disturbance_force_n = 0.0;
  return s;
}

PlantState at(const Vec2& position) {
  PlantState s;
  s.droplet_position = position;
  return s;
}

Currents single(int coil, double current) {
  Currents c = Currents::Zero();
  c[coil] = current;
  return c;
}

Vec2 coilDirection(const Rig& rig, int coil) {
  const double angle = rig.coils.angle_rad[static_cast<size_t>(coil)];
  return Vec2(std::cos(angle), std::sin(angle));
}

/// 3 L(x)/x in extended precision, straight from the definition.
double langevinRatio(double x) {
  const long double y = x;
  return static_cast<double>(3.0L * (std::cosh(y) / std::sinh(y) - 1.0L / y) / y);
}

double angleOf(const Vec2& v) { return std::atan2(v.y(), v.x()); }

TEST(Plant, ReducedForceEqualsActuation) {
  const Rig rig = paperRig();
  const MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  const Actuation actuation(map, rig.droplet.forceCoefficient());
  PlantState initial = at(Vec2(3e-3, -2e-3));
  initial.coil_currents << 1.0, -0.5, 2.0, 0.3, -1.2;
  const Plant plant(rig, reducedPlantSettings(), initial);
  ActuationData data;
  actuation.evaluate(initial.droplet_position, initial.coil_currents, 0, data);
  const Vec2 force = plant.magneticForce();
  EXPECT_GT(force.norm(), 1e-7);
  EXPECT_NEAR((force - data.force).norm(), 0.0, 1e-12 * data.force.norm());
}

TEST(Plant, ReducedTrajectoryMatchesDropletDynamics) {
  const Rig rig = paperRig();
  const MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  const Actuation actuation(map, rig.droplet.forceCoefficient());
  const DropletDynamics dynamics(rig.droplet.massKg(), rig.droplet.drag_n_s_per_m);
  const DeformationLaw law(rig.deformation);
  const PlantSettings settings = reducedPlantSettings();

  PlantState initial = at(Vec2(-4e-3, 6e-3));
  initial.droplet_velocity = Vec2(1e-3, 0.0);
  Plant plant(rig, settings, initial);
  DropletState reference{initial.droplet_position, initial.droplet_velocity};
  Currents command;
  command << 0.4, -1.5, 2.2, 0.0, 1.1;
  ActuationData data;
  const int substeps = static_cast<int>(std::lround(rig.cycle_s / settings.substep_s));
  const int cycles = 30;  // 0.6 s: well inside the dish, before the pull towards coil 3 runs away
  for (int cycle = 0; cycle < cycles; ++cycle) {
    plant.step(command, rig.cycle_s);
    for (int k = 0; k < substeps; ++k) {
      actuation.evaluate(reference.position, command, 0, data);
      reference = dynamics.step(reference, data.force, settings.substep_s);
    }
    ASSERT_NEAR((plant.state().droplet_position - reference.position).norm(), 0.0, 1e-15) << cycle;
    ASSERT_NEAR((plant.state().droplet_velocity - reference.velocity).norm(), 0.0, 1e-13) << cycle;
  }
  EXPECT_GT((reference.position - initial.droplet_position).norm(), 1e-2);
  EXPECT_LT(reference.position.norm(), 0.03);
  EXPECT_EQ(plant.state().coil_currents, command);
  // Instant shape: the law at the field the droplet sat in at the start of the last sub-step.
  actuation.evaluate(plant.state().droplet_position, command, 0, data);
  EXPECT_NEAR(plant.state().droplet_sigma, law.sigma(data.b.norm()), 1e-3);
  EXPECT_NEAR(std::abs(plant.state().droplet_axis.dot(data.b.normalized())), 1.0, 1e-6);
  EXPECT_NEAR(plant.state().t_s, cycles * rig.cycle_s, 1e-12);
}

TEST(Plant, SingleCoilPullsTheDropletTowardsIt) {
  const Rig rig = paperRig();
  for (int coil = 0; coil < kNumCoils; ++coil) {
    Plant plant(rig, quietSettings(), at(Vec2::Zero()));
    for (int cycle = 0; cycle < 50; ++cycle) plant.step(single(coil, 2.5), rig.cycle_s);
    const Vec2 moved = plant.state().droplet_position;
    EXPECT_GT(moved.norm(), 3e-3) << coil;
    EXPECT_GT(moved.dot(coilDirection(rig, coil)), 0.9999 * moved.norm()) << coil;
    // The long axis lies along the field, i.e. along the line to the coil.
    EXPECT_NEAR(std::abs(plant.state().droplet_axis.dot(coilDirection(rig, coil))), 1.0, 1e-3);
    EXPECT_GT(plant.state().droplet_sigma, 2.0);
  }
}

TEST(Plant, SaturationFollowsTheLangevinLaw) {
  const Rig rig = paperRig();
  PlantSettings linear = reducedPlantSettings();
  PlantSettings saturating = linear;
  saturating.saturating_magnetisation = true;
  const MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  // Currents at the centre span both sides of the series/direct switch (x = 0.1 near 0.58 A);
  // the last case sits 25 mm from coil 1, where |B| ≈ 17 mT.
  struct Case {
    Vec2 position;
    double current;
  };
  for (const Case& c :
       {Case{Vec2::Zero(), 0.05}, Case{Vec2::Zero(), 0.5}, Case{Vec2::Zero(), 0.57}, Case{Vec2::Zero(), 0.58},
        Case{Vec2::Zero(), 0.6}, Case{Vec2::Zero(), 2.5}, Case{Vec2(25e-3, 0.0), 2.5}}) {
    PlantState initial = at(c.position);
    initial.coil_currents = single(0, c.current);
    const Vec2 f_linear = Plant(rig, linear, initial).magneticForce();
    const Vec2 f_saturating = Plant(rig, saturating, initial).magneticForce();
    FieldJet jet;
    map.evaluate(c.position, 0, jet);
    const double x = 3.0 * (jet.b * initial.coil_currents).norm() / rig.droplet.saturation_field_t;
    EXPECT_NEAR(f_saturating.norm() / f_linear.norm(), langevinRatio(x), 1e-12) << c.current;
    EXPECT_LT(f_saturating.norm(), f_linear.norm());
    EXPECT_NEAR((f_saturating.normalized() - f_linear.normalized()).norm(), 0.0, 1e-12);
  }
  PlantState strong = at(Vec2(25e-3, 0.0));
  strong.coil_currents = single(0, 2.5);
  const double ratio =
      Plant(rig, saturating, strong).magneticForce().norm() / Plant(rig, linear, strong).magneticForce().norm();
  EXPECT_LT(ratio, 0.95);
}

TEST(Plant, FiniteSizeForceIsTheFootprintAverage) {
  const Rig rig = paperRig();
  PlantSettings settings = reducedPlantSettings();
  settings.finite_size_force = true;
  PlantState initial = at(Vec2(18e-3, 6e-3));
  initial.droplet_sigma = 3.0;
  initial.droplet_axis = Vec2(std::cos(0.5), std::sin(0.5));
  initial.coil_currents << 2.5, -1.0, 0.0, 0.5, 2.0;
  const Vec2 finite = Plant(rig, settings, initial).magneticForce();
  const Vec2 point = Plant(rig, reducedPlantSettings(), initial).magneticForce();

  // Midpoint rule in polar coordinates over the ellipse, fine enough to be the reference.
  const MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  const Actuation actuation(map, rig.droplet.forceCoefficient());
  const Footprint f = Footprint::fromSigma(initial.droplet_position, initial.droplet_axis, initial.droplet_sigma,
                                           rig.droplet.footprint_radius_m);
  const Vec2 across(-f.axis.y(), f.axis.x());
  const int nr = 200, nt = 256;
  ActuationData data;
  Vec2 average = Vec2::Zero();
  for (int i = 0; i < nr; ++i) {
    const double r = (i + 0.5) / nr;
    for (int j = 0; j < nt; ++j) {
      const double t = 2.0 * M_PI * (j + 0.5) / nt;
      const Vec2 p = f.center + f.a * r * std::cos(t) * f.axis + f.b * r * std::sin(t) * across;
      actuation.evaluate(p, initial.coil_currents, 0, data);
      average += data.force * (2.0 * r / nr / nt);
    }
  }
  EXPECT_NEAR((finite - average).norm(), 0.0, 1e-4 * average.norm());
  // The footprint matters here: the point force is measurably different.
  EXPECT_GT((point - average).norm(), 20.0 * (finite - average).norm());
}

TEST(Plant, DisabledCoilsDeliverNoCurrent) {
  const Rig rig = paperRig();
  PlantSettings settings = quietSettings();
  settings.disabled_coils = {1, 3};
  PlantState initial = at(Vec2::Zero());
  initial.coil_currents = Currents::Constant(1.0);
  Plant plant(rig, settings, initial);
  EXPECT_EQ(plant.state().coil_currents[1], 0.0);
  EXPECT_EQ(plant.state().coil_currents[3], 0.0);
  for (int cycle = 0; cycle < 10; ++cycle) {
    plant.step(Currents::Constant(2.5), rig.cycle_s);
    EXPECT_EQ(plant.state().coil_currents[1], 0.0);
    EXPECT_EQ(plant.state().coil_currents[3], 0.0);
  }
  EXPECT_NEAR(plant.state().coil_currents[0], 2.5, 1e-9);
  EXPECT_NEAR(plant.state().coil_currents[4], 2.5, 1e-9);

  // A disabled coil commanded alone moves nothing.
  Plant lone(rig, settings, at(Vec2(1e-3, 1e-3)));
  for (int cycle = 0; cycle < 10; ++cycle) lone.step(single(3, 2.5), rig.cycle_s);
  EXPECT_EQ(lone.state().droplet_position, Vec2(1e-3, 1e-3));
}

TEST(Plant, SwappedCablesDriveEachOthersCoilAndAReversedCoilsFieldPointsTheOtherWay) {
  const Rig rig = paperRig();
  PlantSettings nominal = quietSettings();
  PlantSettings wired = nominal;
  wired.swapped_coils = {{1, 2}};
  wired.inverted_coils = {3};
  const Plant right(rig, nominal, at(Vec2::Zero()));
  const Plant wrong(rig, wired, at(Vec2::Zero()));
  const Vec2 p(4e-3, -2e-3);
  FieldJet a;
  FieldJet b;
  right.trueFieldMap().evaluate(p, 2, a);
  wrong.trueFieldMap().evaluate(p, 2, b);
  // By channel: 2 drives coil 3, 3 drives coil 2, 4 carries minus its current; every derivative.
  EXPECT_EQ(b.b.col(0), a.b.col(0));
  EXPECT_EQ(b.b.col(1), a.b.col(2));
  EXPECT_EQ(b.b.col(2), a.b.col(1));
  EXPECT_EQ(b.b.col(3), -a.b.col(3));
  EXPECT_EQ(b.d1[1].col(3), -a.d1[1].col(3));
  EXPECT_EQ(b.d2[2].col(2), a.d2[2].col(1));

  // The physics the bring-up check relies on: a coil alone pulls the same whatever its wiring's
  // sign; with a second coil, the reversed one acts as the other sign of current would.
  const auto moved = [&rig](const PlantSettings& settings, const Currents& command) {
    Plant plant(rig, settings, at(Vec2(1e-3, 2e-3)));
    for (int cycle = 0; cycle < 25; ++cycle) plant.step(command, rig.cycle_s);
    return Vec2(plant.state().droplet_position - Vec2(1e-3, 2e-3));
  };
  EXPECT_NEAR((moved(wired, single(3, 1.5)) - moved(nominal, single(3, 1.5))).norm(), 0.0, 1e-12);
  EXPECT_GT(moved(nominal, single(3, 1.5)).norm(), 0.3e-3);
  Currents alike = single(0, 1.5);
  alike(3) = 1.5;
  Currents opposite = alike;
  opposite(3) = -1.5;
  EXPECT_NEAR((moved(wired, alike) - moved(nominal, opposite)).norm(), 0.0, 1e-12);
  EXPECT_GT((moved(nominal, alike) - moved(nominal, opposite)).norm(), 0.3e-3);
  // A swapped cable pulls towards the other coil.
  EXPECT_NEAR((moved(wired, single(1, 1.5)) - moved(nominal, single(2, 1.5))).norm(), 0.0, 1e-12);

  // Each channel still measures what it drives (the DSP's shunt sits before the cable).
  Plant driven(rig, wired, at(Vec2::Zero()));
  for (int cycle = 0; cycle < 10; ++cycle) driven.step(single(3, 1.0), rig.cycle_s);
  EXPECT_NEAR(driven.state().coil_currents(3), 1.0, 1e-9);
}

TEST(Plant, CoilCurrentReaches63PercentAfterOneTimeConstant) {
  const Rig rig = paperRig();
  PlantSettings settings = quietSettings();
  settings.current_quantum_a = 0.0;
  Plant plant(rig, settings, at(Vec2::Zero()));
  const double tau = settings.coil_time_constant_s;
  plant.step(single(2, 2.0), tau);
  EXPECT_NEAR(plant.state().coil_currents[2], 2.0 * (1.0 - std::exp(-1.0)), 1e-12);
  plant.step(single(2, 2.0), 9.0 * tau);
  EXPECT_NEAR(plant.state().coil_currents[2], 2.0 * (1.0 - std::exp(-10.0)), 1e-12);
}

TEST(Plant, StepCoversExactlyDtWhenItIsNotAMultipleOfTheSubstep) {
  const Rig rig = paperRig();
  PlantSettings settings = quietSettings();
  settings.current_quantum_a = 0.0;
  Plant plant(rig, settings, at(Vec2::Zero()));
  const double dt = 0.0123;
  plant.step(single(0, -1.5), dt);
  EXPECT_NEAR(plant.state().coil_currents[0], -1.5 * (1.0 - std::exp(-dt / settings.coil_time_constant_s)), 1e-12);
  EXPECT_DOUBLE_EQ(plant.state().t_s, dt);
  plant.step(single(0, -1.5), 0.0);
  EXPECT_DOUBLE_EQ(plant.state().t_s, dt);
}

TEST(Plant, CommandIsClampedAndQuantised) {
  const Rig rig = paperRig();
  PlantSettings settings = quietSettings();
  settings.coil_time_constant_s = 0.0;
  settings.current_quantum_a = 0.01;
  Plant plant(rig, settings, at(Vec2::Zero()));
  Currents command;
  command << 1.234, -0.567, 3.0, -7.0, 0.004;
  plant.step(command, 1e-4);
  Currents expected;
  expected << 1.23, -0.57, 2.5, -2.5, 0.0;
  for (int i = 0; i < kNumCoils; ++i) {
    EXPECT_NEAR(plant.state().coil_currents[i], expected[i], 1e-12) << i;
  }

  // A quantum that does not divide the limit: the output stays on a level inside the limit.
  settings.current_quantum_a = 0.7;
  Plant coarse(rig, settings, at(Vec2::Zero()));
  command << 2.5, -2.5, 1.1, 0.36, -0.34;
  coarse.step(command, 1e-4);
  expected << 2.1, -2.1, 1.4, 0.7, 0.0;
  for (int i = 0; i < kNumCoils; ++i) {
    EXPECT_NEAR(coarse.state().coil_currents[i], expected[i], 1e-12) << i;
  }
}

TEST(Plant, SameSeedRepeatsTheRunExactly) {
  const Rig rig = paperRig();
  PlantSettings settings = quietSettings();
  settings.seed = 7;
  PlantState initial = at(Vec2(2e-3, -3e-3));
  initial.has_ball = true;
  initial.ball_position = Vec2(7e-3, -3e-3);
  Plant a(rig, settings, initial);
  Plant b(rig, settings, initial);
  for (int cycle = 0; cycle < 200; ++cycle) {
    const double t = cycle * rig.cycle_s;
    Currents command;
    for (int i = 0; i < kNumCoils; ++i) command[i] = 2.5 * std::sin(0.7 * t + 1.3 * i);
    a.step(command, rig.cycle_s);
    b.step(command, rig.cycle_s);
  }
  EXPECT_EQ(a.state().droplet_position, b.state().droplet_position);
  EXPECT_EQ(a.state().droplet_velocity, b.state().droplet_velocity);
  EXPECT_EQ(a.state().droplet_sigma, b.state().droplet_sigma);
  EXPECT_EQ(a.state().droplet_axis, b.state().droplet_axis);
  EXPECT_EQ(a.state().ball_position, b.state().ball_position);
}

/// Each coil's true-to-nominal strength ratio, read off the field at the centre.
Currents gainsOf(const Plant& plant) {
  FieldJet nominal, truth;
  MonopoleFieldMap::fromRig(plant.rig()).evaluate(Vec2::Zero(), 0, nominal);
  plant.trueFieldMap().evaluate(Vec2::Zero(), 0, truth);
  Currents g;
  for (int i = 0; i < kNumCoils; ++i) g[i] = truth.b.col(i).norm() / nominal.b.col(i).norm();
  return g;
}

TEST(Plant, SeedDrawsTheCalibrationGains) {
  const Rig rig = paperRig();
  PlantSettings settings = quietSettings();
  settings.seed = 1;
  const Currents g1 = gainsOf(Plant(rig, settings, at(Vec2::Zero())));
  settings.seed = 2;
  const Currents g2 = gainsOf(Plant(rig, settings, at(Vec2::Zero())));
  settings.seed = 1;
  EXPECT_EQ(g1, gainsOf(Plant(rig, settings, at(Vec2::Zero()))));
  EXPECT_GT((g1 - g2).cwiseAbs().minCoeff(), 0.0);

  // Over many seeds the gains are 1 + calibration_error N(0, 1).
  double sum = 0.0, sum2 = 0.0;
  const int seeds = 400;
  for (int seed = 0; seed < seeds; ++seed) {
    settings.seed = static_cast<std::uint64_t>(seed);
    const Currents g = gainsOf(Plant(rig, settings, at(Vec2::Zero())));
    sum += g.sum();
    sum2 += (g.array() - 1.0).square().sum();
  }
  const double n = seeds * kNumCoils;
  EXPECT_NEAR(sum / n, 1.0, 4.0 * settings.calibration_error / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sum2 / n), settings.calibration_error, 0.1 * settings.calibration_error);

  settings.calibration_error = 0.0;
  EXPECT_NEAR((gainsOf(Plant(rig, settings, at(Vec2::Zero()))) - Currents::Ones()).norm(), 0.0, 1e-15);
}

TEST(Plant, ShapeRelaxesWithItsTimeConstant) {
  Rig rig = paperRig();
  rig.droplet.drag_n_s_per_m = 1e6;  // hold the droplet in place: only the shape moves
  PlantSettings settings = reducedPlantSettings();
  settings.shape_time_constant_s = 0.06;
  Plant plant(rig, settings, at(Vec2::Zero()));
  plant.step(single(0, 2.0), settings.shape_time_constant_s);
  FieldJet jet;
  plant.trueFieldMap().evaluate(Vec2::Zero(), 0, jet);
  const double target = DeformationLaw(rig.deformation).sigma((jet.b * single(0, 2.0)).norm());
  EXPECT_NEAR(plant.state().droplet_sigma, target + (1.0 - target) * std::exp(-1.0), 1e-9);
}

TEST(Plant, AxisTurnsTheShortWayAndNeverFlips) {
  Rig rig = paperRig();
  rig.droplet.drag_n_s_per_m = 1e6;
  PlantSettings settings = reducedPlantSettings();
  settings.axis_time_constant_s = 0.04;
  const double deg = M_PI / 180.0;
  // Coil 1 alone makes the field at the centre point along -x: the axis 0° ≡ 180°.
  for (double start_deg : {80.0, 100.0, -80.0}) {
    PlantState initial = at(Vec2::Zero());
    initial.droplet_axis = Vec2(std::cos(start_deg * deg), std::sin(start_deg * deg));
    Plant plant(rig, settings, initial);
    plant.step(single(0, 2.0), settings.axis_time_constant_s);
    const double goal = start_deg > 90.0 ? 180.0 : 0.0;
    const double expected = goal + (start_deg - goal) * std::exp(-1.0);
    EXPECT_NEAR(angleOf(plant.state().droplet_axis), expected * deg, 1e-9) << start_deg;
    for (int cycle = 0; cycle < 50; ++cycle) {
      const Vec2 before = plant.state().droplet_axis;
      plant.step(single(0, 2.0), rig.cycle_s);
      // Continuous: the stored axis vector never jumps to its opposite.
      EXPECT_GT(before.dot(plant.state().droplet_axis), 0.9);
    }
    EXPECT_NEAR(std::abs(angleOf(plant.state().droplet_axis)), goal * deg, 1e-6) << start_deg;
  }
}

TEST(Plant, AxisIsHeldAndSigmaRelaxesInZeroField) {
  const Rig rig = paperRig();
  PlantState initial = at(Vec2(1e-3, 2e-3));
  initial.droplet_sigma = 2.0;
  initial.droplet_axis = Vec2(std::cos(0.5), std::sin(0.5));
  Plant plant(rig, quietSettings(), initial);
  for (int cycle = 0; cycle < 50; ++cycle) plant.step(Currents::Zero(), rig.cycle_s);
  EXPECT_NEAR(angleOf(plant.state().droplet_axis), 0.5, 1e-15);
  EXPECT_NEAR(plant.state().droplet_sigma, 1.0, 1e-6);
  EXPECT_EQ(plant.state().droplet_position, initial.droplet_position);
}

TEST(Plant, DragIsSmallerAlongTheLongAxis) {
  const Rig rig = paperRig();
  PlantSettings settings = quietSettings();
  settings.shape_time_constant_s = 1e9;  // keep sigma = 2 in zero field
  PlantState initial = at(Vec2::Zero());
  initial.droplet_sigma = 2.0;
  initial.droplet_velocity = Vec2(1e-3, 1e-3);
  Plant plant(rig, settings, initial);
  const double dt = rig.cycle_s;
  plant.step(Currents::Zero(), dt);
  const double m = rig.droplet.massKg();
  const double k = rig.droplet.drag_n_s_per_m;
  const double stretch = std::pow(2.0, settings.drag_anisotropy_exponent);
  EXPECT_NEAR(plant.state().droplet_velocity.x(), 1e-3 * std::exp(-dt * k / stretch / m), 1e-13);
  EXPECT_NEAR(plant.state().droplet_velocity.y(), 1e-3 * std::exp(-dt * k * stretch / m), 1e-13);
}

TEST(Plant, BallIsPushedAlongByTheDroplet) {
  const Rig rig = paperRig();
  PlantState initial = at(Vec2(-10e-3, 0.0));
  initial.has_ball = true;
  initial.ball_position = Vec2(-3e-3, 0.0);
  Plant with_ball(rig, quietSettings(), initial);
  PlantState alone = initial;
  alone.has_ball = false;
  Plant without_ball(rig, quietSettings(), alone);
  bool touched = false;
  for (int cycle = 0; cycle < 75; ++cycle) {
    with_ball.step(single(0, 2.5), rig.cycle_s);
    without_ball.step(single(0, 2.5), rig.cycle_s);
    const PlantState& s = with_ball.state();
    if (s.contact_force.norm() > 1e-8) {
      touched = true;
      // Over-damped: the ball moves along the force it feels.
      EXPECT_GT(s.ball_velocity.normalized().dot(s.contact_force.normalized()), 1.0 - 1e-9);
    }
  }
  EXPECT_TRUE(touched);
  const Vec2 moved = with_ball.state().ball_position - initial.ball_position;
  EXPECT_GT(moved.x(), 2e-3);
  EXPECT_LT(std::abs(moved.y()), 0.05 * moved.x());
  // The ball stays ahead of the droplet, and pushing it costs the droplet some speed.
  EXPECT_GT(with_ball.state().ball_position.x(), with_ball.state().droplet_position.x());
  EXPECT_LT(with_ball.state().droplet_position.x(), without_ball.state().droplet_position.x());
}

TEST(Plant, BallStaysWhenNotTouched) {
  const Rig rig = paperRig();
  PlantState initial = at(Vec2::Zero());
  initial.has_ball = true;
  initial.ball_position = Vec2(-20e-3, 3e-3);
  Plant plant(rig, quietSettings(), initial);
  for (int cycle = 0; cycle < 50; ++cycle) plant.step(single(0, 2.5), rig.cycle_s);
  EXPECT_GT(plant.state().droplet_position.x(), 3e-3);
  EXPECT_EQ(plant.state().ball_position, initial.ball_position);
  EXPECT_LT(plant.state().contact_force.norm(), 1e-30);
}

TEST(Plant, FrictionHoldsABallUnderASmallForce) {
  Rig rig = paperRig();
  rig.ball.friction_n = 2e-6;
  PlantState initial = at(Vec2::Zero());
  initial.has_ball = true;
  // Just touching a round droplet: the contact force is k s ln 2 ≈ 0.7 µN, a third of friction.
  initial.ball_position = Vec2(rig.droplet.footprint_radius_m + 0.5 * rig.ball.diameter_m, 0.0);
  PlantSettings settings = quietSettings();
  Plant held(rig, settings, initial);
  settings.ball_friction = false;
  Plant loose(rig, settings, initial);
  held.step(Currents::Zero(), rig.cycle_s);
  loose.step(Currents::Zero(), rig.cycle_s);
  const double loose_moved = (loose.state().ball_position - initial.ball_position).norm();
  const double held_moved = (held.state().ball_position - initial.ball_position).norm();
  EXPECT_GT(loose_moved, 1e-5);
  EXPECT_LT(held_moved, 1e-3 * loose_moved);
}

TEST(Plant, FrictionIsSubtractedFromALargeForce) {
  Rig rig = paperRig();
  rig.ball.friction_n = 1e-7;
  PlantState initial = at(Vec2::Zero());
  initial.has_ball = true;
  initial.ball_position = Vec2(rig.droplet.footprint_radius_m + 0.5 * rig.ball.diameter_m, 0.0);
  Plant plant(rig, quietSettings(), initial);
  plant.step(Currents::Zero(), 1e-5);  // one sub-step: velocity and force belong together
  const PlantState& s = plant.state();
  ASSERT_GT(s.contact_force.norm(), 5.0 * rig.ball.friction_n);
  EXPECT_NEAR(s.ball_velocity.norm(), (s.contact_force.norm() - rig.ball.friction_n) / rig.ball.drag_n_s_per_m,
              // the smooth onset's offset, w softplus(-F/w) = 0.1 F e^-10
              1e-5 * rig.ball.friction_n / rig.ball.drag_n_s_per_m);
  EXPECT_GT(s.ball_velocity.normalized().dot(s.contact_force.normalized()), 1.0 - 1e-12);
}

TEST(Plant, DishRimHoldsADropletPulledTowardsACoil) {
  const Rig rig = paperRig();
  Plant plant(rig, quietSettings(), at(Vec2::Zero()));
  for (int cycle = 0; cycle < 500; ++cycle) plant.step(single(0, 2.5), rig.cycle_s);
  const PlantState& s = plant.state();
  const double rim = 0.5 * rig.dish_diameter_m;
  EXPECT_GT(s.droplet_position.x(), rim - 2.0 * rig.droplet.footprint_radius_m);
  EXPECT_LT(s.droplet_position.norm(), rim);
  EXPECT_LT(s.droplet_velocity.norm(), 1e-6);
}

TEST(Plant, LongRandomRunStaysFiniteAndInsideTheDish) {
  const Rig rig = paperRig();
  PlantState initial = at(Vec2(-2e-3, 1e-3));
  initial.has_ball = true;
  initial.ball_position = Vec2(3e-3, 1e-3);
  Plant plant(rig, quietSettings(), initial);
  std::mt19937_64 random(42);
  std::uniform_real_distribution<double> current(-3.0, 3.0);  // beyond the limit on purpose
  const double rim = 0.5 * rig.dish_diameter_m;
  const DeformationLaw law(rig.deformation);
  for (int cycle = 0; cycle < 1500; ++cycle) {
    Currents command;
    for (int i = 0; i < kNumCoils; ++i) command[i] = current(random);
    plant.step(command, rig.cycle_s);
    const PlantState& s = plant.state();
    ASSERT_TRUE(s.droplet_position.allFinite() && s.droplet_velocity.allFinite()) << cycle;
    ASSERT_TRUE(s.ball_position.allFinite() && s.ball_velocity.allFinite()) << cycle;
    ASSERT_LT(s.droplet_position.norm(), rim) << cycle;
    ASSERT_LT(s.ball_position.norm(), rim) << cycle;
    ASSERT_GE(s.droplet_sigma, 1.0);
    ASSERT_LE(s.droplet_sigma, law.sigmaMax());
    ASSERT_NEAR(s.droplet_axis.norm(), 1.0, 1e-12);
    ASSERT_LE(s.coil_currents.cwiseAbs().maxCoeff(), rig.coils.max_current_a);
  }
}

TEST(Plant, RejectsBadSettings) {
  const Rig rig = paperRig();
  auto expectRejected = [&](PlantSettings s, const std::string& key, PlantState initial = PlantState{}) {
    try {
      Plant plant(rig, s, initial);
      ADD_FAILURE() << "accepted bad " << key;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  PlantSettings s;
  s.substep_s = 0.0;
  expectRejected(s, "substep_s");
  s = quietSettings();
  s.substep_s = -1e-4;
  expectRejected(s, "substep_s");
  s = quietSettings();
  s.shape_time_constant_s = -0.01;
  expectRejected(s, "shape_time_constant_s");
  s = quietSettings();
  s.axis_time_constant_s = -0.01;
  expectRejected(s, "axis_time_constant_s");
  s = quietSettings();
  s.coil_time_constant_s = -0.01;
  expectRejected(s, "coil_time_constant_s");
  s = quietSettings();
  s.current_quantum_a = -0.001;
  expectRejected(s, "current_quantum_a");
  s = quietSettings();
  s.calibration_error = -0.1;
  expectRejected(s, "calibration_error");
  s = quietSettings();
  s.drag_anisotropy_exponent = std::nan("");
  expectRejected(s, "drag_anisotropy_exponent");
  s = quietSettings();
  s.disabled_coils = {5};
  expectRejected(s, "disabled_coils");
  s.disabled_coils = {-1};
  expectRejected(s, "disabled_coils");
  s = quietSettings();
  s.swapped_coils = {{1, 5}};
  expectRejected(s, "swapped_coils");
  s.swapped_coils = {{2, 2}};
  expectRejected(s, "swapped with itself");
  s.swapped_coils = {{0, 1}, {1, 2}};
  expectRejected(s, "more than one pair");
  s = quietSettings();
  s.inverted_coils = {3, 3};
  expectRejected(s, "inverted_coils");
  s.inverted_coils = {-1};
  expectRejected(s, "inverted_coils");

  PlantState bad;
  bad.droplet_sigma = 0.5;
  expectRejected(quietSettings(), "droplet_sigma", bad);
  bad = PlantState{};
  bad.droplet_axis = Vec2::Zero();
  expectRejected(quietSettings(), "droplet_axis", bad);
  bad = PlantState{};
  bad.has_ball = true;
  bad.ball_position = Vec2(5e-3, 0.0);
  s = quietSettings();
  s.substep_s = 0.01;  // far too long for the over-damped ball against the rim
  expectRejected(s, "substep_s", bad);
}

TEST(Plant, RejectsNonFiniteCommandsAndNegativeSteps) {
  const Rig rig = paperRig();
  Plant plant(rig, quietSettings(), at(Vec2::Zero()));
  Currents command = Currents::Zero();
  command[2] = std::nan("");
  EXPECT_THROW(plant.step(command, rig.cycle_s), std::invalid_argument);
  EXPECT_THROW(plant.step(Currents::Zero(), -rig.cycle_s), std::invalid_argument);
  EXPECT_TRUE(plant.state().droplet_position.allFinite());
}

}  // namespace
}  // namespace ferro

namespace ferro {
namespace {

// The wandering disturbance has the documented spread and correlation time, and is seeded.
TEST(PlantDisturbance, HasTheSpreadAndCorrelationTimeItIsGiven) {
  const Rig rig = loadRig("paper");
  PlantSettings s;
  s.disturbance_force_n = 1e-6;
  s.disturbance_time_constant_s = 0.5;
  PlantState initial;
  Plant plant(rig, s, initial);
  // Sample once per 0.1 s for 2000 s: many correlation times.
  std::vector<double> fx;
  const int samples = 20000;
  for (int i = 0; i < samples; ++i) {
    plant.step(Currents::Zero(), 0.1);
    fx.push_back(plant.state().disturbance_force.x());
  }
  double mean = 0.0, var = 0.0, lag = 0.0;
  for (double f : fx) mean += f / samples;
  for (int i = 0; i < samples; ++i) var += (fx[i] - mean) * (fx[i] - mean) / samples;
  for (int i = 0; i + 5 < samples; ++i) lag += (fx[i] - mean) * (fx[i + 5] - mean) / (samples - 5);
  EXPECT_NEAR(std::sqrt(var), 1e-6, 0.1e-6);
  EXPECT_NEAR(lag / var, std::exp(-0.5 / 0.5), 0.08);  // correlation after 0.5 s

  Plant again(rig, s, initial);
  again.step(Currents::Zero(), 0.1);
  Plant same(rig, s, initial);
  same.step(Currents::Zero(), 0.1);
  EXPECT_EQ(again.state().disturbance_force, same.state().disturbance_force);
}

}  // namespace
}  // namespace ferro

namespace ferro {
namespace {

TEST(PlantVolumeDrift, AShrinkingDropletIsPulledLessAndSlidesAsFarLessAsItsForceCoefficientSays) {
  const Rig rig = paperRig();
  PlantSettings drifting = quietSettings();
  drifting.volume_change_per_s = -0.002;  // -12 % a minute
  Plant fresh(rig, quietSettings(), at(Vec2::Zero()));
  Plant shrinking(rig, drifting, at(Vec2::Zero()));
  EXPECT_DOUBLE_EQ(shrinking.volumeFraction(), 1.0);
  // 100 s at rest: the droplet has lost a fifth of its volume and not moved.
  for (int k = 0; k < 5000; ++k) shrinking.step(Currents::Zero(), rig.cycle_s);
  EXPECT_NEAR(shrinking.volumeFraction(), 0.8, 1e-9);
  EXPECT_LT(shrinking.state().droplet_position.norm(), 1e-9);
  // Then the same pull for 0.5 s: k and the mass are 0.8 of what they were, the drag the same,
  // so the terminal speed — and nearly the whole way — is 0.8 (the mass lags it by a few ms).
  const Vec2 start = shrinking.state().droplet_position;
  for (int k = 0; k < 25; ++k) {
    fresh.step(single(0, 1.5), rig.cycle_s);
    shrinking.step(single(0, 1.5), rig.cycle_s);
  }
  const double ratio = (shrinking.state().droplet_position - start).norm() / fresh.state().droplet_position.norm();
  EXPECT_NEAR(ratio, 0.8, 0.02);
  // It stops shrinking at a quarter.
  for (int k = 0; k < 50000; ++k) shrinking.step(Currents::Zero(), rig.cycle_s);
  EXPECT_DOUBLE_EQ(shrinking.volumeFraction(), kMinVolumeFraction);
}

}  // namespace
}  // namespace ferro
