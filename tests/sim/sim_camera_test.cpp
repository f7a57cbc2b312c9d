// The simulated camera: what it draws where, repeatability, noise and blur, bad settings.

#include "ferro/sim/sim_camera.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "ferro/estimation/camera_model.hpp"
#include "ferro/model/rig.hpp"

namespace ferro::sim {
namespace {

class SimCameraTest : public ::testing::Test {
 protected:
  SimCameraTest() : rig_(loadRig("paper")), camera_model_(rig_.camera) {
    scene_.droplet_position = Vec2(-5e-3, 3e-3);
    scene_.droplet_sigma = 2.0;
    scene_.has_ball = true;
    scene_.ball_position = Vec2(8e-3, -4e-3);
  }

  cv::Vec3b at(const cv::Mat& image, const Vec2& world) const {
    const Vec2 px = camera_model_.toPixel(world);
    return image.at<cv::Vec3b>(static_cast<int>(std::lround(px.y())), static_cast<int>(std::lround(px.x())));
  }

  Rig rig_;
  estimation::CameraModel camera_model_;
  PlantState scene_;
};

TEST_F(SimCameraTest, DrawsADarkDropletARedBallOnALitFloorDarkerInTheCorners) {
  SimCamera camera(rig_);
  cv::Mat image;
  camera.render(scene_, image);
  ASSERT_EQ(image.type(), CV_8UC3);
  ASSERT_EQ(image.cols, 512);
  ASSERT_EQ(image.rows, 384);
  const cv::Vec3b droplet = at(image, scene_.droplet_position);
  const cv::Vec3b ball = at(image, scene_.ball_position);
  const cv::Vec3b floor = at(image, Vec2(0.0, -10e-3));
  EXPECT_LT(droplet[2], 40);
  EXPECT_GT(floor[2], 170);
  EXPECT_GT(ball[2] - ball[1], 100);            // red
  EXPECT_LT(std::abs(ball[2] - floor[2]), 25);  // as bright as the floor in red
  // Vignetting, and the dish wall reaching into the corner.
  EXPECT_LT(image.at<cv::Vec3b>(383, 511)[2], floor[2] - 60);
  EXPECT_LT(image.at<cv::Vec3b>(200, 500)[2], floor[2]);
}

TEST_F(SimCameraTest, TheDarkAreaIsTheFootprintsAreaWhateverItsShape) {
  SimCameraSettings settings;
  settings.noise_grey = 0.0;
  SimCamera camera(rig_, settings);
  cv::Mat empty, image;
  PlantState nothing = scene_;
  nothing.droplet_position = Vec2(1.0, 1.0);
  nothing.has_ball = false;
  camera.render(nothing, empty);
  for (double sigma : {1.0, 3.0}) {
    PlantState s = nothing;
    s.droplet_position = Vec2(2e-3, -1e-3);
    s.droplet_sigma = sigma;
    camera.render(s, image);
    // The covered fraction of each pixel, from the red channel against the empty frame.
    double covered = 0.0;
    for (int y = 0; y < image.rows; ++y) {
      for (int x = 0; x < image.cols; ++x) {
        const double bright = empty.at<cv::Vec3b>(y, x)[2];
        covered += (bright - image.at<cv::Vec3b>(y, x)[2]) / (bright * (1.0 - settings.droplet(2) / settings.floor(2)));
      }
    }
    const double expected = M_PI * std::pow(rig_.droplet.footprint_radius_m / camera_model_.metresPerPixel(), 2);
    EXPECT_NEAR(covered / expected, 1.0, 0.01) << sigma;
  }
}

TEST_F(SimCameraTest, TheSameSeedGivesTheSameFramesAndTheNoiseChangesFromFrameToFrame) {
  SimCamera a(rig_), b(rig_);
  SimCameraSettings other;
  other.seed = 2;
  SimCamera c(rig_, other);
  cv::Mat fa, fb, fc, fa2;
  a.render(scene_, fa);
  b.render(scene_, fb);
  c.render(scene_, fc);
  a.render(scene_, fa2);
  EXPECT_EQ(cv::norm(fa, fb, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(fa, fc, cv::NORM_L1), 0.0);
  // Noise of 2 grey levels: frame-to-frame differences of 2 sqrt(2) on average.
  cv::Mat difference;
  cv::absdiff(fa, fa2, difference);
  const double mean = cv::mean(difference)[0];
  EXPECT_GT(mean, 1.5);
  EXPECT_LT(mean, 3.0);
}

TEST_F(SimCameraTest, GrabShowsTheSceneSetLastWithItsTime) {
  SimCamera camera(rig_);
  scene_.t_s = 1.25;
  camera.setScene(scene_);
  hardware::Frame frame;
  ASSERT_TRUE(camera.grab(frame));
  EXPECT_EQ(frame.t_s, 1.25);
  EXPECT_EQ(frame.index, 0);
  ASSERT_TRUE(camera.grab(frame));
  EXPECT_EQ(frame.index, 1);
  EXPECT_LT(at(frame.image, scene_.droplet_position)[2], 40);
}

TEST_F(SimCameraTest, RejectsSettingsThatCannotBeRendered) {
  SimCameraSettings s;
  s.vignetting = 1.0;
  EXPECT_THROW(SimCamera(rig_, s), std::invalid_argument);
  s = SimCameraSettings{};
  s.ball = Reflectance(0.1, 0.1, 1.5);
  EXPECT_THROW(SimCamera(rig_, s), std::invalid_argument);
  s = SimCameraSettings{};
  s.supersampling = 0;
  EXPECT_THROW(SimCamera(rig_, s), std::invalid_argument);
}

}  // namespace
}  // namespace ferro::sim
