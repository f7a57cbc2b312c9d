// The calibration fit: the spline basis, the valid region, and fitting the analytic paper map
// from noisy samples — values, gradients and the derivatives the NMPC uses.

#include <cmath>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

#include "ferro/model/bspline_basis.hpp"
#include "ferro/model/calibrated_field_map.hpp"
#include "ferro/model/convex_polygon.hpp"
#include "ferro/model/field_fit.hpp"
#include "ferro/model/field_residuals.hpp"
#include "ferro/model/input_error.hpp"
#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/rig.hpp"
#include "support/allocation_counter.hpp"
#include "ferro/model/random_draws.hpp"

namespace ferro {
namespace {

constexpr double kMm = 1e-3;
constexpr double kMt = 1e-3;
constexpr double kCurrent = 2.5;
constexpr double kNoiseT = 0.05 * kMt;

TEST(CalibrationSplineTest, BasisIsAPartitionOfUnityWithMatchingDerivatives) {
  SplineBasisValues v, plus, minus;
  const double h = 1e-5;
  for (double t : {0.0, 0.13, 0.5, 0.77, 1.0}) {
    splineBasis(t, 3, v);
    double sum = 0.0;
    for (double x : v[0]) sum += x;
    EXPECT_NEAR(sum, 1.0, 1e-14);
    for (int d = 1; d <= 3; ++d) {
      double dsum = 0.0;
      for (double x : v[static_cast<size_t>(d)]) dsum += x;
      EXPECT_NEAR(dsum, 0.0, 1e-12) << "order " << d;
    }
    // Symmetry of the uniform basis: N_r(t) = N_{p-r}(1 - t).
    SplineBasisValues mirrored;
    splineBasis(1.0 - t, 0, mirrored);
    for (int r = 0; r < kSplineSupport; ++r) EXPECT_NEAR(v[0][r], mirrored[0][kSplineDegree - r], 1e-14);
    splineBasis(t + h, 3, plus);
    splineBasis(t - h, 3, minus);
    for (int d = 1; d <= 3; ++d) {
      for (int r = 0; r < kSplineSupport; ++r) {
        const double fd = (plus[d - 1][r] - minus[d - 1][r]) / (2 * h);
        EXPECT_NEAR(v[d][r], fd, 1e-6) << "t " << t << " order " << d << " r " << r;
      }
    }
  }
}

TEST(CalibrationRegionTest, HullIntersectionAndContainment) {
  std::vector<Vec2> grid;
  for (int i = 0; i <= 4; ++i) {
    for (int j = 0; j <= 4; ++j) grid.emplace_back(i, j);
  }
  const ConvexPolygon square = ConvexPolygon::hull(grid);
  EXPECT_EQ(square.vertices().size(), 4u);  // collinear edge points dropped
  EXPECT_DOUBLE_EQ(square.area(), 16.0);
  EXPECT_TRUE(square.contains(Vec2(0.0, 2.0)));  // on the boundary
  EXPECT_TRUE(square.contains(Vec2(2.0, 2.0)));
  EXPECT_FALSE(square.contains(Vec2(4.001, 2.0)));
  const ConvexPolygon shifted = ConvexPolygon::hull({Vec2(2, -1), Vec2(6, -1), Vec2(6, 3), Vec2(2, 3)});
  const ConvexPolygon common = square.intersection(shifted);
  EXPECT_NEAR(common.area(), 2.0 * 3.0, 1e-12);
  EXPECT_THROW(ConvexPolygon::hull({Vec2(0, 0), Vec2(1, 1), Vec2(2, 2)}), std::invalid_argument);
  EXPECT_THROW(ConvexPolygon({Vec2(0, 0), Vec2(0, 1), Vec2(1, 0)}), std::invalid_argument);  // clockwise
  EXPECT_THROW(square.intersection(ConvexPolygon::hull({Vec2(9, 9), Vec2(10, 9), Vec2(9, 10)})), std::invalid_argument);
  EXPECT_EQ(square.nearestPoint(Vec2(1.5, 2.5)), Vec2(1.5, 2.5));                    // inside: itself
  EXPECT_LT((square.nearestPoint(Vec2(6.0, 2.5)) - Vec2(4.0, 2.5)).norm(), 1e-15);   // onto an edge
  EXPECT_LT((square.nearestPoint(Vec2(5.0, -3.0)) - Vec2(4.0, 0.0)).norm(), 1e-15);  // onto a corner
}

/// Readings of the analytic paper map on the paper's 5 mm grid within 45 mm of the centre.
std::vector<FieldSample> paperGrid(const FieldMap& truth, double noise_t, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  std::vector<FieldSample> samples;
  FieldJet jet;
  for (int i = -10; i <= 10; ++i) {
    for (int j = -10; j <= 10; ++j) {
      const Vec2 p = Vec2(i, j) * 5.0 * kMm;
      if (p.norm() > 45.0 * kMm) continue;
      truth.evaluate(p, 0, jet);
      for (int c = 0; c < kNumCoils; ++c) {
        FieldSample s;
        s.position = p;
        s.coil = c;
        s.current_a = kCurrent;
        s.field_t = jet.b.col(c) * kCurrent + noise_t * drawVec2([&] { return unit(rng); });
        samples.push_back(s);
      }
    }
  }
  return samples;
}

class CalibrationFitTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    truth_ = new MonopoleFieldMap(MonopoleFieldMap::fromRig(loadRig("paper")));
    fitted_ = new CalibratedFieldMap(fitFieldMap(paperGrid(*truth_, kNoiseT, 7)));
  }
  static void TearDownTestSuite() {
    delete fitted_;
    delete truth_;
  }
  /// Random points in the dish (radius 35 mm), where the droplet goes.
  static std::vector<Vec2> dishPoints(int n) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(-35.0 * kMm, 35.0 * kMm);
    std::vector<Vec2> points;
    while (static_cast<int>(points.size()) < n) {
      const Vec2 p = drawVec2([&] { return u(rng); });
      if (p.norm() <= 35.0 * kMm) points.push_back(p);
    }
    return points;
  }
  static MonopoleFieldMap* truth_;
  static CalibratedFieldMap* fitted_;
};
MonopoleFieldMap* CalibrationFitTest::truth_ = nullptr;
CalibratedFieldMap* CalibrationFitTest::fitted_ = nullptr;

