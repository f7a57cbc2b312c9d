// The tracker against the renderer's ground truth: random poses and shapes, a touching ball,
// the image border, sub-pixel motion, losing the droplet and finding it again.

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "ferro/estimation/tracker.hpp"
#include "ferro/sim/sim_camera.hpp"
#include "ferro/model/deformation.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/model/random_draws.hpp"

namespace ferro::sim {
namespace {

using estimation::Observation;
using estimation::Tracker;

constexpr double kMm = 1e-3;
constexpr double kDeg = M_PI / 180.0;

struct Errors {
  std::vector<double> centre_mm, sigma, angle_deg, ball_mm;

  static double rms(const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x * x;
    return v.empty() ? 0.0 : std::sqrt(s / static_cast<double>(v.size()));
  }
  static double max(const std::vector<double>& v) {
    double m = 0.0;
    for (double x : v) m = std::max(m, std::abs(x));
    return m;
  }
};

class TrackerAccuracy : public ::testing::Test {
 protected:
  TrackerAccuracy() : rig_(loadRig("paper")), camera_(rig_), tracker_(rig_) {}

  /// A droplet at p (mm) with sigma and axis angle, at rest; optionally a ball.
  static PlantState pose(const Vec2& p_mm, double sigma, double angle_rad) {
    PlantState s;
    s.droplet_position = p_mm * kMm;
    s.droplet_sigma = sigma;
    s.droplet_axis = Vec2(std::cos(angle_rad), std::sin(angle_rad));
    return s;
  }

  const Observation& see(const PlantState& s) {
    camera_.render(s, frame_);
    return tracker_.track(frame_, s.t_s);
  }

  void record(const PlantState& truth, const Observation& seen, Errors& e) const {
    ASSERT_FALSE(seen.lost);
    e.centre_mm.push_back((seen.droplet_position - truth.droplet_position).norm() / kMm);
    e.sigma.push_back(seen.droplet_sigma - truth.droplet_sigma);
    if (truth.droplet_sigma >= 1.3) {
      e.angle_deg.push_back(axialAngleDifference(std::atan2(seen.droplet_axis.y(), seen.droplet_axis.x()),
                                                 std::atan2(truth.droplet_axis.y(), truth.droplet_axis.x())) /
                            kDeg);
    }
    if (truth.has_ball) {
      ASSERT_TRUE(seen.ball_found);
      e.ball_mm.push_back((seen.ball_position - truth.ball_position).norm() / kMm);
    }
  }

  static void report(const char* what, const Errors& e) {
    std::printf(
        "%s: centre rms %.4f max %.4f mm; sigma rms %.4f max %.4f; angle rms %.3f max %.3f deg; "
        "ball rms %.4f max %.4f mm (n = %zu)\n",
        what, Errors::rms(e.centre_mm), Errors::max(e.centre_mm), Errors::rms(e.sigma), Errors::max(e.sigma),
        Errors::rms(e.angle_deg), Errors::max(e.angle_deg), Errors::rms(e.ball_mm), Errors::max(e.ball_mm),
        e.centre_mm.size());
  }

  /// Half extent of the image in mm, less `inset_mm`.
  Vec2 halfField(double inset_mm) const {
    return Vec2(0.5 * rig_.camera.width_px * rig_.camera.mm_per_px - inset_mm,
                0.5 * rig_.camera.height_px * rig_.camera.mm_per_px - inset_mm);
  }

  Rig rig_;
  SimCamera camera_;
  Tracker tracker_;
  cv::Mat frame_;
  std::mt19937_64 rng_{7};
};

TEST_F(TrackerAccuracy, RandomPosesAndShapes) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0), sigma(1.0, 3.0), angle(-M_PI, M_PI);
  // Whole droplets anywhere in view: the longest (sigma 3) reaches 4.4 mm from its centre.
  const Vec2 half = halfField(4.6);
  Errors e;
  for (int i = 0; i < 200; ++i) {
    // In GCC's order (ferro/model/random_draws.hpp): the last argument first.
    const double a = angle(rng_);
    const double sig = sigma(rng_);
    const Vec2 at = drawVec2([&] { return unit(rng_); }).cwiseProduct(half);
    const PlantState truth = pose(at, sig, a);
    tracker_.reset();
    record(truth, see(truth), e);
  }
  report("random poses", e);
  EXPECT_LT(Errors::rms(e.centre_mm), 0.03);
  EXPECT_LT(Errors::max(e.centre_mm), 0.06);
  EXPECT_LT(Errors::rms(e.sigma), 0.03);
  EXPECT_LT(Errors::rms(e.angle_deg), 1.0);
}

