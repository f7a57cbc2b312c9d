// The tracker through other cameras than the paper's: the dish plane turned in the image, a lens
// that distorts, other resolutions; and the rig file's tracker section tuning it to another
// ball colour and to a droplet of less contrast. The renderer draws through the same camera
// model, so each case is scored against the renderer's ground truth.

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

struct Score {
  double centre_rms_mm = 0.0;
  double centre_max_mm = 0.0;
  double sigma_rms = 0.0;
  double angle_rms_deg = 0.0;
  int lost = 0;
};

/// A barrel lens of the strength of a cheap C-mount lens on this sensor: ≈ 4 % at the corners,
/// about 8 px at a 512-px-wide image's corner.
LensSettings barrelLens(const CameraSettings& camera) {
  LensSettings lens;
  const double size = camera.width_px;
  lens.focal_px = Vec2(1.6 * size, 1.6 * size * 0.998);
  lens.principal_px = Vec2(0.5 * camera.width_px + 0.01 * size, 0.5 * camera.height_px - 0.005 * size);
  lens.distortion = {-0.21, 0.12, 6e-4, -4e-4, 0.0};
  return lens;
}

/// Renders `n` random whole droplets (σ 1..3, any axis) anywhere in view through `rig`'s camera
/// and scores the tracker on them; every pose is a new track.
Score scoreRandomPoses(const Rig& rig, int n, std::uint64_t seed, const SimCameraSettings& look = SimCameraSettings{}) {
  SimCamera camera(rig, look);
  estimation::Tracker tracker(rig);
  const estimation::CameraModel& model = tracker.camera();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0), sigma(1.0, 3.0), angle(-M_PI, M_PI);
  // The longest droplet (σ 3) reaches √3 R0 from its centre; keep it 0.3 mm clear of the border.
  const double reach_px = (std::sqrt(3.0) * rig.droplet.footprint_radius_m + 0.3 * kMm) / model.metresPerPixel() + 8.0;
  Score score;
  std::vector<double> centre, sig, ang;
  cv::Mat frame;
  while (static_cast<int>(centre.size()) + score.lost < n) {
    const double v = unit(rng);
    const double u = unit(rng);
    const Vec2 pixel(reach_px + u * (model.width() - 2 * reach_px), reach_px + v * (model.height() - 2 * reach_px));
    PlantState truth;
    truth.droplet_position = model.toWorld(pixel);
    // Inside the dish only: the renderer draws its wall in the corners of some views.
    if (truth.droplet_position.norm() + 3.0 * rig.droplet.footprint_radius_m > 0.5 * rig.dish_diameter_m) continue;
    truth.droplet_sigma = sigma(rng);
    const double a = angle(rng);
    truth.droplet_axis = Vec2(std::cos(a), std::sin(a));
    camera.render(truth, frame);
    tracker.reset();
    const estimation::Observation& seen = tracker.track(frame, 0.0);
    if (seen.lost) {
      ++score.lost;
      continue;
    }
    const double e = (seen.droplet_position - truth.droplet_position).norm() / kMm;
    centre.push_back(e);
    score.centre_max_mm = std::max(score.centre_max_mm, e);
    sig.push_back(seen.droplet_sigma - truth.droplet_sigma);
    if (truth.droplet_sigma >= 1.3) {
      ang.push_back(axialAngleDifference(std::atan2(seen.droplet_axis.y(), seen.droplet_axis.x()), a) / kDeg);
    }
  }
  const auto rms = [](const std::vector<double>& v) {
    double s = 0.0;
    for (double x : v) s += x * x;
    return v.empty() ? 0.0 : std::sqrt(s / static_cast<double>(v.size()));
  };
  score.centre_rms_mm = rms(centre);
  score.sigma_rms = rms(sig);
  score.angle_rms_deg = rms(ang);
  return score;
}

void print(const char* what, const Score& s) {
  std::printf("%s: centre rms %.4f max %.4f mm; sigma rms %.4f; angle rms %.3f deg; lost %d\n", what, s.centre_rms_mm,
              s.centre_max_mm, s.sigma_rms, s.angle_rms_deg, s.lost);
}

TEST(TrackerCameraTest, ATurnedDishPlaneThroughADistortingLensIsTrackedAsWellAsThePapersCamera) {
  Rig rig = loadRig("paper");
  rig.camera.rotation_rad = 17.0 * kDeg;
  rig.camera.centre_px = Vec2(251.3, 196.8);
  rig.camera.lens = barrelLens(rig.camera);
  const Score s = scoreRandomPoses(rig, 120, 3);
  print("paper camera turned 17 deg, barrel lens", s);
  EXPECT_EQ(s.lost, 0);
  EXPECT_LT(s.centre_rms_mm, 0.003);
  EXPECT_LT(s.centre_max_mm, 0.01);
  EXPECT_LT(s.sigma_rms, 0.01);
  EXPECT_LT(s.angle_rms_deg, 0.1);
}

