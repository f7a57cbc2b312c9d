// Actuation: the force and G of the paper, and every derivative against finite differences.

#include <random>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "ferro/model/actuation.hpp"
#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/rig.hpp"

namespace ferro {
namespace {

class ActuationTest : public ::testing::Test {
 protected:
  Rig rig = loadRig("paper");
  MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  Actuation actuation{map, rig.droplet.forceCoefficient()};
  ActuationData data;

  Currents randomCurrents(std::mt19937& rng) {
    std::uniform_real_distribution<double> u(-2.5, 2.5);
    Currents c;
    for (int i = 0; i < kNumCoils; ++i) c(i) = u(rng);
    return c;
  }
};

TEST_F(ActuationTest, ForceCoefficientFromPaperNumbers) {
  EXPECT_NEAR(rig.droplet.forceCoefficient(), 7.07e-3, 0.01e-3);
}

TEST_F(ActuationTest, OneCoilPullsWithAbout9MicroNewtonAtCentre) {
  Currents c = Currents::Zero();
  c(0) = 2.5;
  actuation.evaluate(Vec2::Zero(), c, 0, data);
  EXPECT_NEAR(data.force.norm(), 7.07e-3 * 6.5e-3 * 0.2, 1e-7);
  EXPECT_GT(data.force.x(), 0.0);  // towards coil 1 at +x: the droplet seeks the stronger field
  // Reversing the current reverses B but not the force (quadratic in I).
  Vec2 f = data.force;
  actuation.evaluate(Vec2::Zero(), -c, 0, data);
  EXPECT_LT((data.force - f).norm(), 1e-18);
}

TEST_F(ActuationTest, ForceIsHalfTheGradientOfBSquared) {
  std::mt19937 rng(3);
  const Currents c = randomCurrents(rng);
  const Vec2 p(0.008, -0.011);
  const double h = 1e-7;
  actuation.evaluate(p, c, 0, data);
  Vec2 grad;
  for (int a = 0; a < 2; ++a) {
    ActuationData plus, minus;
    actuation.evaluate(p + h * Vec2::Unit(a), c, 0, plus);
    actuation.evaluate(p - h * Vec2::Unit(a), c, 0, minus);
    grad(a) = (plus.b.squaredNorm() - minus.b.squaredNorm()) / (2 * h);
  }
  EXPECT_LT((data.force - 0.5 * actuation.forceCoefficient() * grad).norm(), 1e-6 * data.force.norm());
}

TEST_F(ActuationTest, GMatrixReproducesFieldAndForceAtItsOwnField) {
  std::mt19937 rng(5);
  const Currents c = randomCurrents(rng);
  const Vec2 p(-0.01, 0.006);
  actuation.evaluate(p, c, 0, data);
  const GMatrix g = actuation.gMatrix(data.jet, data.b);
  const Eigen::Vector4d y = g * c;
  EXPECT_LT((y.head<2>() - data.force).norm(), 1e-12 * data.force.norm() + 1e-20);
  EXPECT_LT((y.tail<2>() - data.b).norm(), 1e-15);
}

TEST_F(ActuationTest, FirstDerivativesMatchFiniteDifferences) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 5; ++trial) {
    const Currents c = randomCurrents(rng);
    const Vec2 p(0.02 * (trial - 2) / 2.0, 0.015 * ((trial % 3) - 1));
    actuation.evaluate(p, c, 1, data);
    const double hi = 1e-6, hp = 1e-7;
    for (int i = 0; i < kNumCoils; ++i) {
      ActuationData plus, minus;
      actuation.evaluate(p, c + hi * Currents::Unit(i), 0, plus);
      actuation.evaluate(p, c - hi * Currents::Unit(i), 0, minus);
      const Vec2 fd = (plus.force - minus.force) / (2 * hi);
      EXPECT_LT((fd - data.df_di.col(i)).norm(), 1e-6 * data.df_di.norm());
      EXPECT_LT(((plus.b - minus.b) / (2 * hi) - data.jet.b.col(i)).norm(), 1e-9 * data.jet.b.norm());
    }
    for (int a = 0; a < 2; ++a) {
      ActuationData plus, minus;
      actuation.evaluate(p + hp * Vec2::Unit(a), c, 0, plus);
      actuation.evaluate(p - hp * Vec2::Unit(a), c, 0, minus);
      EXPECT_LT(((plus.force - minus.force) / (2 * hp) - data.df_dp.col(a)).norm(), 1e-5 * data.df_dp.norm());
      EXPECT_LT(((plus.b - minus.b) / (2 * hp) - data.jb.col(a)).norm(), 1e-6 * data.jb.norm());
    }
  }
}