TEST_F(CalibrationFitTest, RecoversTheFieldAndItsGradientInTheDishWithinTheNoise) {
  FieldJet fit, tru;
  double b_sq = 0.0, g_sq = 0.0, g_ref_sq = 0.0;
  const std::vector<Vec2> points = dishPoints(400);
  for (const Vec2& p : points) {
    fitted_->evaluate(p, 1, fit);
    truth_->evaluate(p, 1, tru);
    b_sq += ((fit.b - tru.b) * kCurrent).colwise().squaredNorm().sum();
    for (int d = 0; d < 2; ++d) {
      g_sq += ((fit.d1[d] - tru.d1[d]) * kCurrent).squaredNorm();
      g_ref_sq += (tru.d1[d] * kCurrent).squaredNorm();
    }
  }
  const double n = static_cast<double>(points.size() * kNumCoils);
  // Per coil and point: below the noise of one reading (|noise| rms = √2 · 0.05 mT) — the fit averages.
  EXPECT_LT(std::sqrt(b_sq / n), kNoiseT);
  // The gradient, which no sample measures, per component better than the noise allows a finite
  // difference of two readings one grid step apart (√2 σ / 5 mm = 0.014 T/m), and within 2 %.
  EXPECT_LT(std::sqrt(g_sq / (4.0 * n)), std::sqrt(2.0) * kNoiseT / (5.0 * kMm));
  EXPECT_LT(std::sqrt(g_sq / g_ref_sq), 0.02);
}

TEST_F(CalibrationFitTest, TrainingResidualsAreTheNoise) {
  const std::vector<FieldSample> samples = paperGrid(*truth_, kNoiseT, 7);
  const FieldResiduals r = fieldResiduals(*fitted_, samples);
  EXPECT_EQ(r.samples, static_cast<int>(samples.size()));
  EXPECT_EQ(r.outside, 0);
  // |noise| of one reading has rms √2 σ; the fit absorbs a little of it.
  EXPECT_GT(r.b_rms_t, 0.8 * std::sqrt(2.0) * kNoiseT);
  EXPECT_LT(r.b_rms_t, 1.1 * std::sqrt(2.0) * kNoiseT);
}

