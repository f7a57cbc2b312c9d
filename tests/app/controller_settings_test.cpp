// The controller settings file: config/controllers.yaml states the defaults; bad keys are errors.

#include <initializer_list>
#include <string>

#include <gtest/gtest.h>

#include "ferro/app/controller_settings.hpp"
#include "ferro/model/config_error.hpp"

namespace ferro::app {
namespace {

/// The settings text is refused, its message naming every one of `words`.
void expectRefusedNaming(const std::string& yaml, std::initializer_list<const char*> words) {
  try {
    parseControllerSettings(yaml, "t.yaml");
    ADD_FAILURE() << yaml << " was accepted";
  } catch (const ConfigError& e) {
    for (const char* word : words) EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
  }
}

void expectSameWorkCost(const mpc::WorkCost& a, const mpc::WorkCost& b) {
  EXPECT_DOUBLE_EQ(a.setup_s, b.setup_s);
  EXPECT_DOUBLE_EQ(a.iteration_s, b.iteration_s);
  EXPECT_DOUBLE_EQ(a.extra_trial_s, b.extra_trial_s);
  EXPECT_DOUBLE_EQ(a.regularization_s, b.regularization_s);
}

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
  EXPECT_DOUBLE_EQ(w.axis_beyond_tolerance, n.weights.axis_beyond_tolerance);
  EXPECT_DOUBLE_EQ(w.field_beyond_band, n.weights.field_beyond_band);
  EXPECT_DOUBLE_EQ(w.power_per_w, n.weights.power_per_w);
  EXPECT_DOUBLE_EQ(w.current_rate_per_a2, n.weights.current_rate_per_a2);
  EXPECT_DOUBLE_EQ(file.nmpc.axis_time_constant_s, n.axis_time_constant_s);
  EXPECT_DOUBLE_EQ(file.nmpc.time_budget_s, n.time_budget_s);
  EXPECT_DOUBLE_EQ(file.nmpc.cold_time_budget_s, n.cold_time_budget_s);
  EXPECT_DOUBLE_EQ(file.nmpc.brake_speed_m_s, n.brake_speed_m_s);
  EXPECT_DOUBLE_EQ(file.nmpc.brake_speed_factor, n.brake_speed_factor);
  expectSameWorkCost(file.nmpc.work_cost, n.work_cost);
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

TEST(ControllerSettingsTest, ShippedFileStatesTheTransportDefaults) {
  const mpc::TransportSettings file =
      loadControllerSettings(std::string(FERRO_SOURCE_DIR) + "/config/controllers.yaml").transport;
  const mpc::TransportSettings d;
  EXPECT_DOUBLE_EQ(file.approach.push_sigma, d.approach.push_sigma);
  EXPECT_DOUBLE_EQ(file.approach.approach_speed_m_s, d.approach.approach_speed_m_s);
  EXPECT_DOUBLE_EQ(file.approach.staging_gap_m, d.approach.staging_gap_m);
  EXPECT_DOUBLE_EQ(file.approach.side_gap_m, d.approach.side_gap_m);
  EXPECT_DOUBLE_EQ(file.approach.arrive_tolerance_m, d.approach.arrive_tolerance_m);
  EXPECT_DOUBLE_EQ(file.approach.detach_gap_m, d.approach.detach_gap_m);
  EXPECT_DOUBLE_EQ(file.approach.detach_time_s, d.approach.detach_time_s);
  EXPECT_DOUBLE_EQ(file.approach.done_tolerance_m, d.approach.done_tolerance_m);
  EXPECT_DOUBLE_EQ(file.pid.step_m, d.pid.step_m);
  EXPECT_DOUBLE_EQ(file.pid.push_speed_factor, d.pid.push_speed_factor);
  EXPECT_DOUBLE_EQ(file.pid.hold_gap_m, d.pid.hold_gap_m);
  EXPECT_DOUBLE_EQ(file.pid.position_tolerance_m, d.pid.position_tolerance_m);
  EXPECT_DOUBLE_EQ(file.pid.align_tolerance_rad, d.pid.align_tolerance_rad);
  EXPECT_DOUBLE_EQ(file.pid.adjust_timeout_s, d.pid.adjust_timeout_s);
  EXPECT_DOUBLE_EQ(file.pid.dead_band_m, d.pid.dead_band_m);
  EXPECT_DOUBLE_EQ(file.pid.offset_gain, d.pid.offset_gain);
  EXPECT_DOUBLE_EQ(file.pid.convergence_fraction, d.pid.convergence_fraction);
  EXPECT_DOUBLE_EQ(file.pid.shift_margin_m, d.pid.shift_margin_m);
  const mpc::TransportNmpcWeights& w = file.nmpc.weights;
  EXPECT_DOUBLE_EQ(w.ball_cross_track_per_mm2, d.nmpc.weights.ball_cross_track_per_mm2);
  EXPECT_DOUBLE_EQ(w.ball_along_track_per_mm2, d.nmpc.weights.ball_along_track_per_mm2);
  EXPECT_DOUBLE_EQ(w.terminal_ball_per_mm2, d.nmpc.weights.terminal_ball_per_mm2);
  EXPECT_DOUBLE_EQ(w.contact_gap_per_mm2, d.nmpc.weights.contact_gap_per_mm2);
  EXPECT_DOUBLE_EQ(w.push_guide_per_mm2, d.nmpc.weights.push_guide_per_mm2);
  EXPECT_DOUBLE_EQ(w.approach_per_mm2, d.nmpc.weights.approach_per_mm2);
  EXPECT_DOUBLE_EQ(w.ball_hold_per_mm2, d.nmpc.weights.ball_hold_per_mm2);
  EXPECT_DOUBLE_EQ(w.droplet_velocity_per_mm2_s2, d.nmpc.weights.droplet_velocity_per_mm2_s2);
  EXPECT_DOUBLE_EQ(w.field_magnitude_per_mt2, d.nmpc.weights.field_magnitude_per_mt2);
  EXPECT_DOUBLE_EQ(w.axis_across_path, d.nmpc.weights.axis_across_path);
  EXPECT_DOUBLE_EQ(w.power_per_w, d.nmpc.weights.power_per_w);
  EXPECT_DOUBLE_EQ(w.current_rate_per_a2, d.nmpc.weights.current_rate_per_a2);
  EXPECT_DOUBLE_EQ(w.droplet_clearance_per_mm2, d.nmpc.weights.droplet_clearance_per_mm2);
  EXPECT_DOUBLE_EQ(w.ball_clearance_per_mm2, d.nmpc.weights.ball_clearance_per_mm2);
  EXPECT_DOUBLE_EQ(file.nmpc.staging_gap_m, d.nmpc.staging_gap_m);
  EXPECT_DOUBLE_EQ(file.nmpc.reference_window_m, d.nmpc.reference_window_m);
  EXPECT_DOUBLE_EQ(file.nmpc.return_lookahead_m, d.nmpc.return_lookahead_m);
  EXPECT_DOUBLE_EQ(file.nmpc.return_dead_band_m, d.nmpc.return_dead_band_m);
  // The shared approach pushes along the tangent: the paper's state machine has its own shift.
  EXPECT_DOUBLE_EQ(file.approach.return_lookahead_m, 0.0);
  EXPECT_DOUBLE_EQ(file.approach.return_dead_band_m, 0.0);
  EXPECT_DOUBLE_EQ(file.nmpc.time_budget_s, d.nmpc.time_budget_s);
  expectSameWorkCost(file.nmpc.work_cost, d.nmpc.work_cost);
  EXPECT_DOUBLE_EQ(file.nmpc.contact_gap_m, d.nmpc.contact_gap_m);
  EXPECT_DOUBLE_EQ(file.nmpc.contact_gap_width_m, d.nmpc.contact_gap_width_m);
  EXPECT_DOUBLE_EQ(file.nmpc.contact_smoothing_m, d.nmpc.contact_smoothing_m);
  EXPECT_DOUBLE_EQ(file.nmpc.droplet_clearance_m, d.nmpc.droplet_clearance_m);
  EXPECT_DOUBLE_EQ(file.nmpc.ball_clearance_m, d.nmpc.ball_clearance_m);
  EXPECT_DOUBLE_EQ(file.nmpc.clearance_width_m, d.nmpc.clearance_width_m);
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
      // A penalty scales its slack: zero (or below 1) is refused, not divided by.
      {"nmpc: {weights: {axis_beyond_tolerance: 0}}", "nmpc.weights.axis_beyond_tolerance"},
      {"nmpc: {weights: {field_beyond_band: -5}}", "nmpc.weights.field_beyond_band"},
      {"nmpc: {axis_time_constant_ms: -1}", "nmpc.axis_time_constant_ms"},
      // A brake at no speed would stop every move; a negative factor would brake at rest.
      {"nmpc: {brake_speed_mm_s: 0}", "nmpc.brake_speed_mm_s"},
      {"nmpc: {brake_speed_factor: -1}", "nmpc.brake_speed_factor"},
      // An arrange's push done nowhere short of its end, or beyond the task's tolerance.
      {"tasks: {arrange_done_fraction: 0}", "tasks.arrange_done_fraction"},
      {"tasks: {arrange_done_fraction: 1.5}", "tasks.arrange_done_fraction"},
      {"transport: {pid: {stepmm: 1}}", "transport.pid.stepmm"},
      // A push direction turned away from the path.
      {"transport: {nmpc: {return_lookahead_mm: -1}}", "transport.nmpc.return_lookahead_mm"},
      {"transport: {nmpc: {return_dead_band_mm: -0.5}}", "transport.nmpc.return_dead_band_mm"},
      {"adaptation: {enabled: maybe}", "adaptation.enabled"},
      {"adaptation: {min_gain: 1.5}", "adaptation.min_gain"},
      {"adaptation: {max_gain: 0.5}", "adaptation.max_gain"},
      {"adaptation: {max_rate_per_s: -1}", "adaptation.max_rate_per_s"},
      // A gain as spread as its prior would be handed without having been learnt.
      {"adaptation: {prior_std: 0.25, drag_excited_std: 0.3}", "adaptation.drag_excited_std"},
      {"adaptation: {mobility_excited_std: 0.5}", "adaptation.mobility_excited_std"},
      {"adaptation: {drag_walk: 0.1}", "adaptation.drag_walk"},
      {"adaptation: {coil_gains: {min_sigma: 0.9}}", "adaptation.coil_gains.min_sigma"},
      {"adaptation: {coil_gains: {excited_std: 0.2}}", "adaptation.coil_gains.excited_std"},
      {"adaptation: {coil_gains: {restart_residual_rad: 0.3}}", "adaptation.coil_gains.restart_residual_rad"},
      {"transport: {approach: {push_sigma: 1}}", "transport.approach.push_sigma"},
      {"transport: {approach: {detach_gap_mm: 0.5}}", "transport.approach.detach_gap_mm"},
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

TEST(ControllerSettingsTest, WorkCostIsReadInMicrosecondsAndMustAdvance) {
  const ControllerSettings s = parseControllerSettings(
      "nmpc: {work_cost: {setup_us: 100, iteration_us: 300, extra_trial_us: 10, regularization_us: 20}}", "t.yaml");
  EXPECT_DOUBLE_EQ(s.nmpc.work_cost.iteration_s, 300e-6);
  EXPECT_DOUBLE_EQ(s.nmpc.work_cost.seconds(2, 3, 1), 100e-6 + 2 * 300e-6 + 10e-6 + 20e-6);
  EXPECT_THROW(parseControllerSettings("nmpc: {work_cost: {iteration_us: 0}}", "t.yaml"), ConfigError);
  EXPECT_THROW(parseControllerSettings("transport: {nmpc: {work_cost: {setup: 1}}}", "t.yaml"), ConfigError);
}

TEST(ControllerSettingsTest, ShippedFileStatesTheAdaptationDefaults) {
  const estimation::AdaptationSettings file =
      loadControllerSettings(std::string(FERRO_SOURCE_DIR) + "/config/controllers.yaml").adaptation;
  const estimation::AdaptationSettings d;
  EXPECT_EQ(file.enabled, d.enabled);
  EXPECT_DOUBLE_EQ(file.prior_std, d.prior_std);
  EXPECT_DOUBLE_EQ(file.mobility_random_walk_per_sqrt_s, d.mobility_random_walk_per_sqrt_s);
  EXPECT_DOUBLE_EQ(file.drag_random_walk_per_sqrt_s, d.drag_random_walk_per_sqrt_s);
  EXPECT_DOUBLE_EQ(file.min_gain, d.min_gain);
  EXPECT_DOUBLE_EQ(file.max_gain, d.max_gain);
  EXPECT_DOUBLE_EQ(file.mobility_excited_std, d.mobility_excited_std);
  EXPECT_DOUBLE_EQ(file.drag_excited_std, d.drag_excited_std);
  EXPECT_DOUBLE_EQ(file.max_rate_per_s, d.max_rate_per_s);
  EXPECT_DOUBLE_EQ(file.contact_margin_m, d.contact_margin_m);
  const estimation::CoilGainSettings& coils = file.coil_gains;
  EXPECT_EQ(coils.enabled, d.coil_gains.enabled);
  EXPECT_DOUBLE_EQ(coils.prior_std, d.coil_gains.prior_std);
  EXPECT_DOUBLE_EQ(coils.random_walk_per_sqrt_s, d.coil_gains.random_walk_per_sqrt_s);
  EXPECT_DOUBLE_EQ(coils.min_gain, d.coil_gains.min_gain);
  EXPECT_DOUBLE_EQ(coils.max_gain, d.coil_gains.max_gain);
  EXPECT_DOUBLE_EQ(coils.excited_std, d.coil_gains.excited_std);
  EXPECT_DOUBLE_EQ(coils.max_rate_per_s, d.coil_gains.max_rate_per_s);
  EXPECT_DOUBLE_EQ(coils.min_sigma, d.coil_gains.min_sigma);
  EXPECT_DOUBLE_EQ(coils.restart_residual_rad, d.coil_gains.restart_residual_rad);
  const ControllerSettings off =
      parseControllerSettings("adaptation: {enabled: false, contact_margin_mm: 2}", "t.yaml");
  EXPECT_FALSE(off.adaptation.enabled);
  EXPECT_DOUBLE_EQ(off.adaptation.contact_margin_m, 2e-3);
}

TEST(ControllerSettingsTest, ShippedFileStatesTheTaskDefaults) {
  const tasks::TaskSettings file =
      loadControllerSettings(std::string(FERRO_SOURCE_DIR) + "/config/controllers.yaml").tasks;
  const tasks::TaskSettings d;
  EXPECT_DOUBLE_EQ(file.route_clearance_m, d.route_clearance_m);
  EXPECT_DOUBLE_EQ(file.push_clearance_m, d.push_clearance_m);
  EXPECT_DOUBLE_EQ(file.staging_gap_m, d.staging_gap_m);
  EXPECT_DOUBLE_EQ(file.route_speed_m_s, d.route_speed_m_s);
  EXPECT_DOUBLE_EQ(file.arrive_tolerance_m, d.arrive_tolerance_m);
  EXPECT_DOUBLE_EQ(file.knock_distance_m, d.knock_distance_m);
  EXPECT_DOUBLE_EQ(file.step_time_factor, d.step_time_factor);
  EXPECT_DOUBLE_EQ(file.step_extra_s, d.step_extra_s);
  EXPECT_EQ(file.max_attempts, d.max_attempts);
  EXPECT_EQ(file.max_approaches, d.max_approaches);
  EXPECT_EQ(file.max_steps, d.max_steps);
  EXPECT_DOUBLE_EQ(file.back_off_m, d.back_off_m);
  EXPECT_DOUBLE_EQ(file.arrange_done_fraction, d.arrange_done_fraction);
  EXPECT_DOUBLE_EQ(file.arrange_aim_limit_m, d.arrange_aim_limit_m);
  EXPECT_DOUBLE_EQ(file.push_stall_s, d.push_stall_s);
  EXPECT_DOUBLE_EQ(file.min_push_m, d.min_push_m);
  EXPECT_DOUBLE_EQ(file.push_stall_progress_m, d.push_stall_progress_m);
  EXPECT_DOUBLE_EQ(file.sweep_sigma, d.sweep_sigma);
  EXPECT_DOUBLE_EQ(file.sweep_overrun_m, d.sweep_overrun_m);
  EXPECT_DOUBLE_EQ(file.sweep_clearance_m, d.sweep_clearance_m);
  EXPECT_DOUBLE_EQ(file.pile_gap_m, d.pile_gap_m);
  EXPECT_DOUBLE_EQ(file.pile_inset_m, d.pile_inset_m);
  EXPECT_DOUBLE_EQ(file.lost_wait_s, d.lost_wait_s);
  EXPECT_DOUBLE_EQ(file.settle_speed_m_s, d.settle_speed_m_s);
  EXPECT_DOUBLE_EQ(file.settle_wait_s, d.settle_wait_s);
  EXPECT_DOUBLE_EQ(file.route.cell_m, d.route.cell_m);
  // A route could not end behind the object it leads to.
  EXPECT_THROW(parseControllerSettings("tasks: {route_clearance_mm: 2.0, staging_gap_mm: 1.5}", "t.yaml"), ConfigError);
  // A stall that could never be seen, or would be seen at once; an aim that grows without bound.
  expectRefusedNaming("tasks: {push_stall_s: 0}", {"push_stall_s"});
  expectRefusedNaming("tasks: {push_stall_progress_mm: 0}", {"push_stall_progress_mm"});
  expectRefusedNaming("tasks: {arrange_aim_limit_mm: -1}", {"arrange_aim_limit_mm"});
  expectRefusedNaming("tasks: {arrange_aim_limit_mm: .inf}", {"arrange_aim_limit_mm"});
  // A push no longer than the transport's done tolerance is done before it begins: refused,
  // also when only the transport's tolerance is raised past the default.
  expectRefusedNaming("tasks: {min_push_mm: 0.2}", {"min_push_mm", "done_tolerance_mm"});
  expectRefusedNaming("transport: {approach: {done_tolerance_mm: 0.3}}", {"min_push_mm", "done_tolerance_mm"});
  EXPECT_NO_THROW(
      parseControllerSettings("transport: {approach: {done_tolerance_mm: 0.3}}\ntasks: {min_push_mm: 0.35}", "t.yaml"));
  // Objects could never count as at rest, or the wait after a knock would run backwards.
  expectRefusedNaming("tasks: {settle_speed_mm_s: 0}", {"settle_speed_mm_s"});
  expectRefusedNaming("tasks: {settle_speed_mm_s: .nan}", {"settle_speed_mm_s"});
  expectRefusedNaming("tasks: {settle_wait_s: -1}", {"settle_wait_s"});
  expectRefusedNaming("tasks: {settle_wait_s: 1e9}", {"settle_wait_s"});
}

}  // namespace
}  // namespace ferro::app