/// A ball touching the footprint (pressed in by `overlap_m`) at parameter t of its edge.
Vec2 touchingBall(const PlantState& s, const Rig& rig, double t, double overlap_m) {
  const Footprint f =
      Footprint::fromSigma(s.droplet_position, s.droplet_axis, s.droplet_sigma, rig.droplet.footprint_radius_m);
  const Vec2 across(-f.axis.y(), f.axis.x());
  const Vec2 edge = f.center + f.a * std::cos(t) * f.axis + f.b * std::sin(t) * across;
  const Vec2 normal = (std::cos(t) / f.a * f.axis + std::sin(t) / f.b * across).normalized();
  return edge + (0.5 * rig.ball.diameter_m - overlap_m) * normal;
}

TEST_F(TrackerAccuracy, ABallTouchingTheDropletIsKeptApartFromIt) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0), sigma(1.0, 3.0), angle(-M_PI, M_PI);
  const Vec2 half = halfField(6.8);
  Errors e;
  for (int i = 0; i < 100; ++i) {
    // In GCC's order (ferro/model/random_draws.hpp): the last argument first.
    const double a = angle(rng_);
    const double sig = sigma(rng_);
    const Vec2 at = drawVec2([&] { return unit(rng_); }).cwiseProduct(half);
    PlantState truth = pose(at, sig, a);
    truth.has_ball = true;
    truth.ball_position = touchingBall(truth, rig_, angle(rng_), 0.02 * kMm);
    tracker_.reset();
    record(truth, see(truth), e);
  }
  report("touching ball", e);
  EXPECT_LT(Errors::rms(e.centre_mm), 0.03);
  EXPECT_LT(Errors::max(e.centre_mm), 0.06);
  EXPECT_LT(Errors::rms(e.ball_mm), 0.03);
  EXPECT_LT(Errors::rms(e.sigma), 0.05);
  EXPECT_LT(Errors::rms(e.angle_deg), 1.5);
}

TEST_F(TrackerAccuracy, ADropletCutByTheImageBorderIsFittedFromItsVisibleEdge) {
  std::uniform_real_distribution<double> along(-0.6, 0.6), sigma(1.0, 3.0), angle(-M_PI, M_PI), inside(0.3, 1.5);
  const Vec2 half = halfField(0.0);
  Errors e;
  for (int i = 0; i < 60; ++i) {
    // Each of the four borders in turn, the centre 0.3 .. 1.5 mm inside it: a third to half of
    // the droplet is out of view.
    const int side = i % 4;
    const double depth = inside(rng_);
    const double t = along(rng_);
    const Vec2 p = side == 0   ? Vec2(-half.x() + depth, t * half.y())
                   : side == 1 ? Vec2(half.x() - depth, t * half.y())
                   : side == 2 ? Vec2(t * half.x(), -half.y() + depth)
                               : Vec2(t * half.x(), half.y() - depth);
    const double a = angle(rng_);  // GCC's order: the last argument first
    const PlantState truth = pose(p, sigma(rng_), a);
    tracker_.reset();
    const Observation& seen = see(truth);
    record(truth, seen, e);
    EXPECT_LT(seen.confidence, 0.98);  // some of it is out of view
  }
  report("cut by the border", e);
  EXPECT_LT(Errors::rms(e.centre_mm), 0.03);
  EXPECT_LT(Errors::max(e.centre_mm), 0.1);
  EXPECT_LT(Errors::rms(e.sigma), 0.05);
}

TEST_F(TrackerAccuracy, AWholeDropletJustInsideTheBorderIsMeasuredByItsMoments) {
  const Vec2 half = halfField(0.0);
  Errors e;
  for (double sigma : {1.0, 2.0, 3.0}) {
    const double a = rig_.droplet.footprint_radius_m / kMm * std::sqrt(sigma);
    // Long axis along the border's normal, the tip 0.15 mm (≈ 1.4 px) from the border.
    for (const auto& [p, angle] :
         {std::pair{Vec2(half.x() - a - 0.15, 3.0), 0.0}, std::pair{Vec2(-2.0, -half.y() + a + 0.15), M_PI / 2}}) {
      const PlantState truth = pose(p, sigma, angle);
      tracker_.reset();
      const Observation& seen = see(truth);
      record(truth, seen, e);
      EXPECT_GT(seen.confidence, 0.95);
    }
  }
  report("just inside the border", e);
  EXPECT_LT(Errors::max(e.centre_mm), 0.03);
}