TEST_F(CalibrationFitTest, DerivativesMatchFiniteDifferences) {
  const double h = 1e-6;
  // Includes points on knot lines, where the quintic's third derivative must still be continuous.
  const Vec2 knot = fitted_->grid().origin + 3.0 * fitted_->grid().spacing_m * Vec2::Ones();
  for (const Vec2& p : {Vec2(0.0, 0.0), Vec2(0.012, -0.007), Vec2(-0.021, 0.015), knot}) {
    FieldJet jet;
    fitted_->evaluate(p, 3, jet);
    for (int c = 0; c < 2; ++c) {
      FieldJet plus, minus;
      fitted_->evaluate(p + h * Vec2::Unit(c), 3, plus);
      fitted_->evaluate(p - h * Vec2::Unit(c), 3, minus);
      const FieldMatrix fd1 = (plus.b - minus.b) / (2 * h);
      EXPECT_LT((fd1 - jet.d1[c]).norm(), 1e-6 * jet.d1[c].norm());
      for (int a = 0; a < 2; ++a) {
        const FieldMatrix fd2 = (plus.d1[a] - minus.d1[a]) / (2 * h);
        EXPECT_LT((fd2 - jet.second(a, c)).norm(), 1e-6 * jet.second(a, c).norm());
        for (int e = 0; e < 2; ++e) {
          const FieldMatrix fd3 = (plus.second(a, e) - minus.second(a, e)) / (2 * h);
          EXPECT_LT((fd3 - jet.third(a, e, c)).norm(), 1e-5 * jet.third(a, e, c).norm());
        }
      }
    }
  }
}

TEST_F(CalibrationFitTest, TheFittedFieldIsNearlyCurlFree) {
  FieldJet jet;
  for (const Vec2& p : dishPoints(50)) {
    fitted_->evaluate(p, 1, jet);
    const double curl = (jet.d1[0].row(1) - jet.d1[1].row(0)).norm();
    EXPECT_LT(curl, 0.01 * (jet.d1[0].norm() + jet.d1[1].norm())) << p.transpose();
  }
}

TEST_F(CalibrationFitTest, ValidOnTheMeasuredDiscOnlyAndTheNearestValidJetBeyond) {
  EXPECT_TRUE(fitted_->contains(Vec2(0.0, 0.0)));
  EXPECT_TRUE(fitted_->contains(Vec2(0.035, 0.0)));  // the dish rim
  EXPECT_TRUE(fitted_->contains(Vec2(0.045, 0.0)));  // a measured point on the hull
  EXPECT_FALSE(fitted_->contains(Vec2(0.046, 0.0)));
  EXPECT_FALSE(fitted_->contains(Vec2(0.040, 0.040)));  // a corner of the spline rectangle
  // Beyond the region evaluate() gives the jet of the region's nearest point — also in the
  // rectangle's corners, 64 mm out next to the cores, where no sample constrains the spline.
  const Vec2 corner = fitted_->grid().upperCorner();
  const Vec2 edge = fitted_->region().nearestPoint(corner);
  ASSERT_TRUE(fitted_->contains(edge));
  FieldJet at_corner, at_edge, far, tru;
  fitted_->evaluate(corner, 3, at_corner);
  fitted_->evaluate(edge, 3, at_edge);
  EXPECT_EQ(at_corner.b, at_edge.b);
  EXPECT_EQ(at_corner.d1[1], at_edge.d1[1]);
  EXPECT_EQ(at_corner.d3[2], at_edge.d3[2]);
  truth_->evaluate(edge, 0, tru);
  EXPECT_LT((at_corner.b - tru.b).norm(), 0.1 * tru.b.norm());
  const Vec2 away(1.0, 2.0);
  fitted_->evaluate(away, 3, far);
  fitted_->evaluate(fitted_->region().nearestPoint(away), 3, at_edge);
  EXPECT_TRUE(far.b.allFinite() && far.d3[2].allFinite());
  EXPECT_EQ(far.b, at_edge.b);
  EXPECT_EQ(far.d2[1], at_edge.d2[1]);
}

