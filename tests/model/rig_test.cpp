// The rig file: the built-in paper rig, and bad rig files rejected with file, key and expectation.

#include <cstdio>
#include <fstream>
#include <regex>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "ferro/model/config_error.hpp"
#include "ferro/model/rig.hpp"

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
}

INSTANTIATE_TEST_SUITE_P(
    Rig, BadRigTest,
    ::testing::Values(
        BadRig{"max_current_a: 2.5", "max_current_a: 3.0", "coils.max_current_a", "supply_v / resistance_ohm"},
        BadRig{"max_current_a: 2.5", "max_current_a: lots", "coils.max_current_a", "expected a number"},
        BadRig{"angles_deg: [0, 72, 144, 216, 288]", "angles_deg: [0, 72, 144, 216]", "coils.angles_deg", "expected 5 angles"},
        BadRig{"volume_ml: 0.02", "volume_ml: -0.02", "droplet.volume_ml", "expected a number in"},
        BadRig{"susceptibility: 0.8", "susceptibilty: 0.8", "droplet.susceptibilty", "unknown key; did you mean 'susceptibility'?"},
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
        BadRig{"fps: 50", "fps: 50\n  fps: 60", "camera.fps", "given twice"}));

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
}

}  // namespace
}  // namespace ferro