TEST_F(TrackerAccuracy, SubPixelMotionMovesTheTrackedCentreByAsMuch) {
  const double px = rig_.camera.mm_per_px * kMm;
  const PlantState start = pose(Vec2(1.234, -2.345), 2.0, 0.3);
  // Tenths of a pixel along x (and half that along y): the tracked shift against the true one.
  std::vector<double> shift, tracked;
  for (int k = 0; k <= 10; ++k) {
    PlantState moved = start;
    moved.droplet_position += Vec2(0.1, -0.05) * k * px;
    const Observation& seen = see(moved);
    shift.push_back(0.1 * k);
    tracked.push_back((seen.droplet_position.x() - start.droplet_position.x()) / px);
    EXPECT_LT((seen.droplet_position - moved.droplet_position).norm() / px, 0.04) << k;
  }
  double mean_s = 0.0, mean_t = 0.0;
  for (std::size_t i = 0; i < shift.size(); ++i) {
    mean_s += shift[i] / shift.size();
    mean_t += tracked[i] / shift.size();
  }
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t i = 0; i < shift.size(); ++i) {
    sxy += (shift[i] - mean_s) * (tracked[i] - mean_t);
    sxx += (shift[i] - mean_s) * (shift[i] - mean_s);
  }
  EXPECT_NEAR(sxy / sxx, 1.0, 0.03);
}

TEST_F(TrackerAccuracy, FollowsAMovingDropletAndBallFrameToFrame) {
  Errors e;
  for (int k = 0; k < 150; ++k) {
    // 10 mm/s, faster than the rig drives it: 1.8 px per frame.
    const double phase = 0.1 * 0.02 * k / 0.01;
    PlantState truth = pose(10.0 * Vec2(std::cos(phase), std::sin(phase)), 1.0 + 0.01 * k, phase + M_PI / 2);
    truth.t_s = 0.02 * k;
    truth.has_ball = true;
    truth.ball_position = touchingBall(truth, rig_, 0.0, 0.01 * kMm);
    record(truth, see(truth), e);
  }
  report("moving", e);
  EXPECT_LT(Errors::rms(e.centre_mm), 0.03);
  EXPECT_LT(Errors::rms(e.ball_mm), 0.03);
}

TEST_F(TrackerAccuracy, ALostDropletIsFlaggedAndFoundAgainElsewhere) {
  const PlantState here = pose(Vec2(-8.0, 5.0), 1.5, 0.2);
  EXPECT_FALSE(see(here).lost);
  // Out of view: nothing is drawn.
  const PlantState gone = pose(Vec2(500.0, 500.0), 1.5, 0.2);
  for (int k = 0; k < 3; ++k) {
    const Observation& seen = see(gone);
    EXPECT_TRUE(seen.lost);
    EXPECT_FALSE(seen.ball_found);
  }
  const PlantState there = pose(Vec2(15.0, -12.0), 2.5, -1.0);
  const Observation& seen = see(there);
  ASSERT_FALSE(seen.lost);
  EXPECT_LT((seen.droplet_position - there.droplet_position).norm(), 0.03 * kMm);
  EXPECT_GT(seen.confidence, 0.95);
}

TEST_F(TrackerAccuracy, RejectsAFrameOfTheWrongSizeOrType) {
  EXPECT_THROW(tracker_.track(cv::Mat(100, 100, CV_8UC3, cv::Scalar::all(200)), 0.0), std::invalid_argument);
  EXPECT_THROW(tracker_.track(cv::Mat(rig_.camera.height_px, rig_.camera.width_px, CV_8UC1), 0.0),
               std::invalid_argument);
}

TEST(TrackerSettingsTest, RejectsSettingsThatCannotWork) {
  const Rig rig = loadRig("paper");
  estimation::TrackerSettings s;
  s.core_depth_px = 0;
  EXPECT_THROW(Tracker(rig, s), std::invalid_argument);
  s = estimation::TrackerSettings{};
  s.acquisition_block_px = 0;
  EXPECT_THROW(Tracker(rig, s), std::invalid_argument);
  s = estimation::TrackerSettings{};
  s.white_droplet_exclusion_px = -1.0;
  EXPECT_THROW(Tracker(rig, s), std::invalid_argument);
}

}  // namespace
}  // namespace ferro::sim
