// The rig file: the built-in paper rig, and bad rig files rejected with file, key and expectation.

#include <cstdio>
#include <fstream>
#include <regex>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "ferro/model/config_error.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/model/rig_file.hpp"

namespace ferro {
namespace {

std::string paperText() { return builtinRigText("paper"); }

/// Writes `text` to a temporary rig file and returns its path. CTest runs each case in its own
/// process, in parallel: the process id keeps their files apart.
std::string writeRig(const std::string& text, const std::string& stem) {
  const std::string path = ::testing::TempDir() + stem + "_" + std::to_string(::getpid()) + ".yaml";
  std::ofstream(path) << text;
  return path;
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return text.replace(pos, from.size(), to);
}

TEST(RigTest, BuiltInPaperRigHasThePaperNumbers) {
  const Rig rig = loadRig("paper");
  EXPECT_EQ(rig.name, "paper");
  EXPECT_DOUBLE_EQ(rig.coils.max_current_a, 2.5);
  EXPECT_DOUBLE_EQ(rig.coils.resistance_ohm, 8.0);
  EXPECT_DOUBLE_EQ(rig.coils.supply_v, 20.0);
  EXPECT_DOUBLE_EQ(rig.maxPowerPerCoilW(), 50.0);
  EXPECT_NEAR(rig.coils.angle_rad[1], 72.0 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(rig.droplet.volume_m3, 2e-8, 1e-20);
  EXPECT_NEAR(rig.droplet.massKg(), 2.4e-5, 1e-9);
  EXPECT_DOUBLE_EQ(rig.droplet.susceptibility, 0.8);
  EXPECT_NEAR(rig.droplet.saturation_field_t, 0.045, 1e-12);
  EXPECT_NEAR(rig.cycle_s, 0.02, 1e-12);
  EXPECT_EQ(rig.camera.width_px, 512);
  EXPECT_EQ(rig.camera.height_px, 384);
  // m / k_d is of the order of the cycle (10-25 ms): the reason the dynamics integrate the drag
  // exactly instead of by explicit Euler at the cycle.
  const double tau = rig.droplet.massKg() / rig.droplet.drag_n_s_per_m;
  EXPECT_GT(tau, 0.010);
  EXPECT_LT(tau, 0.025);
}

TEST(RigTest, TheFileInConfigIsTheBuiltInRig) {
  const Rig from_file = loadRig(std::string(FERRO_SOURCE_DIR) + "/config/rig-paper.yaml");
  const Rig builtin = loadRig("paper");
  EXPECT_DOUBLE_EQ(from_file.droplet.drag_n_s_per_m, builtin.droplet.drag_n_s_per_m);
  EXPECT_DOUBLE_EQ(from_file.coils.centre_field_t, builtin.coils.centre_field_t);
}

struct BadRig {
  std::string from, to, key, expected;
};

class BadRigTest : public ::testing::TestWithParam<BadRig> {};

TEST_P(BadRigTest, IsRejectedNamingFileAndKey) {
  const BadRig& bad = GetParam();
  const std::string path = writeRig(replace(paperText(), bad.from, bad.to), "bad_rig");
  try {
    loadRig(path);
    FAIL() << "accepted a rig with " << bad.to;
  } catch (const ConfigError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_EQ(e.key(), bad.key) << message;
    EXPECT_NE(message.find(bad.expected), std::string::npos) << message;
  }
  std::remove(path.c_str());
}

INSTANTIATE_TEST_SUITE_P(
    Rig, BadRigTest,
    ::testing::Values(
        BadRig{"max_current_a: 2.5", "max_current_a: 3.0", "coils.max_current_a", "supply_v / resistance_ohm"},
        BadRig{"max_current_a: 2.5", "max_current_a: lots", "coils.max_current_a", "expected a number"},
        BadRig{"angles_deg: [0, 72, 144, 216, 288]", "angles_deg: [0, 72, 144, 216]", "coils.angles_deg",
               "expected 5 angles"},
        BadRig{"volume_ml: 0.02", "volume_ml: -0.02", "droplet.volume_ml", "expected a number in"},
        BadRig{"susceptibility: 0.8", "susceptibilty: 0.8", "droplet.susceptibilty",
               "unknown key; did you mean 'susceptibility'?"},
        BadRig{"fps: 50", "fps: 50\n  exposure_ms: 3", "camera.exposure_ms", "unknown key"},
        BadRig{"width_px: 512", "width_px: 512.5", "camera.width_px", "whole number"},
        BadRig{"centre_px: [256, 192]", "centre_px: [256]", "camera.centre_px", "pair"},
        BadRig{"dish_diameter_mm: 70", "dish_diameter_mm: 140", "workspace.dish_diameter_mm", "inside the coils"},
        BadRig{"cycle_ms: 20", "cycle_ms: .nan", "control.cycle_ms", "expected a number"},
        // Issue 18: accepted before.
        BadRig{"angles_deg: [0, 72, 144, 216, 288]", "angles_deg: [0, 0, 0, 0, 0]", "coils.angles_deg",
               "coils 1 and 2 sit at the same angle"},
        BadRig{"angles_deg: [0, 72, 144, 216, 288]", "angles_deg: [0.5, 72, 144, 216, 360]", "coils.angles_deg",
               "coils 1 and 5 sit at the same angle"},
        BadRig{"width_px: 512", "width_px: 16384", "camera.height_px", "expected at most 4194304 pixels"},
        BadRig{"fps: 50", "fps: 50\n  fps: 60", "camera.fps", "given twice"},
        // Issue 13: the camera's pose and lens, the tracker's thresholds.
        BadRig{"centre_px: [256, 192]", "centre_px: [256, 192]\n  rotation_deg: 270", "camera.rotation_deg",
               "expected a number in [-180, 180]"},
        BadRig{
            "centre_px: [256, 192]",
            "centre_px: [256, 192]\n  lens: {focal_px: [800, 800], principal_px: [256, 192], distortion: [-0.2, 0.1]}",
            "camera.lens.distortion", "expected the five coefficients k1, k2, p1, p2, k3, got 2"},
        BadRig{
            "centre_px: [256, 192]",
            "centre_px: [256, 192]\n  lens: {focal_px: [800, 800], principal_px: [256, 192], distortion: [-6, 5, 0, 0, 0]}",
            "camera.lens.distortion", "fold the image over"},
        BadRig{
            "centre_px: [256, 192]",
            "centre_px: [256, 192]\n  lens: {focal_px: [0, 800], principal_px: [256, 192], distortion: [0, 0, 0, 0, 0]}",
            "camera.lens.focal_px[0]", "expected a number in [51.2, 51200]"},
        BadRig{"control:", "tracker: {droplet_contrast_threshold: 1.5}\ncontrol:", "tracker.droplet_contrast_threshold",
               "expected a number in [0.001, 0.999]"},
        BadRig{"control:", "tracker: {ball_colour: purple}\ncontrol:", "tracker.ball_colour",
               "expected one of blue | green | red"},
        BadRig{"control:", "tracker: {max_area_fraction: 0.9}\ncontrol:", "tracker.max_area_fraction",
               "expected a number in"},
        BadRig{"control:", "tracker: {droplet_search_margin_mm: -1}\ncontrol:", "tracker.droplet_search_margin_mm",
               "expected a number in [0, 100]"},
        BadRig{"control:", "tracker: {contrast_threshold: 0.3}\ncontrol:", "tracker.contrast_threshold",
               "unknown key"}));

TEST(RigTest, WithoutTheNewCameraAndTrackerKeysTheModelIsTodays) {
  const Rig rig = loadRig("paper");
  EXPECT_EQ(rig.camera.rotation_rad, 0.0);
  EXPECT_FALSE(rig.camera.lens.distorts());
  const TrackerThresholds defaults;
  EXPECT_EQ(rig.tracker.droplet_channel, TrackerThresholds::Channel::kRed);
  EXPECT_EQ(rig.tracker.ball_colour, TrackerThresholds::Channel::kRed);
  EXPECT_EQ(rig.tracker.droplet_contrast_threshold, 0.45);
  EXPECT_EQ(rig.tracker.ball_threshold, 0.2);
  EXPECT_EQ(rig.tracker.blur_sigma_px, defaults.blur_sigma_px);
  EXPECT_EQ(rig.tracker.min_area_fraction, defaults.min_area_fraction);
}

TEST(RigTest, ReadsTheCamerasPoseLensAndTheTrackersThresholds) {
  std::string text =
      replace(paperText(), "centre_px: [256, 192]",
              "centre_px: [250.5, 190.25]\n  rotation_deg: -2.5\n"
              "  lens: {focal_px: [820, 818], principal_px: [259, 189.5], distortion: [-0.21, 0.12, 6e-4, -4e-4, 0]}");
  text = replace(text, "control:",
                 "tracker: {droplet_channel: blue, ball_colour: blue, ball_threshold: 0.3, blur_sigma_px: 1.2,\n"
                 "          droplet_search_margin_mm: 3}\ncontrol:");
  const Rig rig = parseRig(text, "lab rig");
  EXPECT_NEAR(rig.camera.rotation_rad, -2.5 * M_PI / 180.0, 1e-15);
  EXPECT_EQ(rig.camera.centre_px, Vec2(250.5, 190.25));
  EXPECT_EQ(rig.camera.lens.focal_px, Vec2(820, 818));
  EXPECT_EQ(rig.camera.lens.distortion[1], 0.12);
  EXPECT_TRUE(rig.camera.lens.distorts());
  EXPECT_EQ(rig.tracker.droplet_channel, TrackerThresholds::Channel::kBlue);
  EXPECT_EQ(rig.tracker.ball_colour, TrackerThresholds::Channel::kBlue);
  EXPECT_EQ(rig.tracker.ball_threshold, 0.3);
  EXPECT_EQ(rig.tracker.blur_sigma_px, 1.2);
  EXPECT_NEAR(rig.tracker.droplet_search_margin_m, 3e-3, 1e-15);
  EXPECT_EQ(rig.tracker.droplet_contrast_threshold, 0.45);
}

TEST(RigFileTest, AWrittenRigReadsBackAsTheSameRig) {
  Rig rig = loadRig("paper");
  rig.name = "lab \"east\"";
  rig.droplet.drag_n_s_per_m = 1.2345678901234e-3;
  rig.droplet.susceptibility = 1.0 / 3.0;
  rig.camera.rotation_rad = 0.0123;
  rig.camera.width_px = 1280;
  rig.camera.height_px = 960;
  rig.camera.lens.focal_px = Vec2(1500.5, 1499.25);
  rig.camera.lens.principal_px = Vec2(641.0, 479.5);
  rig.camera.lens.distortion = {-0.1, 0.05, 1e-4, -2e-4, 0.01};
  rig.tracker.ball_colour = TrackerThresholds::Channel::kGreen;
  rig.tracker.ball_threshold = 0.15;
  const std::string path = writeRig(rigText(rig, {"written by a test"}, ::testing::TempDir()), "written_rig");
  const Rig back = loadRig(path);
  std::remove(path.c_str());
  const auto close = [](double a, double b) { return std::abs(a - b) <= 1e-14 * std::max(std::abs(a), std::abs(b)); };
  EXPECT_EQ(back.name, rig.name);
  for (int i = 0; i < kNumCoils; ++i) EXPECT_TRUE(close(back.coils.angle_rad[i], rig.coils.angle_rad[i]));
  EXPECT_TRUE(close(back.droplet.drag_n_s_per_m, rig.droplet.drag_n_s_per_m));
  EXPECT_TRUE(close(back.droplet.susceptibility, rig.droplet.susceptibility));
  EXPECT_TRUE(close(back.droplet.volume_m3, rig.droplet.volume_m3));
  EXPECT_TRUE(close(back.deformation.sigma_per_t, rig.deformation.sigma_per_t));
  EXPECT_TRUE(close(back.camera.rotation_rad, rig.camera.rotation_rad));
  EXPECT_EQ(back.camera.width_px, 1280);
  for (std::size_t k = 0; k < 5; ++k) EXPECT_TRUE(close(back.camera.lens.distortion[k], rig.camera.lens.distortion[k]));
  EXPECT_EQ(back.camera.lens.focal_px, rig.camera.lens.focal_px);
  EXPECT_EQ(back.tracker.ball_colour, TrackerThresholds::Channel::kGreen);
  EXPECT_EQ(back.tracker.ball_threshold, 0.15);
  EXPECT_TRUE(close(back.cycle_s, rig.cycle_s));
  EXPECT_TRUE(close(back.dish_diameter_m, rig.dish_diameter_m));
  EXPECT_EQ(back.field_map.kind, FieldMapSettings::Kind::kAnalytic);
}

TEST(RigTest, MissingFileAndBrokenYamlAreClearErrors) {
  try {
    loadRig("/nonexistent/rig.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("no such rig file"), std::string::npos);
  }
  const std::string path = writeRig("coils: [1, 2\n", "broken_rig");
  try {
    loadRig(path);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("not valid YAML"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

// Found by scenario_fuzz: a name longer than the file system allows made std::filesystem throw
// its own error past the parser, which ended the program.
TEST(RigTest, ANameLongerThanTheFileSystemAllowsIsNoRigFileAndNoFieldMapFile) {
  const std::string too_long(5000, 'r');
  try {
    loadRig(too_long);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("no such rig file"), std::string::npos) << e.what();
    EXPECT_LT(std::string(e.what()).size(), 400u) << "the name is cut in the message";
  }
  const std::string path = writeRig(
      replace(paperText(), "field_map: {kind: analytic}", "field_map: {kind: calibrated, file: " + too_long + "}"),
      "long_field_map_rig");
  try {
    loadRig(path);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("expected a field map file"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

}  // namespace
}  // namespace ferro
