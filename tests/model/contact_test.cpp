#include "ferro/model/contact.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace ferro {
namespace {

constexpr double kR0 = 2.5e-3;
constexpr double kBallRadius = 1e-3;

ContactSettings settings() {
  ContactSettings s;
  s.stiffness_n_per_m = 0.02;
  s.smoothing_m = 5e-5;
  return s;
}

Vec2 rotate(const Vec2& v, double angle) {
  return Vec2(std::cos(angle) * v.x() - std::sin(angle) * v.y(), std::sin(angle) * v.x() + std::cos(angle) * v.y());
}

/// A deformed droplet (sigma 2) off the origin with its long axis at 30°.
Footprint droplet() { return Footprint::fromSigma(Vec2(2e-3, -1e-3), rotate(Vec2::UnitX(), M_PI / 6.0), 2.0, kR0); }

/// The boundary point at parameter t and the ellipse's true outward normal there.
void boundary(const Footprint& f, double t, Vec2& point, Vec2& normal) {
  const Vec2 across(-f.axis.y(), f.axis.x());
  point = f.center + f.a * std::cos(t) * f.axis + f.b * std::sin(t) * across;
  const Vec2 local = Vec2(std::cos(t) / f.a, std::sin(t) / f.b).normalized();
  normal = local.x() * f.axis + local.y() * across;
}

TEST(Contact, NoForceFarApart) {
  const Footprint f = droplet();
  const ContactResult r = contactForce(f, f.center + Vec2(0.0, 15e-3), kBallRadius, settings());
  EXPECT_GT(r.gap_m, 10e-3);
  EXPECT_LT(r.force_on_ball.norm(), 1e-30);
}

TEST(Contact, CircleGapIsExactDistance) {
  const Footprint f = Footprint::fromSigma(Vec2(1e-3, 1e-3), Vec2::UnitX(), 1.0, kR0);
  for (double d : {0.5e-3, 2e-3, 3.4e-3, 8e-3}) {
    const Vec2 ball = f.center + d * Vec2(0.6, -0.8);
    const ContactResult r = contactForce(f, ball, kBallRadius, settings());
    EXPECT_NEAR(r.gap_m, d - kR0 - kBallRadius, 1e-15) << d;
    EXPECT_NEAR((r.normal - Vec2(0.6, -0.8)).norm(), 0.0, 1e-12) << d;
  }
}

TEST(Contact, ForceGrowsWithPenetration) {
  const Footprint f = droplet();
  Vec2 point, normal;
  boundary(f, 0.7, point, normal);
  double previous = 0.0;
  for (double depth = -0.5e-3; depth <= 0.8e-3; depth += 0.05e-3) {
    const Vec2 ball = point + (kBallRadius - depth) * normal;
    const ContactResult r = contactForce(f, ball, kBallRadius, settings());
    EXPECT_GT(r.force_on_ball.norm(), previous) << depth;
    previous = r.force_on_ball.norm();
  }
  // Deep in, the force is the stiffness times the penetration; the softplus adds only
  // stiffness s e^(-penetration/s).
  const Vec2 deep = point + (kBallRadius - 0.5e-3) * normal;
  const ContactResult r = contactForce(f, deep, kBallRadius, settings());
  const ContactSettings c = settings();
  EXPECT_NEAR(r.force_on_ball.norm(), c.stiffness_n_per_m * -r.gap_m,
              1.01 * c.stiffness_n_per_m * c.smoothing_m * std::exp(r.gap_m / c.smoothing_m));
  EXPECT_NEAR(r.gap_m, -0.5e-3, 0.05e-3);
}

TEST(Contact, TouchingForceIsStiffnessTimesSmoothingTimesLog2) {
  const Footprint f = Footprint::fromSigma(Vec2::Zero(), Vec2::UnitX(), 1.0, kR0);
  const ContactResult r = contactForce(f, Vec2(kR0 + kBallRadius, 0.0), kBallRadius, settings());
  EXPECT_NEAR(r.gap_m, 0.0, 1e-18);
  EXPECT_NEAR(r.force_on_ball.norm(), 0.02 * 5e-5 * std::log(2.0), 1e-18);
  EXPECT_NEAR(contactNormalForce(0.0, settings()), 0.02 * 5e-5 * std::log(2.0), 1e-18);
}

TEST(Contact, NormalIsTheEllipseNormalOnTheBoundary) {
  const Footprint f = droplet();
  for (double t = 0.0; t < 2.0 * M_PI; t += 0.37) {
    Vec2 point, normal;
    boundary(f, t, point, normal);
    const ContactResult r = contactForce(f, point, kBallRadius, settings());
    EXPECT_NEAR((r.normal - normal).norm(), 0.0, 1e-12) << t;
    EXPECT_NEAR(r.gap_m, -kBallRadius, 1e-15) << t;
    EXPECT_NEAR((r.force_on_ball.normalized() - normal).norm(), 0.0, 1e-12) << t;
  }
}

TEST(Contact, GapGradientIsTheNormalOnTheBoundary) {
  const Footprint f = droplet();
  const double h = 1e-9;
  for (double t = 0.1; t < 2.0 * M_PI; t += 0.5) {
    Vec2 point, normal;
    boundary(f, t, point, normal);
    Vec2 gradient;
    for (int k = 0; k < 2; ++k) {
      const Vec2 step = h * Vec2::Unit(k);
      gradient(k) = (contactForce(f, point + step, kBallRadius, settings()).gap_m -
                     contactForce(f, point - step, kBallRadius, settings()).gap_m) /
                    (2.0 * h);
    }
    EXPECT_NEAR((gradient - normal).norm(), 0.0, 1e-5) << t;
  }
}

TEST(Contact, GapMovesWithTheBallNearTheSurface) {
  // Near (not on) the surface the gap is a first-order distance: moving the ball along the
  // normal by d changes it by ≈ d, moving it along the tangent changes it little.
  const Footprint f = droplet();
  Vec2 point, normal;
  boundary(f, 2.0, point, normal);
  const Vec2 tangent(-normal.y(), normal.x());
  const Vec2 ball = point + 0.8e-3 * normal;
  const double d = 1e-6;
  const double g0 = contactForce(f, ball, kBallRadius, settings()).gap_m;
  const double g_normal = contactForce(f, ball + d * normal, kBallRadius, settings()).gap_m;
  const double g_tangent = contactForce(f, ball + d * tangent, kBallRadius, settings()).gap_m;
  EXPECT_NEAR((g_normal - g0) / d, 1.0, 0.1);
  EXPECT_NEAR((g_tangent - g0) / d, 0.0, 0.2);
  EXPECT_NEAR(g0, 0.8e-3 - kBallRadius, 0.1e-3);
}

TEST(Contact, RotatingDropletAndBallTogetherRotatesTheForce) {
  const Footprint f = droplet();
  const Vec2 ball = f.center + Vec2(1.5e-3, 2.8e-3);
  const ContactResult r = contactForce(f, ball, kBallRadius, settings());
  ASSERT_GT(r.force_on_ball.norm(), 1e-7);
  for (double angle : {0.3, 1.2, M_PI, -2.0}) {
    Footprint g = f;
    g.center = rotate(f.center, angle);
    g.axis = rotate(f.axis, angle);
    const ContactResult s = contactForce(g, rotate(ball, angle), kBallRadius, settings());
    EXPECT_NEAR(s.gap_m, r.gap_m, 1e-15) << angle;
    EXPECT_NEAR((s.force_on_ball - rotate(r.force_on_ball, angle)).norm(), 0.0, 1e-15) << angle;
  }
}

TEST(Contact, AxisSignDoesNotMatter) {
  Footprint f = droplet();
  const Vec2 ball = f.center + Vec2(-2.5e-3, 1.9e-3);
  const ContactResult r = contactForce(f, ball, kBallRadius, settings());
  f.axis = -f.axis;
  const ContactResult s = contactForce(f, ball, kBallRadius, settings());
  EXPECT_NEAR(s.gap_m, r.gap_m, 1e-18);
  EXPECT_NEAR((s.force_on_ball - r.force_on_ball).norm(), 0.0, 1e-18);
}

TEST(Contact, PushesTheBallAwayFromTheDroplet) {
  const Footprint f = droplet();
  for (double angle = 0.0; angle < 2.0 * M_PI; angle += 0.4) {
    const Vec2 ball = f.center + 3e-3 * Vec2(std::cos(angle), std::sin(angle));
    const ContactResult r = contactForce(f, ball, kBallRadius, settings());
    ASSERT_GT(r.force_on_ball.norm(), 0.0);
    EXPECT_GT(r.force_on_ball.dot(ball - f.center), 0.0) << angle;
  }
}

TEST(Contact, BallAtTheDropletCentreIsFinite) {
  // At the origin, so that the tiny offsets survive the addition.
  const Footprint f = Footprint::fromSigma(Vec2::Zero(), droplet().axis, 2.0, kR0);
  for (const Vec2& offset : {Vec2(0.0, 0.0), Vec2(1e-300, 0.0), Vec2(0.0, -1e-310)}) {
    const ContactResult r = contactForce(f, f.center + offset, kBallRadius, settings());
    EXPECT_TRUE(r.force_on_ball.allFinite());
    EXPECT_TRUE(std::isfinite(r.gap_m));
    EXPECT_NEAR(r.normal.norm(), 1.0, 1e-12);
    // The deepest overlap the model knows: between -a and -b, less the ball radius.
    EXPECT_LE(r.gap_m, -f.b - kBallRadius + 1e-15);
    EXPECT_GE(r.gap_m, -f.a - kBallRadius - 1e-15);
  }
}

}  // namespace
}  // namespace ferro
