// What the paper camera adds to the ideal renderer, each where it should be: the lamp's
// highlight on the droplet towards the lamp, the bright meniscus at the rim (brighter facing the
// lamp), the teardrop narrowing towards the pull, motion blur along the motion, flicker from
// frame to frame, blotchy light, and shot noise that grows with the signal.

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "ferro/estimation/camera_model.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/sim/sim_camera.hpp"

namespace ferro::sim {
namespace {

class PaperCameraTest : public ::testing::Test {
 protected:
  PaperCameraTest() : rig_(loadRig("paper")), model_(rig_.camera) {
    scene_.droplet_position = Vec2(1e-3, -2e-3);
    scene_.droplet_sigma = 1.0;
  }

  /// The paper camera with one effect and without noise, flicker or blotches unless asked.
  static SimCameraSettings only(void (*set)(SimCameraSettings&)) {
    SimCameraSettings s;
    s.noise_grey = 0.0;
    set(s);
    return s;
  }

  /// Red channel at a world point (nearest pixel).
  double red(const cv::Mat& image, const Vec2& world) const {
    const Vec2 px = model_.toPixel(world);
    return image.at<cv::Vec3b>(static_cast<int>(std::lround(px.y())), static_cast<int>(std::lround(px.x())))[2];
  }

  Rig rig_;
  estimation::CameraModel model_;
  PlantState scene_;
};

TEST_F(PaperCameraTest, TheHighlightSitsOnTheDropletTowardsTheLamp) {
  const SimCameraSettings s = only([](SimCameraSettings& c) { c.highlight_brightness = 1.2; });
  SimCamera camera(rig_, s);
  cv::Mat image;
  camera.render(scene_, image);
  // The brightest pixel within the footprint, and where it is.
  const double r0 = rig_.droplet.footprint_radius_m;
  double brightest = 0.0;
  Vec2 where = Vec2::Zero();
  for (double x = -r0; x <= r0; x += 2e-5) {
    for (double y = -r0; y <= r0; y += 2e-5) {
      if (std::hypot(x, y) > 0.9 * r0) continue;
      const double v = red(image, scene_.droplet_position + Vec2(x, y));
      if (v > brightest) {
        brightest = v;
        where = Vec2(x, y);
      }
    }
  }
  EXPECT_GT(brightest, 200.0);  // near white on black ink
  EXPECT_LT(red(image, scene_.droplet_position - where), 40.0);
  const Vec2 lamp = Vec2(s.lamp_position_m.x(), s.lamp_position_m.y()) - scene_.droplet_position;
  EXPECT_GT(where.normalized().dot(lamp.normalized()), 0.95);
  // The dome of h = 1 mm mirrors the lamp ≈ 0.9 mm from the centre.
  EXPECT_GT(where.norm(), 0.5e-3);
  EXPECT_LT(where.norm(), 1.3e-3);
  // Without the effect the droplet is dark everywhere.
  SimCamera plain(rig_, only([](SimCameraSettings&) {}));
  plain.render(scene_, image);
  EXPECT_LT(red(image, scene_.droplet_position + where), 40.0);
}

TEST_F(PaperCameraTest, TheMeniscusBrightensTheRimMostTowardsTheLamp) {
  const SimCameraSettings s = only([](SimCameraSettings& c) { c.meniscus_brightness = 0.25; });
  SimCamera camera(rig_, s);
  cv::Mat image;
  camera.render(scene_, image);
  const double r0 = rig_.droplet.footprint_radius_m;
  const Vec2 lamp = (Vec2(s.lamp_position_m.x(), s.lamp_position_m.y()) - scene_.droplet_position).normalized();
  const double rim_near = red(image, scene_.droplet_position + (r0 - 1.5e-4) * lamp);
  const double rim_far = red(image, scene_.droplet_position - (r0 - 1.5e-4) * lamp);
  const double inside = red(image, scene_.droplet_position + 0.5 * r0 * Vec2(-lamp.y(), lamp.x()));
  EXPECT_GT(rim_far, inside + 5.0);
  EXPECT_GT(rim_near, rim_far + 5.0);
  // The floor outside the droplet is the floor.
  EXPECT_GT(red(image, scene_.droplet_position + 1.5 * r0 * lamp), 170.0);
}

TEST_F(PaperCameraTest, ATaperedDropletIsNarrowerTowardsThePull) {
  SimCamera camera(rig_, only([](SimCameraSettings&) {}));
  scene_.droplet_sigma = 2.0;
  scene_.droplet_axis = Vec2::UnitX();
  scene_.droplet_taper = Vec2(0.25, 0.0);  // pulled towards +x
  cv::Mat image;
  camera.render(scene_, image);
  // The dark extent across the axis at +-1.5 mm from the centre.
  const auto width = [&](double along) {
    double w = 0.0;
    for (double y = -4e-3; y <= 4e-3; y += 1e-5)
      w += red(image, scene_.droplet_position + Vec2(along, y)) < 110.0 ? 1e-5 : 0.0;
    return w;
  };
  EXPECT_LT(width(1.5e-3), 0.85 * width(-1.5e-3));
  scene_.droplet_taper = Vec2::Zero();
  camera.render(scene_, image);
  EXPECT_NEAR(width(1.5e-3), width(-1.5e-3), 2.5e-4);
}

TEST_F(PaperCameraTest, MotionBlursTheEdgesAlongTheMotion) {
  SimCamera camera(rig_, only([](SimCameraSettings& c) { c.exposure_s = 0.01; }));
  scene_.droplet_velocity = Vec2(0.02, 0.0);  // 0.2 mm, 1.8 px, in the exposure
  cv::Mat image;
  camera.render(scene_, image);
  const double r0 = rig_.droplet.footprint_radius_m;
  // Grey levels between ink and floor: many along the motion, few across it.
  const auto ramp = [&](const Vec2& direction) {
    int grey = 0;
    for (double d = r0 - 0.5e-3; d <= r0 + 0.5e-3; d += 0.11e-3) {
      const double v = red(image, scene_.droplet_position + d * direction);
      grey += v > 40.0 && v < 170.0 ? 1 : 0;
    }
    return grey;
  };
  EXPECT_GE(ramp(Vec2::UnitX()), ramp(Vec2::UnitY()) + 1);
  // The blurred droplet is centred half the travel behind where it is at the frame's time:
  // its darkness against the empty floor, weighted by position.
  PlantState nothing = scene_;
  nothing.droplet_position = Vec2(1.0, 1.0);
  cv::Mat empty;
  camera.render(nothing, empty);
  const auto centroid = [&](const cv::Mat& frame) {
    double sum = 0.0, weighted = 0.0;
    for (int y = 0; y < frame.rows; ++y) {
      for (int x = 0; x < frame.cols; ++x) {
        const Vec2 world = model_.toWorld(Vec2(x, y));
        if ((world - scene_.droplet_position).norm() > 2.0 * r0) continue;
        const double dark = empty.at<cv::Vec3b>(y, x)[2] - frame.at<cv::Vec3b>(y, x)[2];
        sum += dark;
        weighted += dark * world.x();
      }
    }
    return weighted / sum;
  };
  const double moving = centroid(image);
  scene_.droplet_velocity = Vec2::Zero();
  camera.render(scene_, image);
  EXPECT_NEAR(moving - centroid(image), -0.5 * 0.02 * 0.01, 1e-5);
}

TEST_F(PaperCameraTest, FlickerChangesTheLightFromFrameToFrameAndBlotchesItAcrossTheFloor) {
  SimCamera flickering(rig_, only([](SimCameraSettings& c) { c.flicker = 0.02; }));
  cv::Mat image;
  std::vector<double> levels;
  for (int k = 0; k < 40; ++k) {
    flickering.render(scene_, image);
    levels.push_back(cv::mean(image)[2]);
  }
  double mean = 0.0, squares = 0.0;
  for (double v : levels) mean += v / levels.size();
  for (double v : levels) squares += (v - mean) * (v - mean) / levels.size();
  EXPECT_NEAR(std::sqrt(squares) / mean, 0.02, 0.01);

  // Blotches: the floor departs from its smooth lighting by a few percent, and stays put.
  SimCamera even(rig_, only([](SimCameraSettings&) {}));
  SimCamera blotchy(rig_, only([](SimCameraSettings& c) { c.uneven_light = 0.04; }));
  cv::Mat smooth, uneven;
  even.render(scene_, smooth);
  blotchy.render(scene_, uneven);
  double ratio_squares = 0.0;
  int n = 0;
  for (double x = -15e-3; x <= 15e-3; x += 1e-3) {
    for (double y = -12e-3; y <= 12e-3; y += 1e-3) {
      if ((Vec2(x, y) - scene_.droplet_position).norm() < 4e-3) continue;
      const double ratio = red(uneven, Vec2(x, y)) / red(smooth, Vec2(x, y)) - 1.0;
      ratio_squares += ratio * ratio;
      ++n;
    }
  }
  EXPECT_NEAR(std::sqrt(ratio_squares / n), 0.04, 0.02);
}

TEST_F(PaperCameraTest, ShotNoiseGrowsWithTheSignal) {
  SimCameraSettings s;
  s.noise_grey = 1.0;
  s.electrons_per_grey = 10.0;
  SimCamera a(rig_, s), b(rig_, s);
  cv::Mat fa, fb;
  a.render(scene_, fa);
  s.seed = 2;
  SimCamera other(rig_, s);
  other.render(scene_, fb);
  // The noise's spread from the difference of two independent frames, on the floor (≈ 200
  // grey levels: sqrt(1 + 20) ≈ 4.6) and on the ink (≈ 15: sqrt(1 + 1.5) ≈ 1.6).
  const auto spread = [&](const Vec2& centre, double radius) {
    double squares = 0.0;
    int n = 0;
    for (double x = -radius; x <= radius; x += 0.11e-3) {
      for (double y = -radius; y <= radius; y += 0.11e-3) {
        const double d = red(fa, centre + Vec2(x, y)) - red(fb, centre + Vec2(x, y));
        squares += d * d;
        ++n;
      }
    }
    return std::sqrt(squares / n / 2.0);
  };
  const double floor = spread(Vec2(-12e-3, 8e-3), 1.5e-3);
  const double ink = spread(scene_.droplet_position, 1.2e-3);
  EXPECT_NEAR(floor, std::sqrt(1.0 + 200.0 / 10.0), 1.0);
  EXPECT_LT(ink, 0.5 * floor);
}

TEST_F(PaperCameraTest, ThePaperCameraHasEveryEffectOnAndRejectsBadOnes) {
  const SimCameraSettings paper = paperCameraSettings();
  EXPECT_GT(paper.exposure_s, 0.0);
  EXPECT_GT(paper.highlight_brightness, 0.0);
  EXPECT_GT(paper.meniscus_brightness, 0.0);
  EXPECT_GT(paper.flicker, 0.0);
  EXPECT_GT(paper.uneven_light, 0.0);
  EXPECT_GT(paper.electrons_per_grey, 0.0);
  SimCameraSettings s;
  s.exposure_s = -0.01;
  EXPECT_THROW(SimCamera(rig_, s), std::invalid_argument);
  s = SimCameraSettings{};
  s.lamp_position_m.z() = -0.1;
  EXPECT_THROW(SimCamera(rig_, s), std::invalid_argument);
  s = SimCameraSettings{};
  s.flicker = 0.5;
  EXPECT_THROW(SimCamera(rig_, s), std::invalid_argument);
  s = SimCameraSettings{};
  s.electrons_per_grey = -1.0;
  EXPECT_THROW(SimCamera(rig_, s), std::invalid_argument);
}

}  // namespace
}  // namespace ferro::sim