TEST(TrackerCameraTest, ALensTheTrackerIgnoredWouldCostTensOfMicrometres) {
  // The renderer draws through the lens; a tracker told of no lens is off by the distortion.
  Rig lens_rig = loadRig("paper");
  lens_rig.camera.lens = barrelLens(lens_rig.camera);
  SimCamera camera(lens_rig);
  estimation::Tracker blind(loadRig("paper"));
  estimation::Tracker knowing(lens_rig);
  PlantState truth;
  truth.droplet_position = Vec2(20e-3, 14e-3);
  cv::Mat frame;
  camera.render(truth, frame);
  const double blind_error = (blind.track(frame, 0.0).droplet_position - truth.droplet_position).norm();
  const double knowing_error = (knowing.track(frame, 0.0).droplet_position - truth.droplet_position).norm();
  std::printf("24 mm from the centre: tracker without the lens %.4f mm off, with it %.4f mm\n", blind_error / kMm,
              knowing_error / kMm);
  EXPECT_GT(blind_error, 0.1 * kMm);
  EXPECT_LT(knowing_error, 0.005 * kMm);
}

TEST(TrackerCameraTest, OtherResolutionsAreTrackedWithRegionsScaledToTheirPixels) {
  const Rig paper = loadRig("paper");
  // The paper's regions, from the footprint, σ_max and the search margins.
  EXPECT_EQ(estimation::Tracker(paper).dropletRegionHalfPx(), 64);
  EXPECT_EQ(estimation::Tracker(paper).ballRegionHalfPx(), 24);
  struct Camera {
    int width, height;
    double mm_per_px;
  };
  for (const Camera& c : {Camera{1024, 768, 0.055}, Camera{320, 240, 0.176}, Camera{1280, 720, 0.05}}) {
    Rig rig = paper;
    rig.camera.width_px = c.width;
    rig.camera.height_px = c.height;
    rig.camera.mm_per_px = c.mm_per_px;
    rig.camera.centre_px = Vec2(0.5 * c.width, 0.5 * c.height);
    const estimation::Tracker tracker(rig);
    EXPECT_EQ(tracker.dropletRegionHalfPx(), static_cast<int>(std::ceil(7.0 / c.mm_per_px)));
    const Score s = scoreRandomPoses(rig, 40, 5);
    char what[64];
    std::snprintf(what, sizeof what, "%dx%d at %.3f mm/px", c.width, c.height, c.mm_per_px);
    print(what, s);
    EXPECT_EQ(s.lost, 0) << what;
    // A quarter of the paper's 0.03 mm target scaled by the pixel: the error is a fraction of a pixel.
    EXPECT_LT(s.centre_rms_mm, 0.02 * c.mm_per_px) << what;
    EXPECT_LT(s.sigma_rms, 0.01) << what;
  }
}

TEST(TrackerCameraTest, TheRigsTrackerSectionFindsABlueBallAndAPaleDroplet) {
  Rig rig = loadRig("paper");
  SimCameraSettings look;
  look.ball = Reflectance(0.82, 0.14, 0.12);  // BGR: a blue ball, as bright as the floor in blue
  look.droplet = Reflectance(0.5, 0.5, 0.5);  // a thinned, paler ferrofluid: contrast ≈ 0.4
  PlantState truth;
  truth.droplet_position = Vec2(3e-3, -2e-3);
  truth.has_ball = true;
  truth.ball_position = Vec2(7e-3, -2e-3);
  cv::Mat frame;
  SimCamera(rig, look).render(truth, frame);

  // The defaults look for a red ball and a droplet darker than 45 %: neither is there.
  // track() returns a reference into the tracker's own workspace: the tracker must outlive it.
  estimation::Tracker defaults(rig);
  const estimation::Observation& untuned = defaults.track(frame, 0.0);
  EXPECT_TRUE(untuned.lost);
  EXPECT_FALSE(untuned.ball_found);

  rig.tracker = parseRig(builtinRigText("paper") +
                             "tracker: {droplet_channel: blue, ball_colour: blue, droplet_contrast_threshold: 0.2}\n",
                         "tuned rig")
                    .tracker;
  estimation::Tracker tuned(rig);
  const estimation::Observation& seen = tuned.track(frame, 0.0);
  ASSERT_FALSE(seen.lost);
  ASSERT_TRUE(seen.ball_found);
  EXPECT_LT((seen.droplet_position - truth.droplet_position).norm(), 0.005 * kMm);
  EXPECT_LT((seen.ball_position - truth.ball_position).norm(), 0.01 * kMm);
}

TEST(TrackerCameraTest, ThresholdsThatCannotWorkAreRefused) {
  Rig rig = loadRig("paper");
  rig.tracker.min_area_fraction = 1.5;
  EXPECT_THROW(estimation::Tracker{rig}, std::invalid_argument);
  rig = loadRig("paper");
  rig.tracker.droplet_contrast_threshold = 0.0;
  EXPECT_THROW(estimation::Tracker{rig}, std::invalid_argument);
}

}  // namespace
}  // namespace ferro::sim
