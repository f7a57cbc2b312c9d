// The clearance gaps the transport NMPC plans with (issue 15, part B): the footprint the field
// makes against another object or an obstacle (FieldContact::capsuleGap), and the pushed
// object against the same (discCapsuleGap). Their values are the plant's contacts' gaps, and
// their first and second derivatives match finite differences.

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "ferro/model/contact.hpp"
#include "ferro/model/object_contacts.hpp"

namespace ferro {
namespace {

constexpr double kR0 = 2.5e-3;

DeformationSettings paperDeformation() {
  DeformationSettings s;
  s.sigma_per_t = 300.0;
  s.sigma_max = 4.0;
  return s;
}

const ContactSettings kContact{0.02, 5e-5};

FieldContact footprint() { return FieldContact(paperDeformation(), kR0, 1e-3, kContact); }

Vec2 field(double mt, double angle) { return 1e-3 * mt * Vec2(std::cos(angle), std::sin(angle)); }

Obstacle post(const Vec2& at, double radius) { return Obstacle{Obstacle::Kind::kPost, at, at, radius}; }
Obstacle wall(const Vec2& from, const Vec2& to, double radius) {
  return Obstacle{Obstacle::Kind::kWall, from, to, radius};
}

struct Case {
  Vec2 droplet;
  Vec2 field;
  Obstacle capsule;
};

/// Near the margin and in contact: a disc (an object, or a post), a wall beside the droplet,
/// slanted and along the long axis, and one whose nearest point is its end; fields of several
/// strengths and directions.
std::vector<Case> cases() {
  const Vec2 p(1e-3, -2e-3);
  return {
      {p, field(2.0, 0.3), post(p + Vec2(4.6e-3, 1.0e-3), 1e-3)},
      {p, field(3.2, 1.4), post(p + Vec2(-1.0e-3, 3.9e-3), 1.5e-3)},
      {p, field(1.2, -0.9), post(p + Vec2(2.0e-3, -3.6e-3), 0.75e-3)},
      {p, field(2.6, 0.2), wall(p + Vec2(-6e-3, 3.4e-3), p + Vec2(5e-3, 4.0e-3), 0.5e-3)},
      {p, field(2.6, 1.3), wall(p + Vec2(3.0e-3, -6e-3), p + Vec2(4.4e-3, 6e-3), 0.5e-3)},
      {p, field(3.5, 0.8), wall(p + Vec2(-6e-3, -5e-3), p + Vec2(6e-3, 4e-3), 0.5e-3)},
      // The end is nearest: the segment starts beyond the droplet.
      {p, field(2.2, 0.0), wall(p + Vec2(5.2e-3, 0.4e-3), p + Vec2(11e-3, 3e-3), 0.5e-3)},
  };
}

FootprintGapJet gapAt(const FieldContact& f, const Case& k, const Eigen::Vector4d& w, int order) {
  FootprintGapJet jet;
  f.capsuleGap(Vec2(w(0), w(1)), Vec2(w(2), w(3)), k.capsule.from, k.capsule.to, k.capsule.radius_m, order, jet);
  return jet;
}

Eigen::Vector4d inputs(const Case& k) {
  return Eigen::Vector4d(k.droplet.x(), k.droplet.y(), k.field.x(), k.field.y());
}

constexpr double kStep = 1e-8;

TEST(FootprintGap, IsThePlantsDropletObstacleGap) {
  const FieldContact f = footprint();
  for (const Case& k : cases()) {
    FootprintGapJet jet, second;
    f.capsuleGap(k.droplet, k.field, k.capsule.from, k.capsule.to, k.capsule.radius_m, 0, jet);
    f.capsuleGap(k.droplet, k.field, k.capsule.from, k.capsule.to, k.capsule.radius_m, 2, second);
    const Footprint seen = Footprint::fromSigma(k.droplet, k.field, f.deformation().sigma(k.field.norm()), kR0);
    const ContactResult plant = dropletObstacleContact(seen, k.capsule, kContact);
    EXPECT_NEAR(jet.gap_m, plant.gap_m, 1e-12);
    EXPECT_NEAR(second.gap_m, jet.gap_m, 1e-15);
    EXPECT_LT(std::abs(jet.gap_m), 2.5e-3) << "a case within the clearance cost's reach";
  }
}

TEST(FootprintGap, OfADiscIsTheContactsGapLessItsRadius) {
  const FieldContact f = footprint();
  const Vec2 p(-2e-3, 1e-3), c(1.5e-3, 2.5e-3);
  FootprintGapJet disc;
  f.capsuleGap(p, field(2.4, 0.5), c, c, 0.8e-3, 2, disc);
  FieldContactJet ball;
  f.evaluate(c - p, field(2.4, 0.5), 0.8e-3, 2, ball);
  EXPECT_NEAR(disc.gap_m, ball.gap_m, 1e-15);
  // q = c - p: d / dp = -d / dq.
  EXPECT_NEAR((disc.gradient.head<2>() + ball.gap_gradient.head<2>()).norm(), 0.0, 1e-12);
  EXPECT_NEAR((disc.gradient.tail<2>() - ball.gap_gradient.tail<2>()).norm(), 0.0, 1e-9);
}

TEST(FootprintGap, GradientMatchesFiniteDifferences) {
  const FieldContact f = footprint();
  for (const Case& k : cases()) {
    const Eigen::Vector4d w = inputs(k);
    const FootprintGapJet jet = gapAt(f, k, w, 1);
    for (int i = 0; i < kFieldContactInputs; ++i) {
      Eigen::Vector4d plus = w, minus = w;
      plus(i) += kStep;
      minus(i) -= kStep;
      const double fd = (gapAt(f, k, plus, 0).gap_m - gapAt(f, k, minus, 0).gap_m) / (2.0 * kStep);
      EXPECT_NEAR(jet.gradient(i), fd, 1e-6 * jet.gradient.cwiseAbs().maxCoeff()) << "input " << i;
    }
  }
}

TEST(FootprintGap, HessianMatchesFiniteDifferencesOfTheGradient) {
  const FieldContact f = footprint();
  for (const Case& k : cases()) {
    const Eigen::Vector4d w = inputs(k);
    const FootprintGapJet jet = gapAt(f, k, w, 2);
    const double scale = jet.hessian.cwiseAbs().maxCoeff();
    ASSERT_GT(scale, 0.0);
    for (int i = 0; i < kFieldContactInputs; ++i) {
      Eigen::Vector4d plus = w, minus = w;
      plus(i) += kStep;
      minus(i) -= kStep;
      const FieldContactGradient fd = (gapAt(f, k, plus, 1).gradient - gapAt(f, k, minus, 1).gradient) / (2.0 * kStep);
      for (int j = 0; j < kFieldContactInputs; ++j) {
        EXPECT_NEAR(jet.hessian(j, i), fd(j), 1e-5 * scale) << "inputs " << j << ", " << i;
      }
    }
    EXPECT_NEAR((jet.hessian - jet.hessian.transpose()).cwiseAbs().maxCoeff(), 0.0, 1e-9 * scale);
  }
}

TEST(FootprintGap, AWallBesideTheDropletFollowsItAlongTheWall) {
  // The wall's nearest point slides with the droplet: moving along the wall changes nothing,
  // which a nearest point held fixed would not give.
  const FieldContact f = footprint();
  const Obstacle w = wall(Vec2(-10e-3, 4.5e-3), Vec2(10e-3, 4.5e-3), 0.5e-3);
  FootprintGapJet jet;
  f.capsuleGap(Vec2::Zero(), field(2.0, 0.0), w.from, w.to, w.radius_m, 1, jet);
  EXPECT_NEAR(jet.gradient(0), 0.0, 1e-12);
  EXPECT_LT(jet.gradient(1), -0.5);
}

DiscGapJet discGap(const Vec2& center, const Obstacle& o) {
  return discCapsuleGap(center, 1e-3, o.from, o.to, o.radius_m);
}

TEST(DiscCapsuleGap, IsTheObjectObstacleGapWithItsDerivatives) {
  const std::vector<std::pair<Vec2, Obstacle>> cases{
      {Vec2(1e-3, 2e-3), post(Vec2(3.1e-3, 3.0e-3), 1e-3)},
      {Vec2(0.5e-3, 2e-3), wall(Vec2(-5e-3, 0.0), Vec2(5e-3, 0.5e-3), 0.5e-3)},
      {Vec2(6.5e-3, 1.2e-3), wall(Vec2(-5e-3, 0.0), Vec2(5e-3, 0.5e-3), 0.5e-3)},
  };
  const double h = 1e-8;
  for (const auto& [center, o] : cases) {
    const DiscGapJet jet = discGap(center, o);
    EXPECT_NEAR(jet.gap_m, objectObstacleContact(center, 1e-3, o, kContact).gap_m, 1e-16);
    for (int i = 0; i < 2; ++i) {
      Vec2 step = Vec2::Zero();
      step(i) = h;
      const DiscGapJet plus = discGap(center + step, o), minus = discGap(center - step, o);
      EXPECT_NEAR(jet.gradient(i), (plus.gap_m - minus.gap_m) / (2.0 * h), 1e-7) << i;
      const Vec2 fd = (plus.gradient - minus.gradient) / (2.0 * h);
      for (int j = 0; j < 2; ++j) EXPECT_NEAR(jet.hessian(j, i), fd(j), 1e-4 * (1.0 + std::abs(fd(j)))) << j << i;
    }
  }
  // Beside a wall the distance is linear across it; off its end and for a post it curves.
  EXPECT_EQ(discGap(cases[1].first, cases[1].second).hessian, Mat2::Zero());
  EXPECT_GT(discGap(cases[2].first, cases[2].second).hessian.norm(), 100.0);
}

}  // namespace
}  // namespace ferro
