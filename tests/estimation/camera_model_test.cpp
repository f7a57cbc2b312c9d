// Pixels and world: scale, origin, the flipped y axis, the rotation of the dish plane in the
// image and the lens's distortion.

#include "ferro/estimation/camera_model.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "ferro/model/camera_view.hpp"
#include "ferro/model/rig.hpp"

namespace ferro::estimation {
namespace {

constexpr double kDeg = M_PI / 180.0;

/// The paper camera turned by 30° and seen through a barrel lens.
CameraSettings turnedDistortedCamera() {
  CameraSettings c = loadRig("paper").camera;
  c.rotation_rad = 30.0 * kDeg;
  c.centre_px = Vec2(250.0, 200.0);
  c.lens.focal_px = Vec2(820.0, 818.0);
  c.lens.principal_px = Vec2(259.0, 189.5);
  c.lens.distortion = {-0.21, 0.12, 6e-4, -4e-4, 0.0};
  return c;
}

TEST(CameraModelTest, TheWorldOriginIsTheRigsCentrePixelAndYPointsUp) {
  const CameraModel camera(loadRig("paper").camera);
  EXPECT_TRUE(camera.toPixel(Vec2::Zero()).isApprox(Vec2(256.0, 192.0)));
  // 1.1 mm right and up is 10 px right and 10 px up (rows grow downwards).
  EXPECT_TRUE(camera.toPixel(Vec2(1.1e-3, 1.1e-3)).isApprox(Vec2(266.0, 182.0)));
  EXPECT_EQ(camera.width(), 512);
  EXPECT_EQ(camera.height(), 384);
  EXPECT_FALSE(camera.distorted());
}

TEST(CameraModelTest, RoundTripsAndFlipsDirections) {
  const CameraModel camera(loadRig("paper").camera);
  const Vec2 p(-12.345e-3, 7.89e-3);
  EXPECT_LT((camera.toWorld(camera.toPixel(p)) - p).norm(), 1e-15);
  EXPECT_TRUE(camera.toImageDirection(Vec2(0.6, 0.8)).isApprox(Vec2(0.6, -0.8)));
  EXPECT_TRUE(camera.toWorldDirection(Vec2(0.6, -0.8)).isApprox(Vec2(0.6, 0.8)));
}

TEST(CameraModelTest, TheRotationTurnsTheWorldsAxesCounterClockwiseInTheImage) {
  CameraSettings settings = loadRig("paper").camera;
  settings.rotation_rad = 90.0 * kDeg;
  const CameraModel camera(settings);
  // World x now points up the image (towards row 0), world y to the image's left.
  EXPECT_LT((camera.toPixel(Vec2(1.1e-3, 0.0)) - Vec2(256.0, 182.0)).norm(), 1e-9);
  EXPECT_LT((camera.toPixel(Vec2(0.0, 1.1e-3)) - Vec2(246.0, 192.0)).norm(), 1e-9);
  const Vec2 d(std::cos(0.3), std::sin(0.3));
  EXPECT_LT((camera.toWorldDirection(camera.toImageDirection(d)) - d).norm(), 1e-15);
}

TEST(CameraModelTest, ThroughALensPixelsAndWorldRoundTripOverTheImage) {
  const CameraModel camera(turnedDistortedCamera());
  EXPECT_TRUE(camera.distorted());
  double worst = 0.0;
  for (int y = 0; y < camera.height(); y += 11) {
    for (int x = 0; x < camera.width(); x += 11) {
      const Vec2 pixel(x, y);
      worst = std::max(worst, (camera.toPixel(camera.toWorld(pixel)) - pixel).norm());
    }
  }
  EXPECT_LT(worst, 1e-8);
  // The lens moves the ideal pixel of a point near the corner by pixels, not by nothing.
  const Vec2 corner_world = camera.idealToWorld(Vec2(20.0, 20.0));
  EXPECT_GT((camera.toPixel(corner_world) - Vec2(20.0, 20.0)).norm(), 1.0);
}

TEST(CameraModelTest, TheUndistortionsJacobianMatchesFiniteDifferences) {
  const CameraModel camera(turnedDistortedCamera());
  const double h = 1e-3;
  for (const Vec2& p : {Vec2(3.0, 5.0), Vec2(400.0, 300.0), Vec2(256.0, 192.0)}) {
    Mat2 jacobian;
    camera.undistort(p, &jacobian);
    for (int c = 0; c < 2; ++c) {
      const Vec2 step = h * Vec2::Unit(c);
      const Vec2 fd = (camera.undistort(p + step) - camera.undistort(p - step)) / (2.0 * h);
      EXPECT_LT((jacobian.col(c) - fd).norm(), 1e-7) << p.transpose();
    }
  }
}

TEST(CameraViewTest, TheViewsCornersAreTheImagesCornersInTheWorld) {
  CameraSettings settings = turnedDistortedCamera();
  settings.lens = LensSettings();  // the view ignores the lens
  const CameraModel camera(settings);
  const ViewRectangle view = cameraView(settings);
  const double w = settings.width_px, h = settings.height_px;
  for (const Vec2& corner : {Vec2(0, 0), Vec2(w, 0), Vec2(0, h), Vec2(w, h)}) {
    EXPECT_NEAR(view.insideDistance(camera.idealToWorld(corner)), 0.0, 1e-12) << corner.transpose();
  }
  EXPECT_NEAR(view.insideDistance(camera.idealToWorld(Vec2(w / 2, h / 2))), h / 2 * settings.mm_per_px * 1e-3, 1e-12);
  // A pixel outside the image is outside the view by its distance from the edge.
  EXPECT_NEAR(view.insideDistance(camera.idealToWorld(Vec2(w + 10, h / 2))), -10 * settings.mm_per_px * 1e-3, 1e-12);
}

TEST(CameraViewTest, ThePaperRigsDropletMaySeeItsWholeSelfWithin16MmOfTheCentreAcross) {
  const Rig rig = loadRig("paper");
  const ViewRectangle usable = rig.usableView();
  // 384 px of 0.11 mm: 21.1 mm each way, less the droplet's longest reach (5 mm at σ 4).
  EXPECT_NEAR(usable.half_height_m, 384 / 2.0 * 0.11e-3 - 5e-3, 1e-12);
  EXPECT_NEAR(usable.half_width_m, 512 / 2.0 * 0.11e-3 - 5e-3, 1e-12);
  EXPECT_GT(usable.insideDistance(Vec2(0.0, 16.0e-3)), 0.0);
  EXPECT_LT(usable.insideDistance(Vec2(0.0, -16.2e-3)), 0.0);
  EXPECT_EQ(usable.inset(1.0).half_width_m, 0.0);
}

}  // namespace
}  // namespace ferro::estimation
