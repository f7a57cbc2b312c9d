#include "ferro/model/deformation.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

namespace ferro {
namespace {

DeformationSettings paperDeformation() {
  DeformationSettings s;
  s.sigma_per_t = 300.0;  // 0.3 per mT
  s.sigma_max = 4.0;
  return s;
}

TEST(DeformationLaw, UndeformedAtZeroField) {
  const DeformationLaw law(paperDeformation());
  EXPECT_DOUBLE_EQ(law.sigma(0.0), 1.0);
}

TEST(DeformationLaw, InitialSlopeIsSigmaPerTesla) {
  const DeformationLaw law(paperDeformation());
  EXPECT_DOUBLE_EQ(law.sigmaDerivative(0.0), 300.0);
  const double h = 1e-7;
  EXPECT_NEAR((law.sigma(h) - law.sigma(0.0)) / h, 300.0, 1e-3);
}

TEST(DeformationLaw, DerivativeMatchesFiniteDifferences) {
  const DeformationLaw law(paperDeformation());
  const double h = 1e-8;
  for (double b : {1e-3, 3.3e-3, 6.5e-3, 0.02, 0.05}) {
    const double fd = (law.sigma(b + h) - law.sigma(b - h)) / (2.0 * h);
    EXPECT_NEAR(law.sigmaDerivative(b), fd, 1e-5 * std::max(1.0, std::abs(fd))) << "B = " << b;
  }
}

TEST(DeformationLaw, PaperOperatingPoint) {
  // Design §1: sigma ≈ 2 near 3.3 mT; the tanh cap bends the line only a little there.
  const DeformationLaw law(paperDeformation());
  EXPECT_NEAR(law.sigma(3.3e-3), 2.0, 0.1);
}

TEST(DeformationLaw, FieldForSigmaInvertsSigma) {
  const DeformationLaw law(paperDeformation());
  for (double sigma : {1.0, 1.2, 1.8, 2.0, 3.0, 3.9}) {
    EXPECT_NEAR(law.sigma(law.fieldForSigma(sigma)), sigma, 1e-12) << sigma;
  }
  for (double b : {0.0, 1e-3, 5e-3, 2e-2}) {
    EXPECT_NEAR(law.fieldForSigma(law.sigma(b)), b, 1e-12) << b;
  }
  EXPECT_THROW(law.fieldForSigma(0.9), std::invalid_argument);
  EXPECT_THROW(law.fieldForSigma(4.0), std::invalid_argument);
}

TEST(DeformationLaw, BoundedAndMonotone) {
  const DeformationLaw law(paperDeformation());
  double previous = law.sigma(0.0);
  for (double b = 1e-4; b < 1.0; b *= 1.5) {
    const double s = law.sigma(b);
    EXPECT_GE(s, previous);
    EXPECT_LE(s, law.sigmaMax());
    previous = s;
  }
  EXPECT_NEAR(law.sigma(1.0), law.sigmaMax(), 1e-9);
}

TEST(Footprint, KeepsAreaAndAspectRatio) {
  const double r0 = 2.5e-3;
  const Footprint f = Footprint::fromSigma(Vec2(1e-3, 2e-3), Vec2(3.0, 4.0), 2.0, r0);
  EXPECT_NEAR(f.a * f.b, r0 * r0, 1e-18);
  EXPECT_NEAR(f.a / f.b, 2.0, 1e-12);
  EXPECT_NEAR(f.axis.norm(), 1.0, 1e-15);
  EXPECT_NEAR(f.axis.x(), 0.6, 1e-15);
  EXPECT_EQ(f.center, Vec2(1e-3, 2e-3));
}

TEST(AxialAngleDifference, ThetaAndThetaPlusPiAreTheSameShape) {
  for (double theta : {-3.0, -1.0, 0.0, 0.4, 2.5, 7.0}) {
    EXPECT_NEAR(axialAngleDifference(theta + M_PI, theta), 0.0, 1e-12) << theta;
    EXPECT_NEAR(axialAngleDifference(theta - M_PI, theta), 0.0, 1e-12) << theta;
    EXPECT_NEAR(axialAngleDifference(theta + 0.3, theta), 0.3, 1e-12) << theta;
    EXPECT_NEAR(axialAngleDifference(theta + M_PI - 0.3, theta), -0.3, 1e-12) << theta;
  }
}

TEST(AxialAngleDifference, StaysInHalfOpenQuarterTurnRange) {
  for (double d = -10.0; d < 10.0; d += 0.01) {
    const double w = axialAngleDifference(d, 0.0);
    EXPECT_GE(w, -M_PI / 2.0);
    EXPECT_LT(w, M_PI / 2.0);
    // Same axis: the difference is a whole number of half turns away.
    const double turns = (d - w) / M_PI;
    EXPECT_NEAR(turns, std::round(turns), 1e-9);
  }
}

}  // namespace
}  // namespace ferro
