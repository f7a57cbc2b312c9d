// The geometry of pushing (paper III.B, appendix): the critical convergence angle (12)/(16)
// against the ellipse itself, the convergent region of Fig. 4(c), the ball's progress along
// multi-lap paths and the approach round the ball.

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "ferro/model/contact.hpp"
#include "ferro/model/deformation.hpp"
#include "ferro/mpc/pid_transport.hpp"
#include "ferro/mpc/transport_geometry.hpp"

namespace ferro::mpc {
namespace {

constexpr double kR0 = 2.5e-3;
constexpr double kDeg = M_PI / 180.0;

Footprint shape(double sigma, double theta) {
  // Path along +x (t), its normal +y (n); the long axis turned by theta from n towards t.
  return Footprint::fromSigma(Vec2::Zero(), pushAxis(theta, Vec2::UnitX()), sigma, kR0);
}

/// The boundary point whose outward normal is the push direction t = +x, found on the ellipse
/// itself: the boundary point furthest along t (dense scan of the parameter, then refined).
Vec2 frontPoint(const Footprint& f) {
  const Vec2 across(-f.axis.y(), f.axis.x());
  const auto point = [&](double u) { return Vec2(f.a * std::cos(u) * f.axis + f.b * std::sin(u) * across); };
  double best = 0.0;
  for (int i = 0; i < 20000; ++i) {
    const double u = 2.0 * M_PI * i / 20000.0;
    if (point(u).x() > point(best).x()) best = u;
  }
  double lo = best - 1e-3, hi = best + 1e-3;
  for (int i = 0; i < 100; ++i) {
    const double m1 = lo + (hi - lo) / 3.0, m2 = hi - (hi - lo) / 3.0;
    (point(m1).x() < point(m2).x() ? lo : hi) = point(m1).x() < point(m2).x() ? m1 : m2;
  }
  return point(0.5 * (lo + hi));
}

TEST(CriticalOffset, Equation12IsTheEllipsesFrontPointOffset) {
  for (double sigma : {1.5, 2.0, 3.0}) {
    for (double theta_deg = 5.0; theta_deg < 90.0; theta_deg += 5.0) {
      const Footprint f = shape(sigma, theta_deg * kDeg);
      const Vec2 m = frontPoint(f);
      EXPECT_NEAR(criticalOffset(theta_deg * kDeg, f.a, f.b), m.y(), 1e-9) << sigma << " " << theta_deg;
      // The contact model agrees: a point touching there is pushed exactly along the path. (For a
      // ball of finite radius the model's first-order distance turns the normal slightly, by up
      // to 5° for a 1 mm radius: docs/transport.md.)
      const double r = 1e-7;
      const ContactResult touch = contactForce(f, m + r * Vec2::UnitX(), r, ContactSettings{});
      EXPECT_NEAR(touch.normal.y(), 0.0, 1e-4) << sigma << " " << theta_deg;
    }
  }
}

TEST(CriticalOffset, CriticalAnglesInvertItAndBracketTheLargestOffset) {
  const Footprint f = shape(2.0, 0.0);
  const double top = maxCriticalOffset(f.a, f.b);
  EXPECT_NEAR(top, f.a - f.b, 1e-15);
  EXPECT_NEAR(criticalOffset(maxCriticalAngle(f.a, f.b), f.a, f.b), top, 1e-12);
  for (double theta = 1e-3; theta < M_PI / 2.0; theta += 1e-3) EXPECT_LE(criticalOffset(theta, f.a, f.b), top + 1e-15);
  for (double d : {1e-6, 1e-4, 0.5e-3, 1e-3, 1.5e-3, 0.99 * top}) {
    double t1 = 0.0, t2 = 0.0;
    ASSERT_TRUE(criticalAngles(d, f.a, f.b, t1, t2)) << d;
    EXPECT_LT(t1, maxCriticalAngle(f.a, f.b));
    EXPECT_GT(t2, maxCriticalAngle(f.a, f.b));
    EXPECT_NEAR(criticalOffset(t1, f.a, f.b), d, 1e-9 * top) << d;
    EXPECT_NEAR(criticalOffset(t2, f.a, f.b), d, 1e-9 * top) << d;
    // Signs do not matter: the angles are of |d|.
    double m1 = 0.0, m2 = 0.0;
    ASSERT_TRUE(criticalAngles(-d, f.a, f.b, m1, m2));
    EXPECT_EQ(m1, t1);
    EXPECT_EQ(m2, t2);
  }
  double t1 = 0.0, t2 = 0.0;
  EXPECT_FALSE(criticalAngles(1.01 * top, f.a, f.b, t1, t2));
}

TEST(CriticalOffset, ConvergentRegionWidensWithSigma) {
  // Fig. 4(c): a round droplet cannot turn the ball back; the range of convergent angles for an
  // offset of 1 mm, and the largest offset any angle corrects, grow with sigma.
  double t1 = 0.0, t2 = 0.0;
  EXPECT_FALSE(criticalAngles(1e-3, kR0, kR0, t1, t2));
  double previous_width = 0.0, previous_top = 0.0;
  for (double sigma : {1.5, 2.0, 2.5, 3.0, 3.5}) {
    const Footprint f = shape(sigma, 0.0);
    ASSERT_TRUE(criticalAngles(1e-3, f.a, f.b, t1, t2)) << sigma;
    EXPECT_GT(t2 - t1, previous_width) << sigma;
    EXPECT_GT(maxCriticalOffset(f.a, f.b), previous_top) << sigma;
    previous_width = t2 - t1;
    previous_top = maxCriticalOffset(f.a, f.b);
  }
}

/// Lateral force on a ball at offset d off the droplet's centre line, slightly pressed into the
/// droplet's front, pushed along +x with the long axis at theta.
double lateralPush(double sigma, double theta, double d) {
  const Footprint f = shape(sigma, theta);
  const double r = 1e-3;
  // Back the ball off along +x until it just overlaps the footprint by 20 µm.
  double lo = 0.0, hi = 10e-3;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (contactForce(f, Vec2(mid, d), r, ContactSettings{}).gap_m < -20e-6 ? lo : hi) = mid;
  }
  return contactForce(f, Vec2(hi, d), r, ContactSettings{}).force_on_ball.y();
}

TEST(CriticalOffset, BetweenTheCriticalAnglesTheBallIsPushedBackTowardsTheLine) {
  const Footprint f = shape(2.0, 0.0);
  for (double d : {0.3e-3, 0.8e-3, 1.4e-3}) {
    double t1 = 0.0, t2 = 0.0;
    ASSERT_TRUE(criticalAngles(d, f.a, f.b, t1, t2));
    EXPECT_LT(lateralPush(2.0, 0.5 * (t1 + t2), d), 0.0) << d;
    EXPECT_LT(lateralPush(2.0, t1 + 0.05 * (t2 - t1), d), 0.0) << d;
    EXPECT_LT(lateralPush(2.0, t2 - 0.05 * (t2 - t1), d), 0.0) << d;
    EXPECT_GT(lateralPush(2.0, 0.5 * t1, d), 0.0) << d;
    EXPECT_GT(lateralPush(2.0, 0.5 * (t2 + M_PI / 2.0), d), 0.0) << d;
    // A ball on the other side mirrors it.
    EXPECT_GT(lateralPush(2.0, -0.5 * (t1 + t2), -d), 0.0) << d;
  }
}

TEST(DecidePush, FollowsTheRule) {
  const Footprint f = shape(2.0, 0.0);
  PidTransportSettings s;
  EXPECT_EQ(decidePush(0.5 * s.dead_band_m, f.a, f.b, s).theta_rad, 0.0);
  EXPECT_EQ(decidePush(-0.5 * s.dead_band_m, f.a, f.b, s).shift_m, 0.0);
  for (double d : {0.1e-3, -0.2e-3, 0.5e-3}) {
    const PushDecision p = decidePush(d, f.a, f.b, s);
    double t1 = 0.0, t2 = 0.0;
    ASSERT_TRUE(criticalAngles(d, f.a, f.b, t1, t2));
    EXPECT_GT(std::abs(p.theta_rad), t1) << d;
    EXPECT_LT(std::abs(p.theta_rad), t2) << d;
    EXPECT_GT(p.theta_rad * d, 0.0) << d;
    EXPECT_EQ(p.shift_m, 0.0);
  }
  for (double d : {1.2e-3, -2.5e-3}) {
    const PushDecision p = decidePush(d, f.a, f.b, s);
    EXPECT_NEAR(p.theta_rad, std::copysign(maxCriticalAngle(f.a, f.b), d), 1e-15);
    EXPECT_NEAR(p.shift_m, d + std::copysign(s.shift_margin_m, d), 1e-15);
  }
}

TEST(PathProgress, CountsEveryLapOfACircle) {
  const auto circle = control::makeCircle(Vec2::Zero(), 12.5e-3, 0.17, 0.3, 2.0);
  PathProgress progress(*circle);
  progress.reset(circle->sample(0.0).position);
  double previous = progress.arcLength();
  EXPECT_NEAR(previous, 0.0, 1e-9);
  const double dt = 0.02;
  for (double t = dt; t <= circle->duration(); t += dt) {
    // A point wobbling across the path.
    const control::PathSample s = circle->sample(t);
    const Vec2 normal(-s.tangent.y(), s.tangent.x());
    const double s_now = progress.update(s.position + 0.4e-3 * std::sin(3.0 * t) * normal);
    EXPECT_GE(s_now, previous - 1e-9) << t;
    EXPECT_NEAR(s_now, s.arc_length_m, 1e-6) << t;
    EXPECT_NEAR(progress.crossTrack(), 0.4e-3 * std::abs(std::sin(3.0 * t)), 1e-6) << t;
    previous = s_now;
  }
  EXPECT_NEAR(previous, circle->length(), 1e-4);
}

TEST(PathProgress, APointAHairBehindTheStartOfACircleIsAtTheStart) {
  // Camera noise puts the ball a little behind the start of a two-lap circle; arcLengthAt
  // would put it at the end of the first lap, a lap ahead of the task.
  const auto circle = control::makeCircle(Vec2::Zero(), 12.5e-3, 0.17, 0.0, 2.0);
  PathProgress progress(*circle);
  progress.reset(Vec2(12.55e-3, -0.05e-3));
  EXPECT_NEAR(progress.arcLength(), 0.0, 1e-9);
  EXPECT_GT(circle->arcLengthAt(Vec2(12.55e-3, -0.05e-3)), 0.07);
  // Half a lap round, it is half a lap round.
  progress.reset(Vec2(-12.5e-3, 0.1e-3));
  EXPECT_NEAR(progress.arcLength(), 12.5e-3 * std::atan2(0.1e-3, -12.5e-3), 1e-8);
}

TEST(PathProgress, PassesPolylineCorners) {
  const auto path = control::makePolyline({Vec2(0, 0), Vec2(5e-3, 0), Vec2(5e-3, 5e-3), Vec2(0, 5e-3)}, 1e-3, false);
  PathProgress progress(*path);
  progress.reset(Vec2(0.0, 0.2e-3));
  for (double s = 0.0; s <= path->length(); s += 0.1e-3) {
    const double got = progress.update(path->atArcLength(s).position);
    EXPECT_NEAR(got, s, 1e-6) << s;
  }
}

TEST(Approach, LeadsRoundTheBallToTheStagingPoint) {
  const Vec2 ball(1e-3, 2e-3);
  const Vec2 t = Vec2(1.0, 1.0).normalized();
  ApproachGeometry g;
  g.standoff_m = 4e-3;
  g.side_clearance_m = 5.5e-3;
  g.behind_width_m = 1e-3;
  g.tolerance_m = 0.3e-3;
  const Vec2 n(-t.y(), t.x());
  for (const Vec2& offset :
       {Vec2(8e-3 * t), Vec2(3e-3 * t + 1e-3 * n), Vec2(-1e-3 * n), Vec2(-8e-3 * t + 6e-3 * n), Vec2(-2e-3 * t)}) {
    Vec2 droplet = ball + offset;
    double closest = 1.0;
    for (int i = 0; i < 20000; ++i) {
      droplet = stepTowards(droplet, approachWaypoint(droplet, ball, t, g), 1e-5);
      closest = std::min(closest, (droplet - ball).norm());
    }
    EXPECT_NEAR((droplet - (ball - g.standoff_m * t)).norm(), 0.0, 1e-9) << offset.transpose();
    // It comes no nearer than where it counts as behind the ball, except when it started nearer.
    EXPECT_GE(closest, std::min(g.standoff_m - g.tolerance_m, offset.norm()) - 1e-9) << offset.transpose();
  }
}

}  // namespace
}  // namespace ferro::mpc
