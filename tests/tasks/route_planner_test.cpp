#include "ferro/tasks/route_planner.hpp"

#include <gtest/gtest.h>

#include "ferro/tasks/clearance.hpp"
#include "tasks/task_scenes.hpp"

namespace ferro::tasks {
namespace {

using test::mm;

constexpr double kRadius = 2.5e-3;
constexpr double kClearance = 1e-3;

/// Every leg of the route keeps the clearance (the first may start closer, and get no closer).
void expectClear(const RoutePlanner& planner, const std::vector<Vec2>& route, const std::vector<Obstacle>& bodies,
                 double first_clearance = kClearance) {
  ASSERT_GE(route.size(), 2u);
  for (std::size_t i = 1; i < route.size(); ++i) {
    EXPECT_GE(planner.legClearance(route[i - 1], route[i], kRadius, bodies),
              (i == 1 ? first_clearance : kClearance) - 1e-9)
        << "leg " << i;
  }
}

TEST(RoutePlannerTest, AClearWayIsOneStraightLeg) {
  RoutePlanner planner(30e-3, {});
  const auto route = planner.plan(mm(-10, 0), mm(10, 0), kRadius, kClearance, {});
  ASSERT_TRUE(route);
  EXPECT_EQ(route->size(), 2u);
}

TEST(RoutePlannerTest, TheRouteGoesRoundAWallAndEveryLegStaysClear) {
  RoutePlanner planner(30e-3, {});
  const std::vector<Obstacle> bodies{test::wall(mm(0, -12), mm(0, 12), 1.0), test::post(mm(-6, 3), 3.0),
                                     discBody(mm(6, -5), 1e-3)};
  const auto route = planner.plan(mm(-10, 0), mm(10, 0), kRadius, kClearance, bodies);
  ASSERT_TRUE(route);
  EXPECT_GT(route->size(), 2u);
  EXPECT_EQ(route->front(), mm(-10, 0));
  EXPECT_EQ(route->back(), mm(10, 0));
  expectClear(planner, *route, bodies);
  // Round the wall's end, not through it: longer than the straight 20 mm.
  double length = 0.0;
  for (std::size_t i = 1; i < route->size(); ++i) length += ((*route)[i] - (*route)[i - 1]).norm();
  EXPECT_GT(length, 30e-3);
}

TEST(RoutePlannerTest, AGoalBehindAClosedRingHasNoRoute) {
  RoutePlanner planner(30e-3, {});
  std::vector<Obstacle> ring;
  for (int k = 0; k < 8; ++k) {
    const double a0 = k * M_PI / 4.0, a1 = (k + 1) * M_PI / 4.0;
    ring.push_back(test::wall(mm(8 * std::cos(a0), 8 * std::sin(a0)), mm(8 * std::cos(a1), 8 * std::sin(a1)), 1.0));
  }
  EXPECT_FALSE(planner.plan(mm(-20, 0), mm(0, 0), kRadius, kClearance, ring));
  // A goal the disc cannot be at is no goal either.
  EXPECT_FALSE(planner.plan(mm(-20, 0), mm(8, 0), kRadius, kClearance, ring));
}

TEST(RoutePlannerTest, AStartTouchingABodyLeavesItWithoutGettingCloser) {
  RoutePlanner planner(30e-3, {});
  // The droplet has just pushed an object and touches it.
  const std::vector<Obstacle> bodies{discBody(mm(3.5, 0), 1e-3)};
  const Vec2 start = mm(0, 0);
  const double start_clearance = planner.clearanceAt(start, kRadius, bodies);
  ASSERT_LT(start_clearance, kClearance);
  const auto route = planner.plan(start, mm(15, 0), kRadius, kClearance, bodies);
  ASSERT_TRUE(route);
  expectClear(planner, *route, bodies, start_clearance);
}

TEST(RoutePlannerTest, ThroughADoorNarrowerThanTheClearanceTheRouteSqueezesWithoutTouching) {
  RoutePlanner planner(30e-3, {});
  // A wall across the dish with a door 5.6 mm wide: the 5 mm droplet passes 0.3 mm from each side.
  const std::vector<Obstacle> bodies{test::wall(mm(0, -29), mm(0, -3.3), 1.0), test::wall(mm(0, 3.3), mm(0, 29), 1.0)};
  const auto route = planner.plan(mm(-10, 0), mm(10, 0), kRadius, kClearance, bodies);
  ASSERT_TRUE(route);
  for (std::size_t i = 1; i < route->size(); ++i) {
    EXPECT_GT(planner.legClearance((*route)[i - 1], (*route)[i], kRadius, bodies), 0.0) << "leg " << i;
  }
  // With a door the droplet does not fit, none.
  const std::vector<Obstacle> shut{test::wall(mm(0, -29), mm(0, -2.9), 1.0), test::wall(mm(0, 2.9), mm(0, 29), 1.0)};
  EXPECT_FALSE(planner.plan(mm(-10, 0), mm(10, 0), kRadius, kClearance, shut));
}

TEST(RoutePlannerTest, RoutesStayInsideTheUsableDish) {
  RoutePlanner planner(30e-3, {});
  const std::vector<Obstacle> bodies{test::wall(mm(0, -29), mm(0, 29), 2.0)};
  const auto route = planner.plan(mm(-10, 0), mm(10, 0), kRadius, kClearance, bodies);
  // The wall reaches within a millimetre of the usable edge: no way round.
  EXPECT_FALSE(route);
  EXPECT_FALSE(planner.plan(mm(0, 0), mm(29.5, 0), kRadius, kClearance, {}));
}

TEST(RoutePlannerTest, ARouteStaysWhereTheCameraSeesTheDroplet) {
  // A wall across the middle whose lower end lies near the view's lower edge: the way round
  // that end leaves the view, so the route goes round the upper end.
  ViewRectangle view;
  view.half_width_m = 23e-3;
  view.half_height_m = 16e-3;
  RoutePlanner planner(30e-3, {}, view);
  const std::vector<Obstacle> bodies{test::wall(mm(0, -15), mm(0, 8), 1.0)};
  const auto route = planner.plan(mm(-10, -10), mm(10, -10), kRadius, kClearance, bodies);
  ASSERT_TRUE(route);
  expectClear(planner, *route, bodies);
  for (const Vec2& p : *route) EXPECT_GE(view.insideDistance(p), kClearance - 1e-9) << p.transpose();
  double highest = -1.0;
  for (const Vec2& p : *route) highest = std::max(highest, p.y());
  EXPECT_GT(highest, 8e-3);
  // Without the view the short way round the lower end is taken.
  RoutePlanner dish_only(30e-3, {});
  const auto below = dish_only.plan(mm(-10, -10), mm(10, -10), kRadius, kClearance, bodies);
  ASSERT_TRUE(below);
  double lowest = 1.0;
  for (const Vec2& p : *below) lowest = std::min(lowest, p.y());
  EXPECT_LT(lowest, -15e-3);
  // A goal outside the view has no route.
  EXPECT_FALSE(planner.plan(mm(-10, -10), mm(0, -17), kRadius, kClearance, {}));
}

}  // namespace
}  // namespace ferro::tasks
