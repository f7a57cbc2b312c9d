// The contacts of a scene with many objects: derivatives against finite differences, and the
// geometry that lets a stretched droplet into a gap narrower than its undeformed diameter.

#include "ferro/model/object_contacts.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace ferro {
namespace {

ContactSettings objectSettings() { return ContactSettings{0.02, 1e-5}; }

/// Central differences of f(q) with step h, column by column.
template <class F>
Mat2 numericJacobian(const F& f, const Vec2& q, double h) {
  Mat2 j;
  for (int c = 0; c < 2; ++c) {
    Vec2 dq = Vec2::Zero();
    dq(c) = h;
    j.col(c) = (f(q + dq) - f(q - dq)) / (2.0 * h);
  }
  return j;
}

TEST(ObjectContacts, DiscPairForceIsAlongTheCentresAndEqualAndOpposite) {
  const ContactSettings s = objectSettings();
  const Vec2 q(1.2e-3, 1.5e-3);
  const PairContactJet a = discPairContact(q, 1e-3, 1.5e-3, s);
  const PairContactJet b = discPairContact(-q, 1.5e-3, 1e-3, s);
  EXPECT_NEAR(a.gap_m, q.norm() - 2.5e-3, 1e-18);
  EXPECT_LT((a.force + b.force).norm(), 1e-20);
  EXPECT_NEAR(a.force.normalized().dot(q.normalized()), 1.0, 1e-12);
  EXPECT_NEAR(a.force.norm(), contactNormalForce(a.gap_m, s), 1e-20);
}

TEST(ObjectContacts, DiscPairJacobianMatchesFiniteDifferences) {
  const ContactSettings s = objectSettings();
  // Apart, touching and overlapping, in several directions.
  for (double distance : {2.6e-3, 2.5e-3, 2.48e-3, 2.4e-3}) {
    for (double angle : {0.3, 1.9, -2.4}) {
      const Vec2 q = distance * Vec2(std::cos(angle), std::sin(angle));
      const PairContactJet jet = discPairContact(q, 1e-3, 1.5e-3, s);
      const Mat2 numeric =
          numericJacobian([&](const Vec2& x) { return Vec2(discPairContact(x, 1e-3, 1.5e-3, s).force); }, q, 1e-9);
      const double scale = std::max(jet.jacobian.norm(), 1e-12);
      EXPECT_LT((jet.jacobian - numeric).norm() / scale, 1e-5) << distance << " " << angle;
    }
  }
}

TEST(ObjectContacts, ObjectObstacleJacobianMatchesFiniteDifferences) {
  const ContactSettings s{0.2, 1e-5};
  Obstacle wall;
  wall.kind = Obstacle::Kind::kWall;
  wall.from = Vec2(0.0, -3e-3);
  wall.to = Vec2(1e-3, 5e-3);
  wall.radius_m = 0.5e-3;
  Obstacle post;
  post.from = post.to = Vec2(2e-3, 1e-3);
  post.radius_m = 1.5e-3;
  // Beside the wall's middle, past its ends (the rounded caps), and around the post.
  const Vec2 side = Vec2(8.0, -1.0).normalized();
  const Vec2 middle = Vec2(0.5e-3, 1e-3) + 1.49e-3 * side;
  for (const Vec2& c : {middle, Vec2(-0.2e-3, -4.45e-3), Vec2(1.3e-3, 6.45e-3)}) {
    const PairContactJet jet = objectObstacleContact(c, 1e-3, wall, s);
    const Mat2 numeric =
        numericJacobian([&](const Vec2& x) { return Vec2(objectObstacleContact(x, 1e-3, wall, s).force); }, c, 1e-9);
    EXPECT_GT(jet.force.norm(), 0.0);
    EXPECT_LT((jet.jacobian - numeric).norm() / std::max(jet.jacobian.norm(), 1e-12), 1e-5) << c.transpose();
  }
  const Vec2 c = post.from + 2.49e-3 * Vec2(0.6, 0.8);
  const PairContactJet jet = objectObstacleContact(c, 1e-3, post, s);
  const Mat2 numeric =
      numericJacobian([&](const Vec2& x) { return Vec2(objectObstacleContact(x, 1e-3, post, s).force); }, c, 1e-9);
  EXPECT_LT((jet.jacobian - numeric).norm() / jet.jacobian.norm(), 1e-5);
}

TEST(ObjectContacts, WallPushesAnObjectStraightOutOfItsSide) {
  Obstacle wall;
  wall.kind = Obstacle::Kind::kWall;
  wall.from = Vec2(5e-3, -3e-3);
  wall.to = Vec2(5e-3, 8e-3);
  wall.radius_m = 0.5e-3;
  const PairContactJet jet = objectObstacleContact(Vec2(3.55e-3, 2e-3), 1e-3, wall, ContactSettings{0.2, 1e-5});
  EXPECT_NEAR(jet.gap_m, -0.05e-3, 1e-15);
  EXPECT_LT(jet.force.x(), 0.0);
  EXPECT_NEAR(jet.force.y(), 0.0, 1e-20);
  EXPECT_NEAR(-jet.force.x(), 0.2 * 0.05e-3, 0.2 * 1e-5);
}

TEST(ObjectContacts, DropletToPostGapIsExactForARoundDroplet) {
  Obstacle post;
  post.from = post.to = Vec2(4e-3, 3e-3);
  post.radius_m = 1e-3;
  const Footprint round = Footprint::fromSigma(Vec2::Zero(), Vec2::UnitX(), 1.0, 2.5e-3);
  const ContactResult r = dropletObstacleContact(round, post, ContactSettings{0.2, 5e-5});
  EXPECT_NEAR(r.gap_m, 5e-3 - 2.5e-3 - 1e-3, 1e-15);
  EXPECT_NEAR(r.normal.dot(Vec2(0.8, 0.6)), 1.0, 1e-12);
}

TEST(ObjectContacts, DropletWallContactFindsTheNearestPartOfTheWall) {
  // A wall along y at x = 3 mm; the droplet, stretched along y, reaches it only across its
  // short axis, wherever along the wall it sits.
  Obstacle wall;
  wall.kind = Obstacle::Kind::kWall;
  wall.from = Vec2(3e-3, -10e-3);
  wall.to = Vec2(3e-3, 10e-3);
  wall.radius_m = 0.5e-3;
  const Footprint along_wall = Footprint::fromSigma(Vec2(0.0, 1e-3), Vec2::UnitY(), 2.0, 2.5e-3);
  const ContactResult r = dropletObstacleContact(along_wall, wall, ContactSettings{0.2, 5e-5});
  EXPECT_NEAR(r.gap_m, 3e-3 - along_wall.b - 0.5e-3, 1e-12);
  EXPECT_NEAR(r.normal.x(), 1.0, 1e-12);
}

TEST(ObjectContacts, AStretchedDropletFitsAGapNarrowerThanItsUndeformedDiameter) {
  // Two posts leave a slot 3.6 mm wide along x: narrower than the 5 mm undeformed droplet, wider
  // than the droplet stretched to sigma 3 along the slot (2 b = 5 / sqrt(3) = 2.9 mm).
  Obstacle upper, lower;
  upper.from = upper.to = Vec2(0.0, 1.8e-3 + 2e-3);
  lower.from = lower.to = Vec2(0.0, -1.8e-3 - 2e-3);
  upper.radius_m = lower.radius_m = 2e-3;
  const ContactSettings s{0.2, 5e-5};
  const Footprint round = Footprint::fromSigma(Vec2::Zero(), Vec2::UnitX(), 1.0, 2.5e-3);
  const Footprint stretched = Footprint::fromSigma(Vec2::Zero(), Vec2::UnitX(), 3.0, 2.5e-3);
  const Footprint across = Footprint::fromSigma(Vec2::Zero(), Vec2::UnitY(), 3.0, 2.5e-3);
  for (const Obstacle* post : {&upper, &lower}) {
    EXPECT_NEAR(dropletObstacleContact(round, *post, s).gap_m, -0.7e-3, 1e-12);
    EXPECT_GT(dropletObstacleContact(stretched, *post, s).gap_m, 0.3e-3);
    EXPECT_LT(dropletObstacleContact(stretched, *post, s).force_on_ball.norm(), 1e-8);
    EXPECT_LT(dropletObstacleContact(across, *post, s).gap_m, -2e-3);
  }
}

}  // namespace
}  // namespace ferro
