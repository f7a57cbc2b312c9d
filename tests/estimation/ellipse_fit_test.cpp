// The direct ellipse fit: exact points, an arc only, and degenerate input.

#include "ferro/estimation/ellipse_fit.hpp"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "ferro/model/deformation.hpp"
#include "ferro/model/random_draws.hpp"

namespace ferro::estimation {
namespace {

std::vector<Vec2> onEllipse(const Vec2& c, double a, double b, double angle, double from, double to, int n) {
  const Vec2 u(std::cos(angle), std::sin(angle)), w(-u.y(), u.x());
  std::vector<Vec2> points;
  for (int i = 0; i < n; ++i) {
    const double t = from + (to - from) * i / (n - 1);
    points.push_back(c + a * std::cos(t) * u + b * std::sin(t) * w);
  }
  return points;
}

TEST(EllipseFitTest, RecoversAnEllipseFromPointsOnIt) {
  const std::vector<Vec2> points = onEllipse(Vec2(300.5, -20.25), 40.0, 15.0, 0.7, 0.0, 2 * M_PI, 50);
  Ellipse e;
  ASSERT_TRUE(fitEllipse(points.data(), points.size(), e));
  EXPECT_LT((e.centre - Vec2(300.5, -20.25)).norm(), 1e-9);
  EXPECT_NEAR(e.semi_major, 40.0, 1e-9);
  EXPECT_NEAR(e.semi_minor, 15.0, 1e-9);
  EXPECT_NEAR(axialAngleDifference(std::atan2(e.axis.y(), e.axis.x()), 0.7), 0.0, 1e-9);
}

TEST(EllipseFitTest, AnArcOfNoisyPointsStillGivesTheWholeEllipse) {
  // Two thirds of the edge, as of a droplet cut by the image border, with 0.05 px noise.
  std::vector<Vec2> points = onEllipse(Vec2(10.0, 5.0), 30.0, 20.0, -0.3, -2.0, 2.2, 200);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0.0, 0.05);
  for (Vec2& p : points) p += drawVec2([&] { return noise(rng); });
  Ellipse e;
  ASSERT_TRUE(fitEllipse(points.data(), points.size(), e));
  EXPECT_LT((e.centre - Vec2(10.0, 5.0)).norm(), 0.1);
  EXPECT_NEAR(e.semi_major / e.semi_minor, 1.5, 0.01);
}

TEST(EllipseFitTest, RefusesTooFewOrCollinearPoints) {
  Ellipse e;
  const std::vector<Vec2> few = onEllipse(Vec2::Zero(), 2.0, 1.0, 0.0, 0.0, 3.0, 5);
  EXPECT_FALSE(fitEllipse(few.data(), few.size(), e));
  std::vector<Vec2> line;
  for (int i = 0; i < 20; ++i) line.push_back(Vec2(i, 2.0 * i));
  EXPECT_FALSE(fitEllipse(line.data(), line.size(), e));
}

}  // namespace
}  // namespace ferro::estimation
