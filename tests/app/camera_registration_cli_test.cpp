// `ferro calibrate-camera`: chessboard images rendered with a known lens and pose, written as
// PNG files, registered through the program into a rig file the tracker then runs on; bad
// patterns, images and plane views exit 2 with nothing written.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "ferro/estimation/tracker.hpp"
#include "ferro/model/rig.hpp"
#include "support/pattern_images.hpp"
#include "test_support.hpp"

namespace ferro::app {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = M_PI / 180.0;

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

class CameraRegistrationCliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // CTest runs every test in a process of its own, in parallel: one directory per process.
    dir_ = new fs::path(testing::freshDir("camera_registration_" + std::to_string(::getpid())));
    images_ = new std::string;
    int seed = 1;
    for (const ferro::testing::ChessboardView& v : ferro::testing::registrationViews(kTurn, Vec2::Zero())) {
      const fs::path file = *dir_ / ("view" + std::to_string(seed) + ".png");
      cv::imwrite(file.string(), ferro::testing::renderChessboard(v, ferro::testing::typicalLens(), 512, 384, seed));
      *images_ += " " + file.string();
      ++seed;
    }
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete images_;
  }
  static constexpr double kTurn = 3.0 * kDeg;
  static fs::path* dir_;
  /// The images, space-separated, the plane view first.
  static std::string* images_;
};
fs::path* CameraRegistrationCliTest::dir_ = nullptr;
std::string* CameraRegistrationCliTest::images_ = nullptr;

TEST_F(CameraRegistrationCliTest, WritesTheRigsCameraSectionAndTheTrackerRunsOnIt) {
  const std::string rig_file = (*dir_ / "rig-camera.yaml").string();
  const std::string report = (*dir_ / "camera.json").string();
  const auto r = testing::runFerro("calibrate-camera" + *images_ + " --pattern chessboard:9x6:4 --out " + rig_file +
                                   " --report " + report);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(contains(r.output, "found in 15 of 15 images")) << r.output;
  const Rig rig = loadRig(rig_file);
  const LensSettings lens = ferro::testing::typicalLens();
  // The plane view lies flat at 90 mm, centred on the optical axis.
  EXPECT_NEAR(rig.camera.mm_per_px / (90.0 / std::sqrt(lens.focal_px.x() * lens.focal_px.y())), 1.0, 0.002);
  EXPECT_NEAR(rig.camera.rotation_rad, -kTurn, 0.1 * kDeg);
  EXPECT_LT((rig.camera.centre_px - lens.principal_px).norm(), 0.2);
  EXPECT_TRUE(rig.camera.lens.distorts());
  EXPECT_EQ(rig.camera.width_px, 512);
  // The rest is the paper rig's, and the tracker takes the camera.
  EXPECT_EQ(rig.droplet.drag_n_s_per_m, loadRig("paper").droplet.drag_n_s_per_m);
  EXPECT_NO_THROW(estimation::Tracker{rig});
  std::ifstream in(report);
  const nlohmann::json json = nlohmann::json::parse(in);
  for (const char* key : {"mm_per_px", "rotation_deg", "centre_px", "focal_px", "principal_px", "distortion",
                          "reprojection_rms_px", "plane_residual_rms_px", "plane_tilt_deg", "used", "rejected"}) {
    EXPECT_TRUE(json.contains(key)) << key;
  }
}

TEST_F(CameraRegistrationCliTest, BadPatternsImagesAndPlaneViewsExitTwo) {
  const std::string out = (*dir_ / "never.yaml").string();
  const std::string blank = (*dir_ / "blank.png").string();
  cv::imwrite(blank, cv::Mat(384, 512, CV_8U, cv::Scalar(128)));
  const std::string not_image = testing::writeFile(*dir_ / "notes.png", "not an image");
  const std::string huge = (*dir_ / "huge.png").string();
  cv::imwrite(huge, cv::Mat(2100, 2100, CV_8U, cv::Scalar(128)));
  std::string too_many;
  for (int i = 0; i < 101; ++i) too_many += " " + blank;
  struct Case {
    std::string args, expected;
  };
  for (const Case& c :
       {Case{*images_ + " --pattern chessboard:9x6", "expected chessboard:COLSxROWS:SQUARE_MM"},
        Case{*images_ + " --pattern chessboard:9x6:0", "the square size must lie in"},
        Case{*images_ + " /nonexistent/view.png --pattern chessboard:9x6:4",
             "/nonexistent/view.png: no such image file"},
        Case{*images_ + " " + not_image + " --pattern chessboard:9x6:4", "notes.png: cannot read this as an image"},
        Case{*images_ + " --plane " + blank + " --pattern chessboard:9x6:4",
             "blank.png: the plane view shows no 9x6 pattern"},
        Case{*images_ + " " + huge + " --pattern chessboard:9x6:4", "huge.png: is 2100x2100, more than the"},
        Case{too_many + " --pattern chessboard:9x6:4", "101 images: expected at most 100"},
        Case{*images_ + " --pattern chessboard:9x6:4 --report " + (*dir_ / "view15.png").string(),
             "is the image it would be made from"},
        Case{*images_ + " --pattern chessboard:9x6:4 --rig /nonexistent/rig.yaml", "/nonexistent/rig.yaml"}}) {
    const auto r = testing::runFerro("calibrate-camera" + c.args + " --out " + out);
    EXPECT_EQ(r.exit_code, 2) << c.args << ": " << r.output;
    EXPECT_TRUE(contains(r.output, c.expected)) << c.args << ": " << r.output;
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST(CameraRegistrationSimTest, TheSimulatedRigRunsThroughAnotherCameraWithALens) {
  // A 1024 x 768 camera at half the paper's scale, turned and seen through a barrel lens: the
  // renderer draws through it, the tracker undoes it, the loop closes on it.
  const fs::path dir = testing::freshDir("camera_registration_sim");
  std::string rig = builtinRigText("paper");
  const auto replace = [&](const std::string& from, const std::string& to) {
    const auto at = rig.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    rig.replace(at, from.size(), to);
  };
  replace("name: paper", "name: lab");
  replace("width_px: 512", "width_px: 1024");
  replace("height_px: 384", "height_px: 768");
  replace("mm_per_px: 0.11", "mm_per_px: 0.055");
  replace("centre_px: [256, 192]",
          "centre_px: [509.5, 387.25]\n  rotation_deg: -4\n"
          "  lens: {focal_px: [1640, 1639], principal_px: [518, 379], distortion: [-0.21, 0.12, 6e-4, -4e-4, 0]}");
  testing::writeFile(dir / "lab.yaml", rig);
  std::ifstream in(testing::writeShortCircle(dir, "lab-camera", 3.0));
  std::stringstream text;
  text << in.rdbuf();
  in.close();
  testing::writeFile(dir / "s.yaml", text.str() + "rig: " + (dir / "lab.yaml").string() + "\n");
  const auto r =
      testing::runFerro("sim " + (dir / "s.yaml").string() + " --controller pid --out " + (dir / "run").string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream summary_file(dir / "run" / "summary.json");
  const nlohmann::json summary = nlohmann::json::parse(summary_file);
  EXPECT_EQ(summary["tracker_lost_cycles"], 0);
  EXPECT_LT(summary["droplet_error_mm"]["rms"].get<double>(), 1.0);
}

TEST(CameraRegistrationHelpTest, HelpListsTheOptions) {
  const auto r = testing::runFerro("calibrate-camera --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* option : {"--pattern", "--out", "--rig", "--plane", "--fit-k3", "--report"}) {
    EXPECT_TRUE(contains(r.output, option)) << option;
  }
}

}  // namespace
}  // namespace ferro::app
