#include "ferro/app/controller_settings.hpp"

#include <cmath>

#include <fmt/format.h>

#include "ferro/app/ipopt_options.hpp"
#include "ferro/model/yaml_section.hpp"

namespace ferro::app {
namespace {

mpc::SaturationPolicy parsePolicy(YamlSection& s, const std::string& key, mpc::SaturationPolicy fallback) {
  const char* const names[] = {"scale", "clip", "reduce_force"};
  const std::string value = s.choice(key, {names[0], names[1], names[2]}, names[static_cast<int>(fallback)]);
  if (value == names[0]) return mpc::SaturationPolicy::kScale;
  if (value == names[1]) return mpc::SaturationPolicy::kClip;
  return mpc::SaturationPolicy::kReduceForce;
}

/// A cost weight: any non-negative value up to a bound that only catches typing errors.
double weight(YamlSection& w, const std::string& key, double fallback) {
  constexpr double kLargestWeight = 1e9;
  return w.number(key, 0.0, kLargestWeight, fallback);
}

void parsePid(YamlSection s, mpc::PidTuning& t) {
  t.derivative_drag_ratio = s.number("derivative_drag_ratio", 0.0, 100.0, t.derivative_drag_ratio);
  t.bandwidth_rad_s = s.number("bandwidth_rad_s", 0.0, 1000.0, t.bandwidth_rad_s);
  t.integral_corner_rad_s = s.number("integral_corner_rad_s", 0.0, 1000.0, t.integral_corner_rad_s);
  t.integral_limit_n = s.number("integral_limit_n", 0.0, 1.0, t.integral_limit_n);
  t.free_field_t = s.number("free_field_mt", 1e-3, 100.0, t.free_field_t * 1e3) * 1e-3;
  t.saturation = parsePolicy(s, "saturation", t.saturation);
  s.finish();
}

/// The reference machine's cost of a solve's work, in microseconds.
void parseWorkCost(YamlSection s, mpc::WorkCost& c) {
  // Beyond a second per unit of work a cost is a typing error, not a slow machine.
  constexpr double kLargestUs = 1e6;
  c.setup_s = s.number("setup_us", 0.0, kLargestUs, c.setup_s * 1e6) * 1e-6;
  c.iteration_s = s.number("iteration_us", 0.0, kLargestUs, c.iteration_s * 1e6) * 1e-6;
  c.extra_trial_s = s.number("extra_trial_us", 0.0, kLargestUs, c.extra_trial_s * 1e6) * 1e-6;
  c.regularization_s = s.number("regularization_us", 0.0, kLargestUs, c.regularization_s * 1e6) * 1e-6;
  if (!(c.iteration_s > 0.0)) s.fail("iteration_us", "expected a positive cost: else a virtual budget never ends");
  s.finish();
}

/// Lengths are read in mm, speeds in mm/s, angles in degrees.
double millimetres(YamlSection& s, const std::string& key, double min_mm, double max_mm, double fallback_m) {
  return s.number(key, min_mm, max_mm, fallback_m * 1e3) * 1e-3;
}

void parseNmpc(YamlSection s, mpc::NmpcSettings& n) {
  if (s.has("steps_ms")) {
    const std::vector<double> steps = s.numbers("steps_ms", 1.0, 1000.0);
    if (steps.empty()) s.fail("steps_ms", "expected at least one interval");
    n.steps_s.clear();
    for (double h : steps) n.steps_s.push_back(h * 1e-3);
  }
  if (s.has("weights")) {
    YamlSection w = s.section("weights");
    mpc::NmpcWeights& q = n.weights;
    q.position_per_mm2 = weight(w, "position_per_mm2", q.position_per_mm2);
    q.velocity_per_mm2_s2 = weight(w, "velocity_per_mm2_s2", q.velocity_per_mm2_s2);
    q.terminal_position_per_mm2 = weight(w, "terminal_position_per_mm2", q.terminal_position_per_mm2);
    q.axis = weight(w, "axis", q.axis);
    q.field_magnitude_per_mt2 = weight(w, "field_magnitude_per_mt2", q.field_magnitude_per_mt2);
    // A penalty is a slack's scale: it must be > 0 (docs/nmpc.md "Tolerances").
    q.axis_beyond_tolerance = w.number("axis_beyond_tolerance", 1.0, 1e9, q.axis_beyond_tolerance);
    q.field_beyond_band = w.number("field_beyond_band", 1.0, 1e9, q.field_beyond_band);
    q.power_per_w = weight(w, "power_per_w", q.power_per_w);
    q.current_rate_per_a2 = weight(w, "current_rate_per_a2", q.current_rate_per_a2);
    w.finish();
  }
  n.axis_time_constant_s = s.number("axis_time_constant_ms", 0.0, 1e3, n.axis_time_constant_s * 1e3) * 1e-3;
  n.time_budget_s = s.number("time_budget_ms", 0.1, 1e4, n.time_budget_s * 1e3) * 1e-3;
  n.cold_time_budget_s = s.number("cold_time_budget_ms", 0.1, 1e5, n.cold_time_budget_s * 1e3) * 1e-3;
  n.brake_speed_m_s = millimetres(s, "brake_speed_mm_s", 1.0, 1e4, n.brake_speed_m_s);
  n.brake_speed_factor = s.number("brake_speed_factor", 0.0, 100.0, n.brake_speed_factor);
  if (s.has("work_cost")) parseWorkCost(s.section("work_cost"), n.work_cost);
  n.max_iterations = s.integer("max_iterations", 1, 10000, n.max_iterations);
  n.max_iterations_cold = s.integer("max_iterations_cold", 1, 10000, n.max_iterations_cold);
  n.tolerance = s.number("tolerance", 1e-12, 1.0, n.tolerance);
  n.acceptable_tolerance = s.number("acceptable_tolerance", 1e-12, 1.0, n.acceptable_tolerance);
  n.max_violation_to_accept = s.number("max_violation_to_accept", 0.0, 1e3, n.max_violation_to_accept);
  n.cold_mu_init = s.number("cold_mu_init", 1e-12, 1e3, n.cold_mu_init);
  n.resume_mu_init = s.number("resume_mu_init", 1e-12, 1e3, n.resume_mu_init);
  n.warm_mu_init = s.number("warm_mu_init", 1e-12, 1.0, n.warm_mu_init);
  n.warm_bound_push = s.number("warm_bound_push", 1e-12, 0.5, n.warm_bound_push);
  n.warm_bound_frac = s.number("warm_bound_frac", 1e-12, 0.5, n.warm_bound_frac);
  n.warm_mult_bound_push = s.number("warm_mult_bound_push", 1e-12, 1.0, n.warm_mult_bound_push);
  n.cold_guess_current_fraction = s.number("cold_guess_current_fraction", 0.01, 0.999, n.cold_guess_current_fraction);
  n.cold_guess_field_t = s.number("cold_guess_field_mt", 0.01, 100.0, n.cold_guess_field_t * 1e3) * 1e-3;
  n.derivative_check = s.boolean("derivative_check", n.derivative_check);
  n.ipopt_print_level = s.integer("ipopt_print_level", 0, 12, n.ipopt_print_level);
  n.linear_solver = s.choice("linear_solver", {"ldl", "mumps"}, n.linear_solver);
  if (s.has("ipopt")) {
    YamlSection ipopt = s.section("ipopt");
    n.ipopt_options = readIpoptOptions(ipopt);
  }
  n.mumps_mem_percent = s.integer("mumps_mem_percent", 1, 10000, n.mumps_mem_percent);
  s.finish();
}

void parseTransportApproach(YamlSection s, mpc::TransportApproachSettings& a) {
  a.push_sigma = s.number("push_sigma", 1.0 + 1e-6, 100.0, a.push_sigma);
  a.approach_speed_m_s = millimetres(s, "approach_speed_mm_s", 1e-3, 100.0, a.approach_speed_m_s);
  a.staging_gap_m = millimetres(s, "staging_gap_mm", 1e-3, 50.0, a.staging_gap_m);
  a.side_gap_m = millimetres(s, "side_gap_mm", 1e-3, 50.0, a.side_gap_m);
  a.arrive_tolerance_m = millimetres(s, "arrive_tolerance_mm", 1e-3, 50.0, a.arrive_tolerance_m);
  a.detach_gap_m = millimetres(s, "detach_gap_mm", 1e-3, 50.0, a.detach_gap_m);
  a.detach_time_s = s.number("detach_time_s", 0.0, 100.0, a.detach_time_s);
  a.done_tolerance_m = millimetres(s, "done_tolerance_mm", 1e-3, 50.0, a.done_tolerance_m);
  if (!(a.detach_gap_m > a.staging_gap_m + a.arrive_tolerance_m)) {
    s.fail("detach_gap_mm", fmt::format("expected more than staging_gap_mm + arrive_tolerance_mm = {:g} mm (a droplet "
                                        "that has just arrived behind the ball would count as detached)",
                                        (a.staging_gap_m + a.arrive_tolerance_m) * 1e3));
  }
  s.finish();
}

void parseTransportPid(YamlSection s, mpc::PidTransportSettings& p) {
  p.step_m = millimetres(s, "step_mm", 1e-3, 50.0, p.step_m);
  p.push_speed_factor = s.number("push_speed_factor", 1.0, 100.0, p.push_speed_factor);
  p.hold_gap_m = millimetres(s, "hold_gap_mm", 1e-3, 50.0, p.hold_gap_m);
  p.position_tolerance_m = millimetres(s, "position_tolerance_mm", 1e-3, 50.0, p.position_tolerance_m);
  p.align_tolerance_rad =
      s.number("align_tolerance_deg", 1e-3, 90.0, p.align_tolerance_rad * 180.0 / M_PI) * M_PI / 180.0;
  p.adjust_timeout_s = s.number("adjust_timeout_s", 1e-3, 100.0, p.adjust_timeout_s);
  p.dead_band_m = millimetres(s, "dead_band_mm", 0.0, 50.0, p.dead_band_m);
  p.offset_gain = s.number("offset_gain", 1.0, 100.0, p.offset_gain);
  p.convergence_fraction = s.number("convergence_fraction", 1e-3, 0.999, p.convergence_fraction);
  p.shift_margin_m = millimetres(s, "shift_margin_mm", 1e-3, 50.0, p.shift_margin_m);
  s.finish();
}

void parseTransportNmpc(YamlSection s, mpc::TransportNmpcSettings& n) {
  if (s.has("weights")) {
    YamlSection w = s.section("weights");
    mpc::TransportNmpcWeights& q = n.weights;
    q.ball_cross_track_per_mm2 = weight(w, "ball_cross_track_per_mm2", q.ball_cross_track_per_mm2);
    q.ball_along_track_per_mm2 = weight(w, "ball_along_track_per_mm2", q.ball_along_track_per_mm2);
    q.terminal_ball_per_mm2 = weight(w, "terminal_ball_per_mm2", q.terminal_ball_per_mm2);
    q.contact_gap_per_mm2 = weight(w, "contact_gap_per_mm2", q.contact_gap_per_mm2);
    q.push_guide_per_mm2 = weight(w, "push_guide_per_mm2", q.push_guide_per_mm2);
    q.approach_per_mm2 = weight(w, "approach_per_mm2", q.approach_per_mm2);
    q.ball_hold_per_mm2 = weight(w, "ball_hold_per_mm2", q.ball_hold_per_mm2);
    q.droplet_velocity_per_mm2_s2 = weight(w, "droplet_velocity_per_mm2_s2", q.droplet_velocity_per_mm2_s2);
    q.field_magnitude_per_mt2 = weight(w, "field_magnitude_per_mt2", q.field_magnitude_per_mt2);
    q.axis_across_path = weight(w, "axis_across_path", q.axis_across_path);
    q.power_per_w = weight(w, "power_per_w", q.power_per_w);
    q.current_rate_per_a2 = weight(w, "current_rate_per_a2", q.current_rate_per_a2);
    q.droplet_clearance_per_mm2 = weight(w, "droplet_clearance_per_mm2", q.droplet_clearance_per_mm2);
    q.ball_clearance_per_mm2 = weight(w, "ball_clearance_per_mm2", q.ball_clearance_per_mm2);
    w.finish();
  }
  n.staging_gap_m = millimetres(s, "staging_gap_mm", 1e-3, 50.0, n.staging_gap_m);
  n.reference_window_m = millimetres(s, "reference_window_mm", 0.0, 100.0, n.reference_window_m);
  n.return_lookahead_m = millimetres(s, "return_lookahead_mm", 0.0, 100.0, n.return_lookahead_m);
  n.return_dead_band_m = millimetres(s, "return_dead_band_mm", 0.0, 100.0, n.return_dead_band_m);
  n.time_budget_s = s.number("time_budget_ms", 0.1, 1e4, n.time_budget_s * 1e3) * 1e-3;
  if (s.has("work_cost")) parseWorkCost(s.section("work_cost"), n.work_cost);
  n.contact_gap_m = millimetres(s, "contact_gap_mm", 0.0, 10.0, n.contact_gap_m);
  n.contact_gap_width_m = millimetres(s, "contact_gap_width_mm", 1e-3, 10.0, n.contact_gap_width_m);
  n.contact_smoothing_m = millimetres(s, "contact_smoothing_mm", 0.0, 10.0, n.contact_smoothing_m);
  n.droplet_clearance_m = millimetres(s, "droplet_clearance_mm", 0.0, 10.0, n.droplet_clearance_m);
  n.ball_clearance_m = millimetres(s, "ball_clearance_mm", 0.0, 10.0, n.ball_clearance_m);
  n.clearance_width_m = millimetres(s, "clearance_width_mm", 1e-3, 10.0, n.clearance_width_m);
  s.finish();
}

void parseTransport(YamlSection s, mpc::TransportSettings& t) {
  if (s.has("approach")) parseTransportApproach(s.section("approach"), t.approach);
  if (s.has("pid")) parseTransportPid(s.section("pid"), t.pid);
  if (s.has("nmpc")) parseTransportNmpc(s.section("nmpc"), t.nmpc);
  s.finish();
}

void parseTasks(YamlSection s, tasks::TaskSettings& t, double push_done_tolerance_m) {
  t.route_clearance_m = millimetres(s, "route_clearance_mm", 0.0, 20.0, t.route_clearance_m);
  t.push_clearance_m = millimetres(s, "push_clearance_mm", 0.0, 20.0, t.push_clearance_m);
  t.staging_gap_m = millimetres(s, "staging_gap_mm", 1e-3, 20.0, t.staging_gap_m);
  t.route_speed_m_s = millimetres(s, "route_speed_mm_s", 1e-2, 100.0, t.route_speed_m_s);
  t.arrive_tolerance_m = millimetres(s, "arrive_tolerance_mm", 1e-2, 20.0, t.arrive_tolerance_m);
  t.knock_distance_m = millimetres(s, "knock_distance_mm", 1e-2, 20.0, t.knock_distance_m);
  t.step_time_factor = s.number("step_time_factor", 1.0, 100.0, t.step_time_factor);
  t.step_extra_s = s.number("step_extra_s", 0.0, 1e3, t.step_extra_s);
  t.max_attempts = s.integer("max_attempts", 1, 100, t.max_attempts);
  t.max_approaches = s.integer("max_approaches", 1, 100, t.max_approaches);
  t.max_steps = s.integer("max_steps", 1, 1000, t.max_steps);
  t.back_off_m = millimetres(s, "back_off_mm", 0.0, 20.0, t.back_off_m);
  t.arrange_done_fraction = s.number("arrange_done_fraction", 0.01, 1.0, t.arrange_done_fraction);
  t.arrange_aim_limit_m = millimetres(s, "arrange_aim_limit_mm", 0.0, 20.0, t.arrange_aim_limit_m);
  t.push_stall_s = s.number("push_stall_s", 0.1, 1e3, t.push_stall_s);
  t.push_stall_progress_m = millimetres(s, "push_stall_progress_mm", 1e-4, 20.0, t.push_stall_progress_m);
  t.sweep_sigma = s.number("sweep_sigma", 1.0 + 1e-6, 100.0, t.sweep_sigma);
  t.sweep_overrun_m = millimetres(s, "sweep_overrun_mm", 0.0, 20.0, t.sweep_overrun_m);
  t.sweep_clearance_m = millimetres(s, "sweep_clearance_mm", 0.0, 20.0, t.sweep_clearance_m);
  t.pile_gap_m = millimetres(s, "pile_gap_mm", 0.0, 20.0, t.pile_gap_m);
  t.pile_inset_m = millimetres(s, "pile_inset_mm", 0.0, 20.0, t.pile_inset_m);
  t.lost_wait_s = s.number("lost_wait_s", 0.0, 1e3, t.lost_wait_s);
  t.settle_speed_m_s = millimetres(s, "settle_speed_mm_s", 1e-3, 100.0, t.settle_speed_m_s);
  t.settle_wait_s = s.number("settle_wait_s", 0.0, 1e3, t.settle_wait_s);
  t.route.cell_m = millimetres(s, "route_cell_mm", 0.1, 5.0, t.route.cell_m);
  t.min_push_m = millimetres(s, "min_push_mm", 1e-3, 20.0, t.min_push_m);
  if (!(t.min_push_m > push_done_tolerance_m)) {
    s.fail("min_push_mm", fmt::format("expected more than transport.approach.done_tolerance_mm ({:g} mm): a shorter "
                                      "push is done before it begins",
                                      push_done_tolerance_m * 1e3));
  }
  if (t.staging_gap_m < t.route_clearance_m) {
    s.fail("staging_gap_mm", fmt::format("expected at least route_clearance_mm ({:g} mm): a route must be able to end "
                                         "behind the object it leads to",
                                         t.route_clearance_m * 1e3));
  }
  s.finish();
}

void parseCoilGains(YamlSection s, estimation::CoilGainSettings& c) {
  c.enabled = s.boolean("enabled", c.enabled);
  c.prior_std = s.number("prior_std", 1e-3, 1.0, c.prior_std);
  c.random_walk_per_sqrt_s = s.number("random_walk_per_sqrt_s", 0.0, 1.0, c.random_walk_per_sqrt_s);
  c.min_gain = s.number("min_gain", 0.1, 1.0, c.min_gain);
  c.max_gain = s.number("max_gain", 1.0, 10.0, c.max_gain);
  c.excited_std = s.number("excited_std", 1e-4, 1.0, c.excited_std);
  c.max_rate_per_s = s.number("max_rate_per_s", 0.0, 100.0, c.max_rate_per_s);
  c.min_sigma = s.number("min_sigma", 1.0, 10.0, c.min_sigma);
  c.restart_residual_rad =
      s.number("restart_residual_deg", 0.1, 90.0, c.restart_residual_rad * 180.0 / M_PI) * M_PI / 180.0;
  if (c.excited_std >= c.prior_std) {
    s.fail("excited_std", fmt::format("expected less than prior_std ({:g}): a gain as spread as its prior has learnt "
                                      "nothing",
                                      c.prior_std));
  }
  s.finish();
}

void parseAdaptation(YamlSection s, estimation::AdaptationSettings& a) {
  a.enabled = s.boolean("enabled", a.enabled);
  a.prior_std = s.number("prior_std", 1e-3, 2.0, a.prior_std);
  a.mobility_random_walk_per_sqrt_s =
      s.number("mobility_random_walk_per_sqrt_s", 0.0, 10.0, a.mobility_random_walk_per_sqrt_s);
  a.drag_random_walk_per_sqrt_s = s.number("drag_random_walk_per_sqrt_s", 0.0, 10.0, a.drag_random_walk_per_sqrt_s);
  a.min_gain = s.number("min_gain", 0.05, 1.0, a.min_gain);
  a.max_gain = s.number("max_gain", 1.0, 20.0, a.max_gain);
  a.mobility_excited_std = s.number("mobility_excited_std", 1e-4, 2.0, a.mobility_excited_std);
  a.drag_excited_std = s.number("drag_excited_std", 1e-4, 2.0, a.drag_excited_std);
  a.max_rate_per_s = s.number("max_rate_per_s", 0.0, 100.0, a.max_rate_per_s);
  a.contact_margin_m = millimetres(s, "contact_margin_mm", 0.0, 20.0, a.contact_margin_m);
  if (s.has("coil_gains")) parseCoilGains(s.section("coil_gains"), a.coil_gains);
  for (const auto& [key, spread] :
       {std::pair{"mobility_excited_std", a.mobility_excited_std}, std::pair{"drag_excited_std", a.drag_excited_std}}) {
    if (spread >= a.prior_std) {
      s.fail(key, fmt::format("expected less than prior_std ({:g}): a gain as spread as its prior has learnt nothing",
                              a.prior_std));
    }
  }
  s.finish();
}

ControllerSettings parse(YamlSection root) {
  ControllerSettings settings;
  settings.file = root.file();
  if (root.has("pid")) parsePid(root.section("pid"), settings.pid);
  if (root.has("nmpc")) parseNmpc(root.section("nmpc"), settings.nmpc);
  if (root.has("transport")) parseTransport(root.section("transport"), settings.transport);
  // Read even when absent: its defaults are checked against the transport's done tolerance.
  parseTasks(
      root.has("tasks") ? root.section("tasks") : YamlSection(YAML::Node(YAML::NodeType::Map), root.file(), "tasks"),
      settings.tasks, settings.transport.approach.done_tolerance_m);
  if (root.has("adaptation")) parseAdaptation(root.section("adaptation"), settings.adaptation);
  root.finish();
  return settings;
}

}  // namespace

ControllerSettings loadControllerSettings(const std::string& file) { return parse(YamlSection::fromFile(file)); }

ControllerSettings parseControllerSettings(const std::string& yaml_text, const std::string& label) {
  return parse(YamlSection::fromText(yaml_text, label));
}

}  // namespace ferro::app
