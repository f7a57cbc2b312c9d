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

  const mpc::NmpcSettings n;
  EXPECT_EQ(file.nmpc.steps_s.size(), n.steps_s.size());
  for (std::size_t i = 0; i < n.steps_s.size(); ++i) EXPECT_DOUBLE_EQ(file.nmpc.steps_s[i], n.steps_s[i]);
  const mpc::NmpcWeights& w = file.nmpc.weights;
  EXPECT_DOUBLE_EQ(w.position_per_mm2, n.weights.position_per_mm2);
  EXPECT_DOUBLE_EQ(w.velocity_per_mm2_s2, n.weights.velocity_per_mm2_s2);
  EXPECT_DOUBLE_EQ(w.terminal_position_per_mm2, n.weights.terminal_position_per_mm2);
  EXPECT_DOUBLE_EQ(w.axis, n.weights.axis);
  EXPECT_DOUBLE_EQ(w.field_magnitude_per_mt2, n.weights.field_magnitude_per_mt2);
  EXPECT_DOUBLE_EQ(w.power_per_w, n.weights.power_per_w);
  EXPECT_DOUBLE_EQ(w.current_rate_per_a2, n.weights.current_rate_per_a2);
  EXPECT_DOUBLE_EQ(file.nmpc.time_budget_s, n.time_budget_s);
  EXPECT_DOUBLE_EQ(file.nmpc.cold_time_budget_s, n.cold_time_budget_s);
  EXPECT_EQ(file.nmpc.max_iterations, n.max_iterations);
  EXPECT_EQ(file.nmpc.max_iterations_cold, n.max_iterations_cold);
  EXPECT_DOUBLE_EQ(file.nmpc.tolerance, n.tolerance);
  EXPECT_DOUBLE_EQ(file.nmpc.acceptable_tolerance, n.acceptable_tolerance);
  EXPECT_DOUBLE_EQ(file.nmpc.max_violation_to_accept, n.max_violation_to_accept);
  EXPECT_DOUBLE_EQ(file.nmpc.cold_mu_init, n.cold_mu_init);
  EXPECT_DOUBLE_EQ(file.nmpc.resume_mu_init, n.resume_mu_init);
  EXPECT_DOUBLE_EQ(file.nmpc.warm_mu_init, n.warm_mu_init);
  EXPECT_DOUBLE_EQ(file.nmpc.warm_bound_push, n.warm_bound_push);
  EXPECT_DOUBLE_EQ(file.nmpc.warm_bound_frac, n.warm_bound_frac);
  EXPECT_DOUBLE_EQ(file.nmpc.warm_mult_bound_push, n.warm_mult_bound_push);
  EXPECT_DOUBLE_EQ(file.nmpc.cold_guess_current_fraction, n.cold_guess_current_fraction);
  EXPECT_DOUBLE_EQ(file.nmpc.cold_guess_field_t, n.cold_guess_field_t);
  EXPECT_EQ(file.nmpc.linear_solver, n.linear_solver);
  EXPECT_EQ(file.nmpc.mumps_mem_percent, n.mumps_mem_percent);
  EXPECT_EQ(file.nmpc.derivative_check, n.derivative_check);
  EXPECT_EQ(file.nmpc.ipopt_print_level, n.ipopt_print_level);
}

TEST(ControllerSettingsTest, NmpcSectionParsesAndPassesIpoptOptionsThrough) {
  const ControllerSettings s = parseControllerSettings(
      "nmpc: {steps_ms: [20, 50], weights: {axis: 7}, linear_solver: mumps, ipopt: {max_soc: 0, mu_strategy: adaptive}}",
      "s.yaml");
  ASSERT_EQ(s.nmpc.steps_s.size(), 2u);
  EXPECT_DOUBLE_EQ(s.nmpc.steps_s[1], 0.05);
  EXPECT_DOUBLE_EQ(s.nmpc.weights.axis, 7.0);
  EXPECT_EQ(s.nmpc.linear_solver, "mumps");
  ASSERT_EQ(s.nmpc.ipopt_options.size(), 2u);
  EXPECT_EQ(s.nmpc.ipopt_options[0].first, "max_soc");
  EXPECT_EQ(s.nmpc.ipopt_options[1].second, "adaptive");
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
      {"nmpc: {weights: {axes: 1}}", "nmpc.weights.axes"},
      {"nmpc: {linear_solver: ma57}", "nmpc.linear_solver"},
      {"nmpc: {steps_ms: []}", "nmpc.steps_ms"},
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
