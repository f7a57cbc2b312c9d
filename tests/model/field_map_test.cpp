// The analytic monopole map against the paper's numbers (IV.A) and its own finite differences.

#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/rig.hpp"

namespace ferro {
namespace {

class MonopoleMapTest : public ::testing::Test {
 protected:
  Rig rig = loadRig("paper");
  MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  FieldJet jet;
};

TEST_F(MonopoleMapTest, OneCoilAtFullCurrentGivesPaperFieldAndGradientAtCentre) {
  map.evaluate(Vec2::Zero(), 1, jet);
  for (int i = 0; i < kNumCoils; ++i) {
    const Vec2 b = jet.b.col(i) * 2.5;
    EXPECT_NEAR(b.norm(), 6.5e-3, 1e-9);
    Mat2 grad;
    grad << jet.d1[0].col(i) * 2.5, jet.d1[1].col(i) * 2.5;
    // Largest gradient eigenvalue: along the coil axis, 2|B|/r = 0.2 T/m.
    Eigen::SelfAdjointEigenSolver<Mat2> eig(grad);
    EXPECT_NEAR(eig.eigenvalues().cwiseAbs().maxCoeff(), 0.2, 1e-9);
  }
}

TEST_F(MonopoleMapTest, FieldNearTheCoreReaches150mT) {
  // The core tip sits where one coil at 2.5 A gives 150 mT: 13.5 mm from the source, i.e.
  // 51.5 mm from the centre, just outside the 70 mm dish.
  const Vec2 tip = Vec2::UnitX() * (0.065 - 0.0135);
  map.evaluate(tip, 0, jet);
  EXPECT_NEAR((jet.b.col(0) * 2.5).norm(), 0.150, 0.002);
  EXPECT_GT(tip.norm(), rig.dish_diameter_m / 2.0);
}

TEST_F(MonopoleMapTest, FieldPointsAwayFromTheSourceForPositiveCurrent) {
  map.evaluate(Vec2::Zero(), 0, jet);
  for (int i = 0; i < kNumCoils; ++i) {
    EXPECT_LT(jet.b.col(i).dot(map.sources()[static_cast<size_t>(i)]), 0.0);
  }
}

TEST_F(MonopoleMapTest, DerivativesMatchFiniteDifferences) {
  const double h = 1e-6;
  const Vec2 points[] = {Vec2(0.0, 0.0), Vec2(0.012, -0.007), Vec2(-0.02, 0.015), Vec2(0.025, 0.02)};
  for (const Vec2& p : points) {
    map.evaluate(p, 3, jet);
    for (int c = 0; c < 2; ++c) {
      FieldJet plus, minus;
      map.evaluate(p + h * Vec2::Unit(c), 3, plus);
      map.evaluate(p - h * Vec2::Unit(c), 3, minus);
      const FieldMatrix fd1 = (plus.b - minus.b) / (2 * h);
      EXPECT_LT((fd1 - jet.d1[static_cast<size_t>(c)]).norm(), 1e-6 * jet.d1[static_cast<size_t>(c)].norm());
      for (int a = 0; a < 2; ++a) {
        const FieldMatrix fd2 = (plus.d1[static_cast<size_t>(a)] - minus.d1[static_cast<size_t>(a)]) / (2 * h);
        EXPECT_LT((fd2 - jet.second(a, c)).norm(), 1e-6 * jet.second(a, c).norm() + 1e-9);
        for (int e = 0; e < 2; ++e) {
          const FieldMatrix fd3 = (plus.second(a, e) - minus.second(a, e)) / (2 * h);
          EXPECT_LT((fd3 - jet.third(a, e, c)).norm(), 1e-5 * jet.third(a, e, c).norm() + 1e-6);
        }
      }
    }
  }
}

TEST_F(MonopoleMapTest, FieldIsCurlFreeInThePlane) {
  map.evaluate(Vec2(0.01, -0.013), 1, jet);
  EXPECT_LT((jet.d1[1].row(0) - jet.d1[0].row(1)).norm(), 1e-12);
}

TEST_F(MonopoleMapTest, RotatingTheRigBy72DegreesPermutesTheCoils) {
  const Eigen::Rotation2Dd rot(2.0 * M_PI / 5.0);
  const Vec2 p(0.011, 0.004);
  FieldJet rotated;
  map.evaluate(p, 1, jet);
  map.evaluate(rot * p, 1, rotated);
  for (int i = 0; i < kNumCoils; ++i) {
    const int j = (i + 1) % kNumCoils;
    // Coil j at the rotated point sees the rotated field of coil i at p.
    EXPECT_LT((rotated.b.col(j) - rot.toRotationMatrix() * jet.b.col(i)).norm(), 1e-15);
  }
}

TEST_F(MonopoleMapTest, ValidRegionIsTheDish) {
  EXPECT_TRUE(map.contains(Vec2(0.03, 0.0)));
  EXPECT_FALSE(map.contains(Vec2(0.036, 0.0)));
}

}  // namespace
}  // namespace ferro
