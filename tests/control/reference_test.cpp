#include "ferro/control/reference.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>

namespace ferro::control {
namespace {

constexpr double kTol = 1e-12;

void expectNear(const Vec2& a, const Vec2& b, double tol) {
  EXPECT_NEAR(a.x(), b.x(), tol);
  EXPECT_NEAR(a.y(), b.y(), tol);
}

/// Central differences of position and velocity must agree with the analytic derivatives.
void expectDerivativesConsistent(const Path& path, double t) {
  const double h = 1e-5;
  const PathSample s = path.sample(t);
  const Vec2 v_fd = (path.sample(t + h).position - path.sample(t - h).position) / (2 * h);
  const Vec2 a_fd = (path.sample(t + h).velocity - path.sample(t - h).velocity) / (2 * h);
  const double v_scale = std::max(1.0, s.velocity.norm());
  expectNear(s.velocity, v_fd, 1e-8 * v_scale);
  expectNear(s.acceleration, a_fd, 1e-6 * std::max(1.0, s.acceleration.norm()));
  if (s.velocity.norm() > 0.0) expectNear(s.tangent, s.velocity.normalized(), 1e-12);
  EXPECT_NEAR(s.tangent.norm(), 1.0, 1e-12);
}

TEST(Circle, PositionVelocityAccelerationAndArcLength) {
  const Vec2 c(0.002, -0.001);
  const double r = 0.0132, omega = 0.4, phase = 0.3;
  const auto path = makeCircle(c, r, omega, phase, 2.0);
  for (double t : {0.0, 1.0, 3.7, 12.0, 30.0}) {
    const PathSample s = path->sample(t);
    const double phi = phase + omega * t;
    expectNear(s.position, c + r * Vec2(std::cos(phi), std::sin(phi)), kTol);
    expectNear(s.velocity, r * omega * Vec2(-std::sin(phi), std::cos(phi)), kTol);
    expectNear(s.acceleration, -r * omega * omega * Vec2(std::cos(phi), std::sin(phi)), kTol);
    EXPECT_NEAR(s.arc_length_m, r * omega * t, kTol);
    if (t > 0.0) expectDerivativesConsistent(*path, t);
  }
  EXPECT_NEAR(path->duration(), 2.0 * 2.0 * M_PI / omega, kTol);
  EXPECT_NEAR(path->length(), 2.0 * 2.0 * M_PI * r, kTol);
}

TEST(Circle, ClockwiseTangentFollowsTravel) {
  const auto path = makeCircle(Vec2::Zero(), 0.01, -0.5, 0.0, 1.0);
  const PathSample s = path->sample(0.0);
  // Starting at +x and turning clockwise means heading towards -y.
  expectNear(s.tangent, Vec2(0.0, -1.0), kTol);
  expectNear(s.velocity, Vec2(0.0, -0.005), kTol);
  EXPECT_NEAR(path->sample(2.0).arc_length_m, 0.01 * 0.5 * 2.0, kTol);
  EXPECT_NEAR(path->duration(), 2.0 * M_PI / 0.5, kTol);
  expectDerivativesConsistent(*path, 1.3);
}

TEST(Circle, HeldStillBeforeStartAndAfterEnd) {
  const auto path = makeCircle(Vec2::Zero(), 0.01, 0.5, 0.0, 0.25);
  const double end = path->duration();
  EXPECT_NEAR(end, 0.5 * M_PI / 0.5, kTol);
  const PathSample after = path->sample(end + 5.0);
  expectNear(after.position, Vec2(0.0, 0.01), kTol);
  EXPECT_EQ(after.velocity, Vec2::Zero());
  EXPECT_EQ(after.acceleration, Vec2::Zero());
  expectNear(after.tangent, Vec2(-1.0, 0.0), kTol);
  EXPECT_NEAR(after.arc_length_m, path->length(), kTol);
  const PathSample before = path->sample(-1.0);
  expectNear(before.position, Vec2(0.01, 0.0), kTol);
  EXPECT_EQ(before.velocity, Vec2::Zero());
  EXPECT_EQ(before.arc_length_m, 0.0);
}

TEST(Circle, EndlessHasInfiniteDuration) {
  const auto path = makeCircle(Vec2::Zero(), 0.01, 0.2, 0.0, 0.0);
  EXPECT_TRUE(std::isinf(path->duration()));
  EXPECT_TRUE(std::isinf(path->length()));
  // Still moving long after many laps.
  const PathSample s = path->sample(1000.0);
  EXPECT_NEAR(s.velocity.norm(), 0.002, kTol);
  EXPECT_NEAR(s.arc_length_m, 0.01 * 0.2 * 1000.0, 1e-9);
}

TEST(Circle, DistanceAndArcLengthOfKnownPoints) {
  const Vec2 c(0.001, 0.002);
  const double r = 0.01;
  const auto ccw = makeCircle(c, r, 0.2, M_PI / 2.0, 1.0);
  EXPECT_NEAR(ccw->distanceTo(c + Vec2(0.0, 0.013)), 0.003, kTol);
  EXPECT_NEAR(ccw->distanceTo(c + Vec2(-0.004, 0.0)), 0.006, kTol);
  EXPECT_NEAR(ccw->distanceTo(c), r, kTol);
  // From the top, counter-clockwise: left is a quarter, bottom a half, right three quarters.
  EXPECT_NEAR(ccw->arcLengthAt(c + Vec2(0.0, 0.02)), 0.0, kTol);
  EXPECT_NEAR(ccw->arcLengthAt(c + Vec2(-0.005, 0.0)), 0.5 * M_PI * r, kTol);
  EXPECT_NEAR(ccw->arcLengthAt(c + Vec2(0.0, -0.03)), M_PI * r, kTol);
  EXPECT_NEAR(ccw->arcLengthAt(c + Vec2(0.02, 0.0)), 1.5 * M_PI * r, kTol);
  // Clockwise from the top, the right side comes first.
  const auto cw = makeCircle(c, r, -0.2, M_PI / 2.0, 1.0);
  EXPECT_NEAR(cw->arcLengthAt(c + Vec2(0.02, 0.0)), 0.5 * M_PI * r, kTol);
  EXPECT_NEAR(cw->arcLengthAt(c + Vec2(-0.02, 0.0)), 1.5 * M_PI * r, kTol);
  // Two laps: the value within the first lap.
  const auto two = makeCircle(c, r, 0.2, 0.0, 2.0);
  EXPECT_NEAR(two->arcLengthAt(c + Vec2(0.0, 0.01)), 0.5 * M_PI * r, kTol);
}

TEST(Circle, ArcLengthAtInvertsAtArcLength) {
  const auto path = makeCircle(Vec2(0.003, 0.0), 0.012, -0.3, 1.0, 1.0);
  for (double s : {0.004, 0.03, 0.07}) {
    const PathSample p = path->atArcLength(s);
    EXPECT_NEAR(p.arc_length_m, s, kTol);
    EXPECT_NEAR(path->arcLengthAt(p.position), s, 1e-12);
    EXPECT_NEAR(path->distanceTo(p.position), 0.0, 1e-15);
  }
  EXPECT_NEAR(path->atArcLength(1.0).arc_length_m, path->length(), kTol);
  EXPECT_NEAR(path->atArcLength(-1.0).arc_length_m, 0.0, kTol);
}

TEST(Circle, PartialArcMeasuresToItsEnds) {
  // A quarter from +x to +y; a point at -x is nearest the +y end.
  const auto path = makeCircle(Vec2::Zero(), 0.01, 1.0, 0.0, 0.25);
  EXPECT_NEAR(path->distanceTo(Vec2(-0.01, 0.0)), std::sqrt(2.0) * 0.01, kTol);
  EXPECT_NEAR(path->arcLengthAt(Vec2(-0.01, 0.001)), path->length(), kTol);
  EXPECT_NEAR(path->arcLengthAt(Vec2(0.001, -0.01)), 0.0, kTol);
  EXPECT_NEAR(path->distanceTo(Vec2(0.005, 0.005)), 0.01 - std::sqrt(2.0) * 0.005, kTol);
}

TEST(Line, ConstantSpeedThenHeldAtTheEnd) {
  const Vec2 from(-0.01, 0.0), to(0.02, 0.04);  // 50 mm long
  const auto path = makeLine(from, to, 0.002);
  EXPECT_NEAR(path->length(), 0.05, kTol);
  EXPECT_NEAR(path->duration(), 25.0, kTol);
  const Vec2 dir = (to - from) / 0.05;
  const PathSample mid = path->sample(10.0);
  expectNear(mid.position, from + 0.02 * dir, kTol);
  expectNear(mid.velocity, 0.002 * dir, kTol);
  EXPECT_EQ(mid.acceleration, Vec2::Zero());
  expectNear(mid.tangent, dir, kTol);
  EXPECT_NEAR(mid.arc_length_m, 0.02, kTol);
  expectDerivativesConsistent(*path, 10.0);
  const PathSample end = path->sample(100.0);
  expectNear(end.position, to, kTol);
  EXPECT_EQ(end.velocity, Vec2::Zero());
  expectNear(end.tangent, dir, kTol);
  EXPECT_NEAR(end.arc_length_m, 0.05, kTol);
  expectNear(path->sample(-3.0).position, from, kTol);
  EXPECT_EQ(path->sample(-3.0).velocity, Vec2::Zero());
}

TEST(Line, DistanceAndArcLengthOfKnownPoints) {
  const auto path = makeLine(Vec2(0.0, 0.0), Vec2(0.02, 0.0), 0.001);
  EXPECT_NEAR(path->distanceTo(Vec2(0.005, 0.003)), 0.003, kTol);
  EXPECT_NEAR(path->arcLengthAt(Vec2(0.005, 0.003)), 0.005, kTol);
  // Beyond the ends the nearest point is the end itself.
  EXPECT_NEAR(path->distanceTo(Vec2(-0.003, 0.004)), 0.005, kTol);
  EXPECT_NEAR(path->arcLengthAt(Vec2(-0.003, 0.004)), 0.0, kTol);
  EXPECT_NEAR(path->arcLengthAt(Vec2(0.03, -0.001)), 0.02, kTol);
}

TEST(Polyline, ConstantSpeedThroughVertices) {
  // An L: 10 mm along +x, then 20 mm along +y.
  const std::vector<Vec2> pts{Vec2(0.0, 0.0), Vec2(0.01, 0.0), Vec2(0.01, 0.02)};
  const auto path = makePolyline(pts, 0.002, false);
  EXPECT_NEAR(path->length(), 0.03, kTol);
  EXPECT_NEAR(path->duration(), 15.0, kTol);
  expectNear(path->sample(2.5).position, Vec2(0.005, 0.0), kTol);
  expectNear(path->sample(2.5).velocity, Vec2(0.002, 0.0), kTol);
  expectNear(path->sample(10.0).position, Vec2(0.01, 0.01), kTol);
  expectNear(path->sample(10.0).velocity, Vec2(0.0, 0.002), kTol);
  expectNear(path->sample(10.0).tangent, Vec2(0.0, 1.0), kTol);
  EXPECT_NEAR(path->sample(10.0).arc_length_m, 0.02, kTol);
  expectDerivativesConsistent(*path, 7.0);
  const PathSample end = path->sample(20.0);
  expectNear(end.position, Vec2(0.01, 0.02), kTol);
  EXPECT_EQ(end.velocity, Vec2::Zero());
}

TEST(Polyline, ClosedAddsTheClosingSegment) {
  const std::vector<Vec2> square{Vec2(0.0, 0.0), Vec2(0.01, 0.0), Vec2(0.01, 0.01), Vec2(0.0, 0.01)};
  const auto open = makePolyline(square, 0.001, false);
  const auto closed = makePolyline(square, 0.001, true);
  EXPECT_NEAR(open->length(), 0.03, kTol);
  EXPECT_NEAR(closed->length(), 0.04, kTol);
  EXPECT_NEAR(closed->duration(), 40.0, kTol);
  // On the closing segment, heading back down to the start.
  expectNear(closed->sample(35.0).position, Vec2(0.0, 0.005), kTol);
  expectNear(closed->sample(35.0).velocity, Vec2(0.0, -0.001), kTol);
  expectNear(closed->sample(50.0).position, Vec2::Zero(), kTol);
  EXPECT_NEAR(closed->arcLengthAt(Vec2(-0.002, 0.006)), 0.034, kTol);
  EXPECT_NEAR(closed->distanceTo(Vec2(-0.002, 0.006)), 0.002, kTol);
  // The open one does not have that side: the nearest point is its end.
  EXPECT_NEAR(open->distanceTo(Vec2(-0.002, 0.006)), std::hypot(0.002, 0.004), kTol);
  // Repeating the first point does not add a second closing segment.
  std::vector<Vec2> repeated = square;
  repeated.push_back(square.front());
  EXPECT_NEAR(makePolyline(repeated, 0.001, true)->length(), 0.04, kTol);
}

TEST(Polyline, DistanceIsTheMinimumOverSegments) {
  // Binary fractions keep the arithmetic exact, so the tie below is a true tie.
  const double a = 0.0078125;
  const std::vector<Vec2> zig{Vec2(0.0, 0.0), Vec2(a, a), Vec2(2.0 * a, 0.0)};
  const auto path = makePolyline(zig, 0.001, false);
  const double seg = std::sqrt(2.0) * a;
  // Below the apex, equidistant from both segments: the first one wins.
  EXPECT_NEAR(path->distanceTo(Vec2(a, 0.0)), 0.5 * seg, kTol);
  EXPECT_NEAR(path->arcLengthAt(Vec2(a, 0.0)), 0.5 * seg, kTol);
  // Near the second segment: 0.1 a / sqrt 2 off it, 1.1 a / sqrt 2 along it.
  EXPECT_NEAR(path->distanceTo(Vec2(1.5 * a, 0.4 * a)), 0.1 * a / std::sqrt(2.0), kTol);
  EXPECT_NEAR(path->arcLengthAt(Vec2(1.5 * a, 0.4 * a)), seg + 1.1 * a / std::sqrt(2.0), kTol);
  // Above the apex the nearest point is the apex.
  EXPECT_NEAR(path->distanceTo(Vec2(a, 1.2 * a)), 0.2 * a, kTol);
  EXPECT_NEAR(path->arcLengthAt(Vec2(a, 1.2 * a)), seg, kTol);
}

TEST(Paths, BadArgumentsThrow) {
  EXPECT_THROW(makeCircle(Vec2::Zero(), 0.0, 0.2, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(makeCircle(Vec2::Zero(), -0.01, 0.2, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(makeCircle(Vec2::Zero(), 0.01, 0.0, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(makeCircle(Vec2::Zero(), 0.01, 0.2, 0.0, -1.0), std::invalid_argument);
  EXPECT_THROW(makeCircle(Vec2::Zero(), std::nan(""), 0.2, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(makeLine(Vec2::Zero(), Vec2::Zero(), 0.001), std::invalid_argument);
  EXPECT_THROW(makeLine(Vec2::Zero(), Vec2::UnitX(), 0.0), std::invalid_argument);
  EXPECT_THROW(makeLine(Vec2::Zero(), Vec2::UnitX(), -1.0), std::invalid_argument);
  EXPECT_THROW(makePolyline({}, 0.001, false), std::invalid_argument);
  EXPECT_THROW(makePolyline({Vec2::UnitX()}, 0.001, false), std::invalid_argument);
  EXPECT_THROW(makePolyline({Vec2::UnitX(), Vec2::UnitX()}, 0.001, true), std::invalid_argument);
  EXPECT_THROW(makePolyline({Vec2::Zero(), Vec2::UnitX()}, 0.0, false), std::invalid_argument);
  try {
    makeCircle(Vec2::Zero(), -0.01, 0.2, 0.0, 1.0);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("radius_m"), std::string::npos) << e.what();
  }
}

TEST(Reference, TolerancesOutsideTheirRangesAreRefusedAndOnlyADeformationCarriesThem) {
  const std::shared_ptr<const Path> circle = makeCircle(Vec2::Zero(), 0.01, 0.5, 0.0, 1.0);
  DeformationSpec spec;
  spec.mode = DeformationMode::kTangential;
  spec.sigma = 2.0;
  for (double bad : {0.0, -0.1, M_PI / 2, std::nan("")}) {
    DeformationSpec s = spec;
    s.tolerance_rad = bad;
    EXPECT_THROW(Reference(circle, s), std::invalid_argument) << bad;
  }
  for (double bad : {-0.1, std::nan(""), std::numeric_limits<double>::infinity()}) {
    DeformationSpec s = spec;
    s.sigma_tolerance = bad;
    EXPECT_THROW(Reference(circle, s), std::invalid_argument) << bad;
  }
  spec.tolerance_rad = 0.1;
  spec.sigma_tolerance = 0.2;
  EXPECT_DOUBLE_EQ(Reference(circle, spec).sample(1.0).tolerance_rad, 0.1);
  EXPECT_DOUBLE_EQ(Reference(circle, spec).sample(1.0).sigma_tolerance, 0.2);
  spec.mode = DeformationMode::kNone;
  EXPECT_EQ(Reference(circle, spec).sample(1.0).tolerance_rad, 0.0);
  EXPECT_EQ(Reference(circle, spec).sample(1.0).sigma_tolerance, 0.0);
}

TEST(Reference, DeformationAxes) {
  const std::shared_ptr<const Path> circle = makeCircle(Vec2(0.001, 0.0), 0.01, 0.5, 0.0, 1.0);
  const double t = 1.0;  // phi = 0.5
  const PathSample s = circle->sample(t);

  DeformationSpec none;
  const ReferenceSample n = Reference(circle, none).sample(t);
  EXPECT_FALSE(n.has_deformation);
  expectNear(n.path.position, s.position, 0.0);

  DeformationSpec radial;
  radial.mode = DeformationMode::kRadial;
  radial.sigma = 1.8;
  radial.center = Vec2(0.001, 0.0);
  const ReferenceSample r = Reference(circle, radial).sample(t);
  EXPECT_TRUE(r.has_deformation);
  EXPECT_EQ(r.sigma, 1.8);
  expectNear(r.axis, Vec2(std::cos(0.5), std::sin(0.5)), kTol);

  DeformationSpec tangential = radial;
  tangential.mode = DeformationMode::kTangential;
  expectNear(Reference(circle, tangential).sample(t).axis, Vec2(-std::sin(0.5), std::cos(0.5)), kTol);

  DeformationSpec fixed = radial;
  fixed.mode = DeformationMode::kFixed;
  fixed.angle_rad = 2.0;
  expectNear(Reference(circle, fixed).sample(t).axis, Vec2(std::cos(2.0), std::sin(2.0)), kTol);
}

TEST(Reference, RadialAxisThroughTheCentreFallsBackToTheTangent) {
  // A diagonal line through the radial centre (binary fractions: it passes exactly through it
  // at t = 8 s). The radial axis is the line's axis on both sides, and the tangent at the centre.
  const double u = 0.001953125;
  const Vec2 dir = Vec2(3.0, 4.0) / 5.0;
  const std::shared_ptr<const Path> line = makeLine(Vec2(-3.0 * u, -4.0 * u), Vec2(3.0 * u, 4.0 * u), 5.0 * u / 8.0);
  DeformationSpec radial;
  radial.mode = DeformationMode::kRadial;
  radial.sigma = 1.5;
  const Reference ref(line, radial);
  ASSERT_EQ(ref.sample(8.0).path.position, Vec2::Zero());
  const Vec2 at = ref.sample(8.0).axis;
  EXPECT_TRUE(at.allFinite());
  EXPECT_NEAR(at.dot(dir), 1.0, kTol);
  EXPECT_NEAR(std::abs(ref.sample(7.5).axis.dot(dir)), 1.0, kTol);
  EXPECT_NEAR(std::abs(ref.sample(8.5).axis.dot(dir)), 1.0, kTol);
}

TEST(Reference, BadArgumentsThrow) {
  const std::shared_ptr<const Path> line = makeLine(Vec2::Zero(), Vec2::UnitX(), 0.001);
  DeformationSpec spec;
  spec.sigma = 0.5;
  EXPECT_THROW(Reference(line, spec), std::invalid_argument);
  spec.sigma = std::numeric_limits<double>::infinity();
  EXPECT_THROW(Reference(line, spec), std::invalid_argument);
  EXPECT_THROW(Reference(nullptr, DeformationSpec{}), std::invalid_argument);
}

}  // namespace
}  // namespace ferro::control