TEST_F(ActuationTest, SecondDerivativesMatchFiniteDifferences) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 5; ++trial) {
    const Currents c = randomCurrents(rng);
    const Vec2 p(0.018 * ((trial % 3) - 1), 0.01 * (trial - 2) / 2.0);
    actuation.evaluate(p, c, 2, data);
    const double hi = 1e-5, hp = 1e-7;
    for (int i = 0; i < kNumCoils; ++i) {
      ActuationData plus, minus;
      actuation.evaluate(p, c + hi * Currents::Unit(i), 1, plus);
      actuation.evaluate(p, c - hi * Currents::Unit(i), 1, minus);
      const Mat2x5 fd_ii = (plus.df_di - minus.df_di) / (2 * hi);
      const Mat2 fd_pi = (plus.df_dp - minus.df_dp) / (2 * hi);
      for (int r = 0; r < 2; ++r) {
        const auto& h = data.d2f_di2[static_cast<size_t>(r)];
        EXPECT_LT((fd_ii.row(r).transpose() - h.col(i)).norm(), 1e-6 * h.norm());
        EXPECT_LT((fd_pi.row(r).transpose() - data.d2f_dp_di[static_cast<size_t>(r)].col(i)).norm(),
                  1e-6 * data.d2f_dp_di[static_cast<size_t>(r)].norm());
      }
    }
    for (int e = 0; e < 2; ++e) {
      ActuationData plus, minus;
      actuation.evaluate(p + hp * Vec2::Unit(e), c, 1, plus);
      actuation.evaluate(p - hp * Vec2::Unit(e), c, 1, minus);
      const Mat2 fd_pp = (plus.df_dp - minus.df_dp) / (2 * hp);
      const Mat2 fd_bpp = (plus.jb - minus.jb) / (2 * hp);
      const Mat2x5 fd_ip = (plus.df_di - minus.df_di) / (2 * hp);
      for (int r = 0; r < 2; ++r) {
        EXPECT_LT((fd_pp.row(r).transpose() - data.d2f_dp2[static_cast<size_t>(r)].col(e)).norm(),
                  1e-5 * data.d2f_dp2[static_cast<size_t>(r)].norm());
        EXPECT_LT((fd_bpp.row(r).transpose() - data.d2b_dp2[static_cast<size_t>(r)].col(e)).norm(),
                  1e-5 * data.d2b_dp2[static_cast<size_t>(r)].norm());
        // Mixed derivative from the other side: d/dp_e of dF/dI.
        EXPECT_LT((fd_ip.row(r) - data.d2f_dp_di[static_cast<size_t>(r)].row(e)).norm(),
                  1e-5 * data.d2f_dp_di[static_cast<size_t>(r)].norm());
      }
    }
    // F is exactly quadratic in I: F = ½ Iᵀ H I.
    for (int r = 0; r < 2; ++r) {
      EXPECT_NEAR(0.5 * c.dot(data.d2f_di2[static_cast<size_t>(r)] * c), data.force(r), 1e-12 * data.force.norm());
    }
  }
}

TEST_F(ActuationTest, RotatingTheRigBy72DegreesPermutesTheCoilsInTheForce) {
  std::mt19937 rng(13);
  const Currents c = randomCurrents(rng);
  Currents shifted;
  for (int i = 0; i < kNumCoils; ++i) shifted((i + 1) % kNumCoils) = c(i);
  const Eigen::Rotation2Dd rot(2.0 * M_PI / 5.0);
  const Vec2 p(0.009, -0.012);
  ActuationData rotated;
  actuation.evaluate(p, c, 0, data);
  actuation.evaluate(rot * p, shifted, 0, rotated);
  EXPECT_LT((rotated.force - rot.toRotationMatrix() * data.force).norm(), 1e-12 * data.force.norm());
  EXPECT_LT((rotated.b - rot.toRotationMatrix() * data.b).norm(), 1e-15);
}

}  // namespace
}  // namespace ferro

namespace ferro {
namespace {

// docs/rig.md chooses k_d from this number: the best ±2.5 A pattern at the centre.
TEST(ActuationPhysicsTest, BestFullCurrentPatternAtCentreGivesAbout28MicroNewton) {
  const Rig rig = loadRig("paper");
  const MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  const Actuation actuation(map, rig.droplet.forceCoefficient());
  ActuationData data;
  double best = 0.0;
  // Search the 3^5 patterns of {-2.5, 0, 2.5} A.
  for (int m = 0; m < 243; ++m) {
    Currents c;
    for (int i = 0, x = m; i < kNumCoils; ++i, x /= 3) c(i) = 2.5 * ((x % 3) - 1);
    actuation.evaluate(Vec2::Zero(), c, 0, data);
    best = std::max(best, data.force.x());
  }
  EXPECT_NEAR(best, 2.8e-5, 0.1e-5);
  EXPECT_NEAR(best / rig.droplet.drag_n_s_per_m, 0.028, 0.001);  // ≈ 28 mm/s terminal speed
}

}  // namespace
}  // namespace ferro
