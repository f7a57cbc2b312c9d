#include "ferro/mpc/pid_baseline.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <stdexcept>

#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "ferro/model/actuation.hpp"
#include "ferro/model/deformation.hpp"
#include "ferro/model/droplet_dynamics.hpp"
#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/rig.hpp"
#include "support/allocation_counter.hpp"

namespace ferro::mpc {
namespace {

using Demand = Eigen::Matrix<double, 4, 1>;

double angleBetween(const Vec2& a, const Vec2& b) {
  return std::abs(std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b)));
}

class PidTest : public ::testing::Test {
 protected:
  PidTest()
      : rig_(loadRig("paper")),
        map_(MonopoleFieldMap::fromRig(rig_)),
        actuation_(map_, rig_.droplet.forceCoefficient()),
        law_(rig_.deformation) {}

  /// A reference held at `target` from t = 0 on, so that e = target - p_est exactly.
  control::Reference heldAt(const Vec2& target,
                            const control::DeformationSpec& spec = control::DeformationSpec{}) const {
    return control::Reference(control::makeLine(target - Vec2(1e-3, 0.0), target, 1.0), spec);
  }

  /// Proportional-only settings: F_d = kp e.
  static PidSettings proportional(double kp, SaturationPolicy policy = SaturationPolicy::kScale) {
    PidSettings s;
    s.kp_n_per_m = kp;
    s.free_field_t = 3e-3;
    s.saturation = policy;
    return s;
  }

  static Estimate at(const Vec2& p) {
    Estimate e;
    e.droplet_position = p;
    return e;
  }

  ActuationData evaluate(const Vec2& p, const Currents& currents) const {
    ActuationData data;
    actuation_.evaluate(p, currents, 0, data);
    return data;
  }

  GMatrix gAt(const Vec2& p, const Vec2& field) const {
    FieldJet jet;
    map_.evaluate(p, 1, jet);
    return actuation_.gMatrix(jet, field);
  }

  static control::DeformationSpec fixedAxis(double sigma, double angle_rad) {
    control::DeformationSpec spec;
    spec.mode = control::DeformationMode::kFixed;
    spec.sigma = sigma;
    spec.angle_rad = angle_rad;
    return spec;
  }

  Rig rig_;
  MonopoleFieldMap map_;
  Actuation actuation_;
  DeformationLaw law_;
};

TEST_F(PidTest, UnsaturatedCurrentsReproduceDesiredForceAndField) {
  const Vec2 p(0.003, -0.002);
  const Vec2 e(4e-4, 2e-4);
  const double angle = M_PI / 6.0;
  PidBaseline pid(rig_, map_, heldAt(p + e, fixedAxis(1.8, angle)), proportional(0.01));
  const control::Command& cmd = pid.step(at(p), 10.0);
  ASSERT_EQ(cmd.status, control::SolveStatus::kOk);
  EXPECT_LE(cmd.currents.cwiseAbs().maxCoeff(), rig_.coils.max_current_a);
  EXPECT_TRUE(cmd.predicted.empty());
  EXPECT_EQ(cmd.iterations, 0);
  EXPECT_GE(cmd.solve_ms, 0.0);

  const Vec2 force = pid.desiredForce();
  const Vec2 field = pid.desiredField();
  EXPECT_NEAR((force - 0.01 * e).norm(), 0.0, 1e-18);
  EXPECT_NEAR(field.norm(), law_.fieldForSigma(1.8), 1e-15);
  EXPECT_NEAR(std::abs(field.normalized().dot(Vec2(std::cos(angle), std::sin(angle)))), 1.0, 1e-12);

  const ActuationData got = evaluate(p, cmd.currents);
  EXPECT_NEAR((got.b - field).norm(), 0.0, 1e-9 * field.norm());
  EXPECT_NEAR((got.force - force).norm(), 0.0, 1e-9 * force.norm());
}

