// Pixels and world: scale, origin, and the flipped y axis.

#include "ferro/estimation/camera_model.hpp"

#include <gtest/gtest.h>

#include "ferro/model/rig.hpp"

namespace ferro::estimation {
namespace {

TEST(CameraModelTest, TheWorldOriginIsTheRigsCentrePixelAndYPointsUp) {
  const CameraModel camera(loadRig("paper").camera);
  EXPECT_TRUE(camera.toPixel(Vec2::Zero()).isApprox(Vec2(256.0, 192.0)));
  // 1.1 mm right and up is 10 px right and 10 px up (rows grow downwards).
  EXPECT_TRUE(camera.toPixel(Vec2(1.1e-3, 1.1e-3)).isApprox(Vec2(266.0, 182.0)));
  EXPECT_EQ(camera.width(), 512);
  EXPECT_EQ(camera.height(), 384);
}

TEST(CameraModelTest, RoundTripsAndFlipsDirections) {
  const CameraModel camera(loadRig("paper").camera);
  const Vec2 p(-12.345e-3, 7.89e-3);
  EXPECT_LT((camera.toWorld(camera.toPixel(p)) - p).norm(), 1e-15);
  EXPECT_TRUE(CameraModel::flipDirection(Vec2(0.6, 0.8)).isApprox(Vec2(0.6, -0.8)));
}

}  // namespace
}  // namespace ferro::estimation
