// Camera registration on synthetic chessboard images rendered with a known lens and pose: the
// dish plane's scale, rotation and centre recovered within 0.2 %, 0.1° and 0.2 px (issue 13),
// the lens within a fraction of a pixel over the image; and the patterns and views refused.

#include "ferro/estimation/camera_calibration.hpp"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "ferro/estimation/camera_model.hpp"
#include "ferro/model/input_error.hpp"
#include "ferro/model/rig.hpp"
#include "support/pattern_images.hpp"

namespace ferro::estimation {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr int kWidth = 512;
constexpr int kHeight = 384;

struct Truth {
  double mm_per_px, rotation_rad;
  Vec2 centre_px;
};

/// The registration's views rendered (the plane view first) and what the plane view's pose is.
std::vector<CalibrationImage> views(double turn, const Vec2& offset_m, Truth& truth) {
  const LensSettings lens = testing::typicalLens();
  std::vector<CalibrationImage> images;
  int seed = 1;
  for (const testing::ChessboardView& v : testing::registrationViews(turn, offset_m)) {
    images.push_back({images.empty() ? "plane.png" : "view" + std::to_string(seed) + ".png",
                      testing::renderChessboard(v, lens, kWidth, kHeight, seed)});
    ++seed;
  }
  // The board's rows (its x axis) run along the world's x; the image turn α is the world's -α.
  const double z = testing::registrationViews(turn, offset_m).front().translation.z();
  truth.rotation_rad = -turn;
  truth.mm_per_px = 1e3 * z / std::sqrt(lens.focal_px.x() * lens.focal_px.y());
  truth.centre_px = lens.principal_px + Vec2(lens.focal_px.x() * offset_m.x(), lens.focal_px.y() * offset_m.y()) / z;
  return images;
}

CalibrationPattern board() { return parseCalibrationPattern("chessboard:9x6:4"); }

/// The largest distance between where two camera models image the same point of the dish plane,
/// over the points that land in the image.
double modelDistancePx(const CameraModel& fitted, const CameraModel& truth) {
  double worst = 0.0;
  for (int y = 0; y < kHeight; y += 8) {
    for (int x = 0; x < kWidth; x += 8) {
      const Vec2 world = truth.toWorld(Vec2(x, y));
      worst = std::max(worst, (fitted.toPixel(world) - Vec2(x, y)).norm());
    }
  }
  return worst;
}

TEST(CameraCalibrationTest, RecoversTheDishPlanesScaleRotationAndCentreAndTheLens) {
  for (const auto& [turn_deg, offset] : {std::pair{2.3, Vec2(0.6e-3, -0.4e-3)}, std::pair{-31.0, Vec2(-1.2e-3, 0.8e-3)},
                                         std::pair{178.0, Vec2(0.0, 0.0)}}) {
    Truth truth{};
    const std::vector<CalibrationImage> images = views(turn_deg * kDeg, offset, truth);
    CameraSettings base = loadRig("paper").camera;
    base.fps = 60.0;
    const CameraCalibration result = calibrateCamera(images, 0, board(), base);
    const CameraSettings& c = result.camera;
    const double scale_error = c.mm_per_px / truth.mm_per_px - 1.0;
    // The grid looks the same after a half turn: the rotation is known modulo 180°.
    const double rotation_error = std::remainder(c.rotation_rad - truth.rotation_rad, M_PI);
    const double centre_error = (c.centre_px - truth.centre_px).norm();
    // The registered camera images the dish plane where the true one does, lens and all. The
    // truth's rotation is taken modulo the board's half turn, as the registration reads it.
    CameraSettings true_camera = c;
    true_camera.mm_per_px = truth.mm_per_px;
    true_camera.rotation_rad = std::remainder(truth.rotation_rad, M_PI);
    true_camera.centre_px = truth.centre_px;
    true_camera.lens = testing::typicalLens();
    const double model_error = modelDistancePx(CameraModel(c), CameraModel(true_camera));
    std::printf(
        "turn %+.1f deg: scale %+.4f %%, rotation %+.4f deg, centre %.4f px; dish plane imaged within %.3f px over "
        "the image; reprojection %.3f px, plane residual %.3f px, tilt %.3f deg (%zu views)\n",
        turn_deg, 100 * scale_error, rotation_error / kDeg, centre_error, model_error, result.reprojection_rms_px,
        result.plane_residual_rms_px, result.plane_tilt_rad / kDeg, result.used.size());
    EXPECT_EQ(result.used.size(), images.size());
    EXPECT_LT(std::abs(scale_error), 0.002);
    EXPECT_LT(std::abs(rotation_error), 0.1 * kDeg);
    EXPECT_LT(centre_error, 0.2);
    EXPECT_LT(model_error, 0.5);
    EXPECT_LT(result.plane_tilt_rad, 0.3 * kDeg);
    EXPECT_EQ(c.width_px, kWidth);
    EXPECT_EQ(c.height_px, kHeight);
    EXPECT_EQ(c.fps, 60.0);
    EXPECT_TRUE(c.lens.distorts());
  }
}

TEST(CameraCalibrationTest, ATiltedPlaneViewShowsAsTiltAndResidual) {
  Truth truth{};
  std::vector<CalibrationImage> images = views(0.0, Vec2::Zero(), truth);
  testing::ChessboardView tilted;
  tilted.rotation = testing::viewRotation(4.0 * kDeg, 0.0, 0.0);
  images[0].image = testing::renderChessboard(tilted, testing::typicalLens(), kWidth, kHeight, 9);
  const CameraCalibration result = calibrateCamera(images, 0, board(), loadRig("paper").camera);
  std::printf("plane view tilted 4 deg: tilt %.2f deg, similarity residual rms %.3f max %.3f px\n",
              result.plane_tilt_rad / kDeg, result.plane_residual_rms_px, result.plane_residual_max_px);
  EXPECT_NEAR(result.plane_tilt_rad, 4.0 * kDeg, 0.2 * kDeg);
  EXPECT_GT(result.plane_residual_max_px, 0.3);
}

TEST(CameraCalibrationTest, PatternsAreParsedAndBadOnesRefused) {
  const CalibrationPattern p = parseCalibrationPattern("circles:7x5:2.5");
  EXPECT_EQ(p.kind, CalibrationPattern::Kind::kCircleGrid);
  EXPECT_EQ(p.columns, 7);
  EXPECT_EQ(p.rows, 5);
  EXPECT_DOUBLE_EQ(p.pitch_m, 2.5e-3);
  for (const char* bad : {"chessboard:9x6", "chessboard:9:6:4", "checkers:9x6:4", "chessboard:1x6:4",
                          "chessboard:9x6:0", "chessboard:9x6:-4", "chessboard:9x6:nan"}) {
    EXPECT_THROW(parseCalibrationPattern(bad), InputError) << bad;
  }
}

TEST(CameraCalibrationTest, ViewsThatCannotBeUsedAreRefusedByName) {
  Truth truth{};
  std::vector<CalibrationImage> images = views(0.0, Vec2::Zero(), truth);
  const CameraSettings base = loadRig("paper").camera;
  // A plane view without the pattern.
  std::vector<CalibrationImage> blank = images;
  blank[0].image = cv::Mat(kHeight, kWidth, CV_8U, cv::Scalar(128));
  try {
    calibrateCamera(blank, 0, board(), base);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("plane.png: the plane view shows no 9x6 pattern"), std::string::npos)
        << e.what();
  }
  // A view of another size.
  std::vector<CalibrationImage> mixed = images;
  cv::resize(images[1].image, mixed[1].image, cv::Size(640, 480));
  EXPECT_THROW(calibrateCamera(mixed, 0, board(), base), InputError);
  // Too few views show the pattern; one without it is named as rejected when enough remain.
  std::vector<CalibrationImage> few(images.begin(), images.begin() + 2);
  EXPECT_THROW(calibrateCamera(few, 0, board(), base), InputError);
  images[3].image = cv::Mat(kHeight, kWidth, CV_8U, cv::Scalar(128));
  const CameraCalibration result = calibrateCamera(images, 0, board(), base);
  ASSERT_EQ(result.rejected.size(), 1u);
  EXPECT_EQ(result.rejected[0], images[3].name);
}

}  // namespace
}  // namespace ferro::estimation
