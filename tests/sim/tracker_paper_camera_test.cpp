// The tracker on the paper camera's frames (highlight, meniscus, teardrop, motion blur, flicker,
// blotches, shot noise) against the renderer's ground truth. The numbers it prints are
// docs/estimation.md's table for the paper camera; the estimator's position noise on the paper
// profile follows them.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "ferro/estimation/tracker.hpp"
#include "ferro/model/deformation.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/sim/sim_camera.hpp"

namespace ferro::sim {
namespace {

constexpr double kMm = 1e-3;
constexpr double kDeg = M_PI / 180.0;
/// Hundredths of a millimetre, not the ideal renderer's thousandths (docs/estimation.md).
constexpr double kCentreRmsMm = 0.05;

double rms(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return v.empty() ? 0.0 : std::sqrt(s / static_cast<double>(v.size()));
}

double largest(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}

class PaperCameraTracking : public ::testing::Test {
 protected:
  PaperCameraTracking() : rig_(loadRig("paper")), camera_(rig_, paperCameraSettings()), tracker_(rig_) {}

  /// Tracks `truth` from scratch; the error of the centre against `expected` (the droplet's
  /// mean position over the exposure) and of the shape.
  void measure(const PlantState& truth, const Vec2& expected) {
    tracker_.reset();
    camera_.render(truth, frame_);
    const estimation::Observation& seen = tracker_.track(frame_, truth.t_s);
    ASSERT_FALSE(seen.lost);
    centre_mm_.push_back((seen.droplet_position - expected).norm() / kMm);
    sigma_.push_back(seen.droplet_sigma - truth.droplet_sigma);
    if (truth.droplet_sigma >= 1.3) {
      angle_deg_.push_back(axialAngleDifference(std::atan2(seen.droplet_axis.y(), seen.droplet_axis.x()),
                                                std::atan2(truth.droplet_axis.y(), truth.droplet_axis.x())) /
                           kDeg);
    }
    if (truth.has_ball) {
      ASSERT_TRUE(seen.ball_found);
      ball_mm_.push_back((seen.ball_position - truth.ball_position).norm() / kMm);
    }
  }

  void report(const char* what) const {
    std::printf(
        "%s: centre rms %.4f max %.4f mm; sigma rms %.4f max %.4f; angle rms %.2f max %.2f deg; "
        "ball rms %.4f max %.4f mm (n = %zu)\n",
        what, rms(centre_mm_), largest(centre_mm_), rms(sigma_), largest(sigma_), rms(angle_deg_), largest(angle_deg_),
        rms(ball_mm_), largest(ball_mm_), centre_mm_.size());
  }

  /// A random pose in view: sigma 1..3, any angle, a taper towards a random pull as the plant
  /// gives one (up to 0.1), at rest.
  PlantState randomPose(std::mt19937_64& rng) const {
    std::uniform_real_distribution<double> x(-22.0, 22.0), y(-15.0, 15.0), sigma(1.0, 3.0), angle(-M_PI, M_PI),
        taper(0.0, 0.1);
    PlantState s;
    const double y_mm = y(rng);
    const double x_mm = x(rng);
    s.droplet_position = Vec2(x_mm, y_mm) * kMm;
    s.droplet_sigma = sigma(rng);
    const double a = angle(rng);
    s.droplet_axis = Vec2(std::cos(a), std::sin(a));
    const double pull = angle(rng);
    s.droplet_taper = taper(rng) * Vec2(std::cos(pull), std::sin(pull));
    return s;
  }

  Rig rig_;
  SimCamera camera_;
  estimation::Tracker tracker_;
  cv::Mat frame_;
  std::vector<double> centre_mm_, sigma_, angle_deg_, ball_mm_;
};

TEST_F(PaperCameraTracking, RandomPosesShapesAndTeardropsToHundredthsOfAMillimetre) {
  std::mt19937_64 rng(11);
  for (int i = 0; i < 200; ++i) {
    const PlantState s = randomPose(rng);
    measure(s, s.droplet_position);
  }
  report("paper camera, random poses at rest");
  EXPECT_LT(rms(centre_mm_), kCentreRmsMm);
  EXPECT_GT(rms(centre_mm_), 0.005);  // not the ideal renderer's thousandths
  EXPECT_LT(largest(centre_mm_), 0.15);
  EXPECT_LT(rms(sigma_), 0.15);
  EXPECT_LT(rms(angle_deg_), 2.0);
}

TEST_F(PaperCameraTracking, AMovingDropletIsSeenWhereItWasMidExposure) {
  std::mt19937_64 rng(12);
  std::uniform_real_distribution<double> direction(-M_PI, M_PI);
  const double exposure = paperCameraSettings().exposure_s;
  double behind_mm = 0.0;
  const int n = 100;
  for (int i = 0; i < n; ++i) {
    PlantState s = randomPose(rng);
    const double d = direction(rng);
    const Vec2 heading(std::cos(d), std::sin(d));
    s.droplet_velocity = 10e-3 * heading;  // 10 mm/s: 0.9 px per exposure
    measure(s, s.droplet_position - 0.5 * exposure * s.droplet_velocity);
    tracker_.reset();
    camera_.render(s, frame_);
    behind_mm -= (tracker_.track(frame_, 0.0).droplet_position - s.droplet_position).dot(heading) / kMm / n;
  }
  report("paper camera, moving at 10 mm/s, against the mid-exposure position");
  std::printf("paper camera, moving at 10 mm/s: %.4f mm behind the position at the frame's time, on average\n",
              behind_mm);
  EXPECT_LT(rms(centre_mm_), kCentreRmsMm);
  // Against the frame's time stamp it is half the exposure's travel behind: 0.05 mm here.
  EXPECT_NEAR(behind_mm, 0.5 * exposure * 10.0, 0.015);
}

TEST_F(PaperCameraTracking, ABallTouchingTheDropletIsStillKeptApartFromIt) {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> around(-M_PI, M_PI);
  for (int i = 0; i < 60; ++i) {
    PlantState s = randomPose(rng);
    s.droplet_position = s.droplet_position.cwiseMin(Vec2(18e-3, 12e-3)).cwiseMax(Vec2(-18e-3, -12e-3));
    const Footprint f =
        Footprint::fromSigma(s.droplet_position, s.droplet_axis, s.droplet_sigma, rig_.droplet.footprint_radius_m);
    // On the long axis' line, touching the ellipse (pressed in 0.02 mm).
    const double side = around(rng) > 0.0 ? 1.0 : -1.0;
    s.has_ball = true;
    s.ball_position = f.center + side * (f.a + 0.5 * rig_.ball.diameter_m - 2e-5) * f.axis;
    measure(s, s.droplet_position);
  }
  report("paper camera, ball touching the droplet");
  EXPECT_LT(rms(centre_mm_), 0.08);
  EXPECT_LT(rms(ball_mm_), 0.05);
}

}  // namespace
}  // namespace ferro::sim
