// The lens model: OpenCV's distortion, its Jacobian against finite differences, its inverse
// over the whole image, and lenses that fold the image over refused.

#include "ferro/model/lens.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace ferro {
namespace {

/// A 512 x 384 camera with a lens of the strength a cheap C-mount lens has: ≈ 3 px of barrel
/// distortion at the image's corners, a slightly decentred element.
LensSettings barrelLens() {
  LensSettings lens;
  lens.focal_px = Vec2(820.0, 818.0);
  lens.principal_px = Vec2(259.0, 189.5);
  lens.distortion = {-0.21, 0.12, 6e-4, -4e-4, 0.0};
  return lens;
}

TEST(LensTest, AnIdealLensLeavesPixelsWhereTheyAre) {
  const LensSettings ideal;
  EXPECT_FALSE(ideal.distorts());
  Mat2 jacobian;
  EXPECT_EQ(distortPixel(ideal, Vec2(12.25, 300.5), &jacobian), Vec2(12.25, 300.5));
  EXPECT_TRUE(jacobian.isApprox(Mat2::Identity()));
  Vec2 back;
  ASSERT_TRUE(undistortPixel(ideal, Vec2(12.25, 300.5), back));
  EXPECT_EQ(back, Vec2(12.25, 300.5));
}

TEST(LensTest, MatchesOpenCvsFormulaAtAPoint) {
  const LensSettings lens = barrelLens();
  const Vec2 ideal(40.0, 30.0);
  const double x = (40.0 - 259.0) / 820.0, y = (30.0 - 189.5) / 818.0, r2 = x * x + y * y;
  const double radial = 1.0 - 0.21 * r2 + 0.12 * r2 * r2;
  const double xd = x * radial + 2 * 6e-4 * x * y + -4e-4 * (r2 + 2 * x * x);
  const double yd = y * radial + 6e-4 * (r2 + 2 * y * y) + 2 * -4e-4 * x * y;
  const Vec2 expected(259.0 + 820.0 * xd, 189.5 + 818.0 * yd);
  EXPECT_LT((distortPixel(lens, ideal) - expected).norm(), 1e-10);
  // Barrel: the corner is pulled in towards the centre.
  EXPECT_LT((distortPixel(lens, ideal) - lens.principal_px).norm(), (ideal - lens.principal_px).norm());
}

TEST(LensTest, JacobianMatchesFiniteDifferences) {
  LensSettings lens = barrelLens();
  lens.distortion[4] = 0.05;
  const double h = 1e-4;
  for (const Vec2& p : {Vec2(0.0, 0.0), Vec2(511.0, 383.0), Vec2(300.0, 12.0), Vec2(259.0, 189.5)}) {
    Mat2 jacobian;
    distortPixel(lens, p, &jacobian);
    for (int c = 0; c < 2; ++c) {
      const Vec2 step = h * Vec2::Unit(c);
      const Vec2 fd = (distortPixel(lens, p + step) - distortPixel(lens, p - step)) / (2.0 * h);
      EXPECT_LT((jacobian.col(c) - fd).norm(), 1e-7) << p.transpose() << " column " << c;
    }
  }
}

TEST(LensTest, UndistortionInvertsTheLensOverTheWholeImage) {
  const LensSettings lens = barrelLens();
  double worst = 0.0;
  for (double y = -0.5; y <= 383.5; y += 7.75) {
    for (double x = -0.5; x <= 511.5; x += 7.75) {
      Vec2 ideal;
      ASSERT_TRUE(undistortPixel(lens, Vec2(x, y), ideal)) << x << ", " << y;
      worst = std::max(worst, (distortPixel(lens, ideal) - Vec2(x, y)).norm());
    }
  }
  EXPECT_LT(worst, 1e-8);
}

TEST(LensTest, ALensThatFoldsTheImageOverIsFound) {
  EXPECT_FALSE(lensFoldsWithin(barrelLens(), 512, 384));
  LensSettings folding = barrelLens();
  // Strong barrel with a positive quartic: the radius grows, stops and turns back inside the
  // image (r_d' = 1 + 3 k1 r² + 5 k2 r⁴ vanishes at r ≈ 0.25, 202 px out).
  folding.distortion = {-6.0, 5.0, 0.0, 0.0, 0.0};
  EXPECT_TRUE(lensFoldsWithin(folding, 512, 384));
  // The same lens centred on a small sensor never reaches the fold.
  folding.principal_px = Vec2(60.0, 45.0);
  EXPECT_FALSE(lensFoldsWithin(folding, 120, 90));
}

}  // namespace
}  // namespace ferro