TEST_F(CalibrationFitTest, EvaluationDoesNotAllocate) {
  FieldJet jet;
  fitted_->evaluate(Vec2(0.001, 0.002), 3, jet);
  test_support::startCountingAllocations();
  for (int i = 0; i < 100; ++i) {
    fitted_->evaluate(Vec2(0.0001 * i, -0.0002 * i), i % 4, jet);
    static_cast<void>(fitted_->contains(Vec2(0.0001 * i, 0.0)));
  }
  EXPECT_EQ(test_support::stopCountingAllocations(), 0);
}

TEST(CalibrationFitInputTest, BadSamplesAreRejectedWithAReason) {
  const MonopoleFieldMap truth = MonopoleFieldMap::fromRig(loadRig("paper"));
  const std::vector<FieldSample> good = paperGrid(truth, 0.0, 1);
  auto message = [](const std::vector<FieldSample>& samples, const FieldFitSettings& settings = {}) {
    try {
      fitFieldMap(samples, settings);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  std::vector<FieldSample> no_coil_3;
  for (const FieldSample& s : good) {
    if (s.coil != 2) no_coil_3.push_back(s);
  }
  EXPECT_NE(message(no_coil_3).find("coil 3 has 0 samples"), std::string::npos) << message(no_coil_3);
  std::vector<FieldSample> line;
  for (const FieldSample& s : good) {
    if (s.position.y() == 0.0) line.push_back(s);
  }
  EXPECT_NE(message(line, FieldFitSettings{0.01, 1e-4, 1.0, 5}).find("no area"), std::string::npos) << message(line);
  std::vector<FieldSample> zero = good;
  zero[4].current_a = 0.0;
  EXPECT_NE(message(zero).find("sample 4: current must be non-zero"), std::string::npos) << message(zero);
  std::vector<FieldSample> nan = good;
  nan[9].field_t.x() = std::nan("");
  EXPECT_NE(message(nan).find("sample 9"), std::string::npos) << message(nan);
  std::vector<FieldSample> unknown = good;
  unknown[0].coil = 5;
  EXPECT_NE(message(unknown).find("coil must be 0..4"), std::string::npos) << message(unknown);
  EXPECT_NE(message(good, FieldFitSettings{0.01, 0.0, 1.0, 16}).find("smoothness"), std::string::npos);
  // Measurements that cannot be fitted are bad input; a sample the reader would have refused,
  // or bad settings, a caller's mistake.
  EXPECT_THROW(fitFieldMap(no_coil_3), InputError);
  EXPECT_THROW(fitFieldMap(line, FieldFitSettings{0.01, 1e-4, 1.0, 5}), InputError);
  EXPECT_THROW(fitFieldMap(zero), std::invalid_argument);
  EXPECT_THROW(fitFieldMap(good, FieldFitSettings{0.01, 0.0, 1.0, 16}), std::invalid_argument);
  EXPECT_NE(message({}).find("no samples"), std::string::npos);
}

TEST(CalibrationFitInputTest, AnyCurrentPerRowGivesTheSameUnitCurrentMap) {
  const MonopoleFieldMap truth = MonopoleFieldMap::fromRig(loadRig("paper"));
  std::vector<FieldSample> samples = paperGrid(truth, 0.0, 1);
  const CalibratedFieldMap a = fitFieldMap(samples);
  // Every row is weighted by its current, so halving all currents (and fields) changes nothing.
  for (FieldSample& s : samples) {
    s.current_a *= -0.5;
    s.field_t *= -0.5;
  }
  const CalibratedFieldMap b = fitFieldMap(samples);
  FieldJet ja, jb;
  a.evaluate(Vec2(0.01, 0.02), 2, ja);
  b.evaluate(Vec2(0.01, 0.02), 2, jb);
  EXPECT_LT((ja.b - jb.b).norm(), 1e-9 * ja.b.norm());
  EXPECT_LT((ja.d2[1] - jb.d2[1]).norm(), 1e-9 * ja.d2[1].norm());
}

}  // namespace
}  // namespace ferro