TEST_F(PidTest, ModeNoneUsesTheFreeFieldAlongTheForce) {
  const Vec2 p(-0.004, 0.006);
  const Vec2 e(-3e-4, 5e-4);
  PidBaseline pid(rig_, map_, heldAt(p + e), proportional(0.005));
  const control::Command& cmd = pid.step(at(p), 5.0);
  ASSERT_EQ(cmd.status, control::SolveStatus::kOk);
  const Vec2 field = pid.desiredField();
  EXPECT_NEAR(field.norm(), 3e-3, 1e-15);
  EXPECT_NEAR(angleBetween(field, e), 0.0, 1e-12);
  const ActuationData got = evaluate(p, cmd.currents);
  EXPECT_NEAR((got.b - field).norm(), 0.0, 1e-9 * field.norm());
  EXPECT_NEAR((got.force - 0.005 * e).norm(), 0.0, 1e-9 * 0.005 * e.norm());
}

TEST_F(PidTest, PseudoInverseGivesTheMinimumNormCurrents) {
  const Vec2 p(0.005, 0.004);
  PidBaseline pid(rig_, map_, heldAt(p + Vec2(3e-4, -1e-4), fixedAxis(2.0, 1.0)), proportional(0.01));
  const Currents current = pid.step(at(p), 1.0).currents;
  const GMatrix g = gAt(p, pid.desiredField());
  Demand y;
  y << pid.desiredForce(), pid.desiredField();
  ASSERT_NEAR((g * current - y).norm(), 0.0, 1e-9 * y.norm());

  // G is 4x5 with full row rank: its null space is the last right singular vector.
  const Eigen::JacobiSVD<GMatrix> svd(g, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Currents null = svd.matrixV().col(kNumCoils - 1);
  ASSERT_NEAR((g * null).norm(), 0.0, 1e-12 * g.norm());
  for (double step : {-0.3, -0.01, 0.01, 0.3}) {
    const Currents other = current + step * null;
    EXPECT_NEAR((g * other - y).norm(), 0.0, 1e-9 * y.norm());
    EXPECT_GT(other.norm(), current.norm());
  }
  EXPECT_NEAR(current.dot(null), 0.0, 1e-12 * current.norm());
}

TEST(CurrentLimit, ScaleAndClip) {
  Currents small;
  small << 1.0, -2.0, 0.5, 2.5, -2.5;
  Currents unchanged = small;
  EXPECT_FALSE(applyCurrentLimit(unchanged, 2.5, SaturationPolicy::kScale));
  EXPECT_EQ(unchanged, small);
  EXPECT_FALSE(applyCurrentLimit(unchanged, 2.5, SaturationPolicy::kClip));
  EXPECT_EQ(unchanged, small);

  Currents big;
  big << 1.0, -7.0, 3.0, 0.0, 2.0;
  Currents scaled = big;
  EXPECT_TRUE(applyCurrentLimit(scaled, 2.5, SaturationPolicy::kScale));
  EXPECT_EQ(scaled(1), -2.5);
  for (int i = 0; i < kNumCoils; ++i) EXPECT_NEAR(scaled(i), big(i) * 2.5 / 7.0, 1e-15);
  Currents clipped = big;
  EXPECT_TRUE(applyCurrentLimit(clipped, 2.5, SaturationPolicy::kClip));
  Currents expected;
  expected << 1.0, -2.5, 2.5, 0.0, 2.0;
  EXPECT_EQ(clipped, expected);
}

TEST(CurrentLimit, ScalingLandsExactlyOnTheLimit) {
  // Ratios whose product rounds above the limit must still end at or below it.
  for (double peak : {2.5000000000000004, 3.0000000000000004, 7.1, 1e6 / 3.0}) {
    Currents c;
    c << peak, -peak, 0.1 * peak, -0.7 * peak, peak;
    EXPECT_TRUE(applyCurrentLimit(c, 2.5, SaturationPolicy::kScale));
    EXPECT_EQ(c.cwiseAbs().maxCoeff(), 2.5);
  }
}

TEST_F(PidTest, SaturationScaleKeepsDirectionsClipDistortsThem) {
  const Vec2 p(0.008, -0.003);
  const Vec2 e(0.0, 3e-3);
  const control::DeformationSpec spec = fixedAxis(1.8, 0.4);
  PidBaseline scale(rig_, map_, heldAt(p + e, spec), proportional(0.03, SaturationPolicy::kScale));
  PidBaseline clip(rig_, map_, heldAt(p + e, spec), proportional(0.03, SaturationPolicy::kClip));
  const control::Command scaled = scale.step(at(p), 1.0);
  const control::Command clipped = clip.step(at(p), 1.0);
  ASSERT_EQ(scaled.status, control::SolveStatus::kSaturated);
  ASSERT_EQ(clipped.status, control::SolveStatus::kSaturated);

  // The unlimited request, for reference.
  const Vec2 force = scale.desiredForce();
  const Vec2 field = scale.desiredField();
  Demand y;
  y << force, field;
  const Currents raw = Eigen::JacobiSVD<GMatrix>(gAt(p, field), Eigen::ComputeFullU | Eigen::ComputeFullV).solve(y);
  ASSERT_GT(raw.cwiseAbs().maxCoeff(), 2.5);
  const double s = 2.5 / raw.cwiseAbs().maxCoeff();

  EXPECT_EQ(scaled.currents.cwiseAbs().maxCoeff(), 2.5);
  const ActuationData by_scale = evaluate(p, scaled.currents);
  EXPECT_NEAR((by_scale.force - s * s * force).norm(), 0.0, 1e-9 * force.norm());
  EXPECT_NEAR((by_scale.b - s * field).norm(), 0.0, 1e-9 * field.norm());
  const double scale_angle = angleBetween(by_scale.force, force);
  EXPECT_LT(scale_angle, 1e-9);
  EXPECT_LT(angleBetween(by_scale.b, field), 1e-9);

  EXPECT_LE(clipped.currents.cwiseAbs().maxCoeff(), 2.5);
  const ActuationData by_clip = evaluate(p, clipped.currents);
  const double clip_angle = angleBetween(by_clip.force, force);
  EXPECT_GT(clip_angle, 1e-2) << "clipping should visibly turn the force on this request";
  EXPECT_GT(clip_angle, scale_angle);
}

TEST_F(PidTest, ReduceForceKeepsTheFieldAndShortensTheForce) {
  const Vec2 p(0.008, -0.003);
  const Vec2 e(0.0, 3e-3);
  const control::DeformationSpec spec = fixedAxis(1.8, 0.4);
  PidBaseline reduce(rig_, map_, heldAt(p + e, spec), proportional(0.03, SaturationPolicy::kReduceForce));
  PidBaseline scale(rig_, map_, heldAt(p + e, spec), proportional(0.03, SaturationPolicy::kScale));
  const control::Command reduced = reduce.step(at(p), 1.0);
  const control::Command scaled = scale.step(at(p), 1.0);
  ASSERT_EQ(reduced.status, control::SolveStatus::kSaturated);
  const Vec2 force = reduce.desiredForce();
  const Vec2 field = reduce.desiredField();

  // Some coil sits on the limit, none beyond it.
  EXPECT_NEAR(reduced.currents.cwiseAbs().maxCoeff(), 2.5, 1e-12);
  EXPECT_LE(reduced.currents.cwiseAbs().maxCoeff(), 2.5);
  const ActuationData got = evaluate(p, reduced.currents);
  EXPECT_NEAR((got.b - field).norm(), 0.0, 1e-9 * field.norm());
  EXPECT_LT(angleBetween(got.force, force), 1e-9);
  EXPECT_LT(got.force.norm(), force.norm());
  // Scaling every current instead weakens the field, and with it the force, quadratically.
  EXPECT_GT(got.force.norm(), evaluate(p, scaled.currents).force.norm());

  // The fraction is the largest that fits: a little more would break the limit.
  FieldJet jet;
  map_.evaluate(p, 1, jet);
  const Eigen::JacobiSVD<GMatrix> svd(actuation_.gMatrix(jet, field), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Demand f = Demand::Zero(), b = Demand::Zero();
  f.head<2>() = force;
  b.tail<2>() = field;
  const Currents a = svd.solve(f), c = svd.solve(b);
  const double fraction = feasibleForceFraction(a, c, 2.5);
  EXPECT_GT(fraction, 0.0);
  EXPECT_LT(fraction, 1.0);
  EXPECT_NEAR(got.force.norm(), fraction * force.norm(), 1e-9 * force.norm());
  EXPECT_GT((1.001 * fraction * a + c).cwiseAbs().maxCoeff(), 2.5);
}

TEST(ForceFraction, EdgeCases) {
  Currents a, c;
  a << 1.0, -2.0, 0.0, 0.5, 0.0;
  c << 0.5, 0.5, 2.4, -0.5, 0.0;
  // Coil 1: -2 lambda + 0.5 >= -2.5 gives lambda <= 1.5; coil 0: lambda <= 2; so all of it fits.
  EXPECT_EQ(feasibleForceFraction(a, c, 2.5), 1.0);
  a *= 4.0;  // now coil 1 binds at 3 / 8
  EXPECT_DOUBLE_EQ(feasibleForceFraction(a, c, 2.5), 3.0 / 8.0);
  c(2) = 2.6;  // the field alone is beyond the limit
  EXPECT_EQ(feasibleForceFraction(a, c, 2.5), 0.0);
}

TEST_F(PidTest, IntegralWindUpIsLimited) {
  PidSettings s;
  s.ki_n_per_m_s = 0.01;
  s.integral_limit_n = 4e-6;
  s.free_field_t = 2e-3;
  const Vec2 p(0.001, 0.001);
  const Vec2 e(1e-3, 0.0);
  PidBaseline pid(rig_, map_, heldAt(p + e), s);
  const double dt = rig_.cycle_s;
  double t = 0.0;
  // Pure I on a constant 1 mm error: Ki |e| t would reach 1e-4 N after 10 s.
  for (int k = 0; k < 500; ++k, t += dt) {
    pid.step(at(p), t);
    EXPECT_LE(pid.desiredForce().norm(), 4e-6 * (1.0 + 1e-12));
  }
  EXPECT_NEAR(pid.desiredForce().x(), 4e-6, 1e-18);
  EXPECT_NEAR(pid.desiredForce().y(), 0.0, 1e-18);

  // Reversing the error unwinds in 2 limit / (Ki |e|) = 0.8 s, not the 10 s a free integrator
  // would need.
  const Vec2 beyond = p + 2.0 * e;
  const double reversal = t;
  for (; t < reversal + 0.8 + 2.0 * dt; t += dt) pid.step(at(beyond), t);
  EXPECT_LT(pid.desiredForce().x(), 0.0);
}

TEST_F(PidTest, IntegralAccumulatesByTheMeasuredStep) {
  PidSettings s;
  s.ki_n_per_m_s = 0.01;
  s.integral_limit_n = 1.0;
  s.free_field_t = 2e-3;
  const Vec2 p(0.0, 0.0);
  const Vec2 e(0.0, 2e-3);
  PidBaseline pid(rig_, map_, heldAt(p + e), s);
  pid.step(at(p), 1.0);
  EXPECT_EQ(pid.desiredForce(), Vec2::Zero());  // no step measured yet
  pid.step(at(p), 1.02);
  pid.step(at(p), 1.07);
  EXPECT_NEAR(pid.desiredForce().y(), 0.01 * 2e-3 * 0.07, 1e-18);
}

TEST_F(PidTest, DerivativeOpposesApproach) {
  PidSettings s;
  s.kd_n_s_per_m = 2e-3;
  s.free_field_t = 2e-3;
  const Vec2 target(0.005, 0.0);
  PidBaseline pid(rig_, map_, heldAt(target), s);
  pid.step(at(Vec2(0.0, 0.0)), 2.0);
  EXPECT_EQ(pid.desiredForce(), Vec2::Zero());  // first step: no derivative yet
  EXPECT_EQ(pid.step(at(Vec2(0.0, 0.0)), 2.0).status, control::SolveStatus::kOk);
  // Moving towards +x at 5 mm/s: e shrinks, de/dt = -v, the force brakes.
  pid.step(at(Vec2(1e-4, 0.0)), 2.02);
  EXPECT_NEAR(pid.desiredForce().x(), -2e-3 * 5e-3, 1e-15);
  EXPECT_NEAR(pid.desiredForce().y(), 0.0, 1e-18);
}

TEST_F(PidTest, ResetClearsIntegratorAndDerivativeMemory) {
  PidSettings s;
  s.kp_n_per_m = 0.004;
  s.ki_n_per_m_s = 0.004;
  s.kd_n_s_per_m = 0.002;
  s.integral_limit_n = 1e-5;
  s.free_field_t = 2e-3;
  const Vec2 target(0.002, 0.0);
  PidBaseline pid(rig_, map_, heldAt(target), s);
  for (int k = 0; k < 50; ++k) pid.step(at(Vec2(-0.001, 0.003 * k / 50.0)), 0.02 * k);
  pid.reset();
  PidBaseline fresh(rig_, map_, heldAt(target), s);
  const Estimate probe = at(Vec2(0.0005, 0.001));
  const Currents after_reset = pid.step(probe, 3.0).currents;
  const Currents first = fresh.step(probe, 3.0).currents;
  EXPECT_EQ(pid.desiredForce(), fresh.desiredForce());
  EXPECT_EQ(pid.desiredForce(), 0.004 * (target - probe.droplet_position));
  EXPECT_EQ(after_reset, first);
}

TEST_F(PidTest, AxialSignFollowsThePreviousField) {
  PidSettings s = proportional(0.01);
  const control::DeformationSpec spec = fixedAxis(1.8, 0.0);
  const Vec2 target(0.0, 0.0);
  PidBaseline pid(rig_, map_, heldAt(target, spec), s);
  // First step: the force points to -x, so the field axis takes the -x sign.
  pid.step(at(Vec2(5e-4, 0.0)), 1.0);
  EXPECT_LT(pid.desiredField().x(), 0.0);
  // Now the force points to +x; the field keeps its sign rather than flipping the currents.
  const control::Command& cmd = pid.step(at(Vec2(-5e-4, 0.0)), 1.02);
  EXPECT_LT(pid.desiredField().x(), 0.0);
  EXPECT_GT(pid.desiredForce().x(), 0.0);
  const ActuationData got = evaluate(Vec2(-5e-4, 0.0), cmd.currents);
  EXPECT_GT(got.force.x(), 0.0);
}

TEST_F(PidTest, LostOrNonFiniteEstimateStopsSafely) {
  PidBaseline pid(rig_, map_, heldAt(Vec2(5e-4, 0.0)), proportional(0.004));
  Estimate good = at(Vec2(0.0, 0.0));
  ASSERT_NE(pid.step(good, 1.0).currents, Currents::Zero());

  Estimate lost = good;
  lost.lost = true;
  const control::Command& stopped = pid.step(lost, 1.02);
  EXPECT_EQ(stopped.status, control::SolveStatus::kSafeStop);
  EXPECT_EQ(stopped.currents, Currents::Zero());

  Estimate nan = good;
  nan.droplet_position.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(pid.step(nan, 1.04).status, control::SolveStatus::kSafeStop);
  EXPECT_EQ(pid.step(nan, 1.04).currents, Currents::Zero());
  EXPECT_EQ(pid.step(good, std::numeric_limits<double>::infinity()).status, control::SolveStatus::kSafeStop);

  // Outside the field map's valid region (the dish).
  const control::Command& outside = pid.step(at(Vec2(0.05, 0.0)), 1.06);
  EXPECT_EQ(outside.status, control::SolveStatus::kSafeStop);
  EXPECT_EQ(outside.currents, Currents::Zero());

  // Control resumes once the estimate is good again.
  EXPECT_EQ(pid.step(good, 1.08).status, control::SolveStatus::kOk);
  EXPECT_NE(pid.step(good, 1.10).currents, Currents::Zero());
}

TEST_F(PidTest, BadSettingsThrow) {
  const Vec2 target(0.0, 0.0);
  PidSettings negative = proportional(-1.0);
  EXPECT_THROW(PidBaseline(rig_, map_, heldAt(target), negative), std::invalid_argument);
  PidSettings no_field = proportional(0.01);
  no_field.free_field_t = 0.0;
  EXPECT_THROW(PidBaseline(rig_, map_, heldAt(target), no_field), std::invalid_argument);
  // A deformation reference needs sigma in (1, sigma_max).
  EXPECT_THROW(PidBaseline(rig_, map_, heldAt(target, fixedAxis(1.0, 0.0)), proportional(0.01)), std::invalid_argument);
  EXPECT_THROW(PidBaseline(rig_, map_, heldAt(target, fixedAxis(rig_.deformation.sigma_max, 0.0)), proportional(0.01)),
               std::invalid_argument);
  // The free field is not needed when the reference sets the field.
  EXPECT_NO_THROW(PidBaseline(rig_, map_, heldAt(target, fixedAxis(1.8, 0.0)), no_field));
}

TEST_F(PidTest, PaperSettingsFollowTheRigPhysics) {
  PidTuning tuning;
  tuning.derivative_drag_ratio = 0.5;
  tuning.bandwidth_rad_s = 3.0;
  tuning.integral_corner_rad_s = 0.7;
  tuning.integral_limit_n = 2e-5;
  tuning.free_field_t = 4e-3;
  tuning.saturation = SaturationPolicy::kClip;
  const PidSettings s = paperPidSettings(rig_, tuning);
  const double drag = rig_.droplet.drag_n_s_per_m;
  EXPECT_DOUBLE_EQ(s.kd_n_s_per_m, 0.5 * drag);
  EXPECT_DOUBLE_EQ(s.kp_n_per_m, 3.0 * 1.5 * drag);
  EXPECT_DOUBLE_EQ(s.ki_n_per_m_s, 0.7 * s.kp_n_per_m);
  EXPECT_EQ(s.integral_limit_n, 2e-5);
  EXPECT_EQ(s.free_field_t, 4e-3);
  EXPECT_EQ(s.saturation, SaturationPolicy::kClip);
  Rig draggier = rig_;
  draggier.droplet.drag_n_s_per_m *= 2.0;
  EXPECT_DOUBLE_EQ(paperPidSettings(draggier, tuning).kp_n_per_m, 2.0 * s.kp_n_per_m);
  // The defaults give a working controller.
  const PidSettings d = paperPidSettings(rig_);
  EXPECT_GT(d.kp_n_per_m, 0.0);
  EXPECT_GT(d.ki_n_per_m_s, 0.0);
  EXPECT_GT(d.integral_limit_n, 0.0);
  EXPECT_GT(d.free_field_t, 0.0);
}

TEST_F(PidTest, StepDoesNotAllocate) {
  const std::shared_ptr<const control::Path> circle = control::makeCircle(Vec2::Zero(), 0.0132, 0.4, 0.0, 0.0);
  control::DeformationSpec spec;
  spec.mode = control::DeformationMode::kTangential;
  spec.sigma = 1.8;
  PidBaseline pid(rig_, map_, control::Reference(circle, spec), paperPidSettings(rig_));
  pid.step(at(Vec2(0.0132, 0.0)), 0.0);
  test_support::startCountingAllocations();
  for (int k = 1; k < 20; ++k) pid.step(at(Vec2(0.013, 0.0005 * k)), 0.02 * k);
  EXPECT_EQ(test_support::stopCountingAllocations(), 0);
}

TEST(SolveStatusText, NamesEveryStatus) {
  EXPECT_STREQ(toString(control::SolveStatus::kOk), "ok");
  EXPECT_STREQ(toString(control::SolveStatus::kSaturated), "saturated");
  EXPECT_STREQ(toString(control::SolveStatus::kTimeout), "timeout");
  EXPECT_STREQ(toString(control::SolveStatus::kFailed), "failed");
  EXPECT_STREQ(toString(control::SolveStatus::kSafeStop), "safe_stop");
}

/// The paper's circle experiment (26.4 mm at 0.2 rad/s) in the controller's own model (point
/// force (5), eq. (8)) with one cycle of latency, at the default gains and policy. Without and
/// with tangential deformation the pseudo-inverse currents fit within 2.5 A all the way round;
/// radial deformation at sigma = 1.8 needs more than 2.5 A on part of the circle, so there the
/// bound is looser (the paper reports ≈ 0.6 mm and ≈ 0.9 mm for these cases).
struct CircleCase {
  control::DeformationMode mode;
  double rms_bound_m;
  double max_bound_m;
};

class PidCircle : public PidTest, public ::testing::WithParamInterface<CircleCase> {};

TEST_P(PidCircle, FollowsThePaperCircle) {
  const CircleCase c = GetParam();
  const double radius = 0.0132;
  const std::shared_ptr<const control::Path> circle = control::makeCircle(Vec2::Zero(), radius, 0.2, 0.0, 0.0);
  control::DeformationSpec spec;
  spec.mode = c.mode;
  spec.sigma = 1.8;
  PidBaseline pid(rig_, map_, control::Reference(circle, spec), paperPidSettings(rig_));
  const DropletDynamics dynamics(rig_.droplet.massKg(), rig_.droplet.drag_n_s_per_m);

  DropletState state;
  state.position = Vec2(radius, 0.0);
  Currents applied = Currents::Zero();
  const double dt = rig_.cycle_s;
  const double settle = 3.0, duration = 40.0;
  double sum_sq = 0.0, worst = 0.0;
  int samples = 0, saturated = 0;
  for (double t = 0.0; t < duration; t += dt) {
    const control::Command& cmd = pid.step(at(state.position), t + dt);  // takes effect one cycle later
    ASSERT_NE(cmd.status, control::SolveStatus::kSafeStop);
    saturated += cmd.status == control::SolveStatus::kSaturated;
    state = dynamics.step(state, evaluate(state.position, applied).force, dt);
    applied = cmd.currents;
    if (t + dt >= settle) {
      const double err = (state.position - circle->sample(t + dt).position).norm();
      sum_sq += err * err;
      worst = std::max(worst, err);
      ++samples;
    }
  }
  const double rms = std::sqrt(sum_sq / samples);
  std::printf("mode %d: rms %.3f mm, max %.3f mm, saturated %d of %d cycles\n", static_cast<int>(c.mode), rms * 1e3,
              worst * 1e3, saturated, samples);
  EXPECT_LT(rms, c.rms_bound_m);
  EXPECT_LT(worst, c.max_bound_m);
}

INSTANTIATE_TEST_SUITE_P(PaperExperiments, PidCircle,
                         ::testing::Values(CircleCase{control::DeformationMode::kNone, 0.2e-3, 0.2e-3},
                                           CircleCase{control::DeformationMode::kTangential, 0.2e-3, 0.2e-3},
                                           CircleCase{control::DeformationMode::kRadial, 1.0e-3, 1.5e-3}));

}  // namespace
}  // namespace ferro::mpc
