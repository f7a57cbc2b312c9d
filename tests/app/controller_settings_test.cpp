// The controller settings file: config/controllers.yaml states the defaults; bad keys are errors.

#include <string>

#include <gtest/gtest.h>

#include "ferro/app/controller_settings.hpp"
#include "ferro/model/config_error.hpp"

namespace ferro::app {
namespace {

TEST(ControllerSettingsTest, ShippedFileStatesTheDefaults) {
  const ControllerSettings file = loadControllerSettings(std::string(FERRO_SOURCE_DIR) + "/config/controllers.yaml");
  const mpc::PidTuning defaults;
  EXPECT_DOUBLE_EQ(file.pid.derivative_drag_ratio, defaults.derivative_drag_ratio);
  EXPECT_DOUBLE_EQ(file.pid.bandwidth_rad_s, defaults.bandwidth_rad_s);
  EXPECT_DOUBLE_EQ(file.pid.integral_corner_rad_s, defaults.integral_corner_rad_s);
  EXPECT_DOUBLE_EQ(file.pid.integral_limit_n, defaults.integral_limit_n);
  EXPECT_DOUBLE_EQ(file.pid.free_field_t, defaults.free_field_t);
  EXPECT_EQ(file.pid.saturation, defaults.saturation);
}

TEST(ControllerSettingsTest, AbsentKeysKeepDefaultsAndGivenOnesApply) {
  const ControllerSettings s = parseControllerSettings("pid: {bandwidth_rad_s: 2.5, saturation: clip}", "s.yaml");
  EXPECT_DOUBLE_EQ(s.pid.bandwidth_rad_s, 2.5);
  EXPECT_EQ(s.pid.saturation, mpc::SaturationPolicy::kClip);
  EXPECT_DOUBLE_EQ(s.pid.integral_corner_rad_s, mpc::PidTuning{}.integral_corner_rad_s);
}

TEST(ControllerSettingsTest, BadKeysAreErrorsNamingTheKey) {
  const std::pair<std::string, std::string> cases[] = {
      {"pid: {bandwith_rad_s: 2}", "pid.bandwith_rad_s"},
      {"pid: {saturation: squash}", "pid.saturation"},
      {"pid: {free_field_mt: -1}", "pid.free_field_mt"},
      {"nmcp: {}", "nmcp"},
  };
  for (const auto& [text, key] : cases) {
    try {
      parseControllerSettings(text, "s.yaml");
      FAIL() << text;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.key(), key) << e.what();
    }
  }
}

}  // namespace
}  // namespace ferro::app
