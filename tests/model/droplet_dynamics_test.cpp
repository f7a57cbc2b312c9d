#include "ferro/model/droplet_dynamics.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace ferro {
namespace {

// The paper rig's droplet (2.4e-5 kg) with a drag that makes m/k_d = 10 ms, half the cycle.
constexpr double kMass = 2.4e-5;
constexpr double kDrag = 2.4e-3;
constexpr double kCycle = 0.02;

/// m dv/dt = F - c v integrated with classical RK4 on (p, v).
DropletState rk4(DropletState s, const Vec2& force, double dt, int steps) {
  const double h = dt / steps;
  auto accel = [&](const Vec2& v) -> Vec2 { return (force - kDrag * v) / kMass; };
  for (int i = 0; i < steps; ++i) {
    const Vec2 k1p = s.velocity, k1v = accel(s.velocity);
    const Vec2 k2p = s.velocity + 0.5 * h * k1v, k2v = accel(k2p);
    const Vec2 k3p = s.velocity + 0.5 * h * k2v, k3v = accel(k3p);
    const Vec2 k4p = s.velocity + h * k3v, k4v = accel(k4p);
    s.position += h / 6.0 * (k1p + 2.0 * k2p + 2.0 * k3p + k4p);
    s.velocity += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
  }
  return s;
}

TEST(DropletDynamics, ExactStepMatchesFineRk4OverOneCycle) {
  const DropletDynamics dynamics(kMass, kDrag);
  DropletState start;
  start.position = Vec2(1e-3, -2e-3);
  start.velocity = Vec2(3e-3, -1e-3);
  const Vec2 force(9e-6, 4e-6);

  const DropletState exact = dynamics.step(start, force, kCycle);
  const DropletState reference = rk4(start, force, kCycle, 20000);
  EXPECT_NEAR(exact.position.x(), reference.position.x(), 1e-13);
  EXPECT_NEAR(exact.position.y(), reference.position.y(), 1e-13);
  EXPECT_NEAR(exact.velocity.x(), reference.velocity.x(), 1e-12);
  EXPECT_NEAR(exact.velocity.y(), reference.velocity.y(), 1e-12);
  // The step is not trivially close: the droplet moved by tens of micrometres.
  EXPECT_GT((exact.position - start.position).norm(), 3e-5);
}

TEST(DropletDynamics, TwoHalfStepsEqualOneStep) {
  const DropletDynamics dynamics(kMass, kDrag);
  DropletState start;
  start.velocity = Vec2(-2e-3, 5e-3);
  const Vec2 force(-3e-6, 7e-6);
  const DropletState once = dynamics.step(start, force, kCycle);
  const DropletState twice = dynamics.step(dynamics.step(start, force, kCycle / 2), force, kCycle / 2);
  EXPECT_NEAR((once.position - twice.position).norm(), 0.0, 1e-17);
  EXPECT_NEAR((once.velocity - twice.velocity).norm(), 0.0, 1e-15);
}

TEST(DropletDynamics, StableForStepsMuchLongerThanMassOverDrag) {
  const DropletDynamics dynamics(kMass, kDrag);
  DropletState s;
  s.velocity = Vec2(0.5, -0.5);  // far above terminal speed
  const Vec2 force(1e-5, 0.0);
  const double long_step = 100.0 * kMass / kDrag;
  double previous_error = (s.velocity - force / kDrag).norm();
  for (int i = 0; i < 50; ++i) {
    s = dynamics.step(s, force, long_step);
    ASSERT_TRUE(s.position.allFinite());
    const double error = (s.velocity - force / kDrag).norm();
    EXPECT_LE(error, previous_error);
    previous_error = error;
  }
  EXPECT_NEAR(s.velocity.x(), force.x() / kDrag, 1e-12);
  EXPECT_NEAR(s.velocity.y(), 0.0, 1e-12);

  const DragStepCoefficients c = dynamics.coefficients(long_step);
  EXPECT_GE(c.vv, 0.0);
  EXPECT_LT(c.vv, 1.0);
}

TEST(DropletDynamics, ReachesTerminalSpeed) {
  const DropletDynamics dynamics(kMass, kDrag);
  const double force = 9e-6;  // one coil at 2.5 A at the workspace centre
  EXPECT_DOUBLE_EQ(dynamics.terminalSpeed(force), force / kDrag);
  DropletState s;
  for (int i = 0; i < 50; ++i) s = dynamics.step(s, Vec2(force, 0.0), kCycle);
  EXPECT_NEAR(s.velocity.x(), dynamics.terminalSpeed(force), 1e-12);
  // After many time constants the droplet travels at terminal speed less the lag m/k_d.
  const double t = 50 * kCycle;
  EXPECT_NEAR(s.position.x(), dynamics.terminalSpeed(force) * (t - kMass / kDrag), 1e-12);
}

TEST(DropletDynamics, TinyStepsKeepTheirLeadingOrder) {
  // expm1 must keep pf ≈ dt²/(2m) and vf ≈ dt/m where 1 - exp(-dt/tau) would cancel.
  const double dt = 1e-6;
  const DragStepCoefficients c = dragStepCoefficients(kMass, kDrag, dt);
  const double tau = kMass / kDrag;
  EXPECT_NEAR(c.vf / (dt / kMass), 1.0 - dt / (2.0 * tau), 1e-8);
  EXPECT_NEAR(c.pv / dt, 1.0 - dt / (2.0 * tau), 1e-8);
  EXPECT_NEAR(c.pf / (dt * dt / (2.0 * kMass)), 1.0 - dt / (3.0 * tau), 1e-6);
}

TEST(DropletDynamics, SensitivitiesToTheDragMatchFiniteDifferencesInItsLogarithm) {
  const double step = 1e-6;
  for (const double dt : {0.002, kCycle, 0.06}) {
    const DragStepCoefficients d = dragStepSensitivities(kMass, kDrag, dt);
    const DragStepCoefficients up = dragStepCoefficients(kMass, kDrag * std::exp(step), dt);
    const DragStepCoefficients down = dragStepCoefficients(kMass, kDrag * std::exp(-step), dt);
    const auto central = [&](double a, double b) { return (a - b) / (2.0 * step); };
    EXPECT_NEAR(d.vv, central(up.vv, down.vv), 1e-7 * std::abs(d.vv) + 1e-12) << dt;
    EXPECT_NEAR(d.vf, central(up.vf, down.vf), 1e-7 * std::abs(d.vf)) << dt;
    EXPECT_NEAR(d.pv, central(up.pv, down.pv), 1e-7 * std::abs(d.pv)) << dt;
    EXPECT_NEAR(d.pf, central(up.pf, down.pf), 1e-7 * std::abs(d.pf)) << dt;
    // More drag: slower, and less far for the same force.
    EXPECT_LT(d.vf, 0.0);
    EXPECT_LT(d.pf, 0.0);
  }
}

}  // namespace
}  // namespace ferro
