#include "ferro/app/controller_settings.hpp"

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

void parsePid(YamlSection s, mpc::PidTuning& t) {
  t.derivative_drag_ratio = s.number("derivative_drag_ratio", 0.0, 100.0, t.derivative_drag_ratio);
  t.bandwidth_rad_s = s.number("bandwidth_rad_s", 0.0, 1000.0, t.bandwidth_rad_s);
  t.integral_corner_rad_s = s.number("integral_corner_rad_s", 0.0, 1000.0, t.integral_corner_rad_s);
  t.integral_limit_n = s.number("integral_limit_n", 0.0, 1.0, t.integral_limit_n);
  t.free_field_t = s.number("free_field_mt", 1e-3, 100.0, t.free_field_t * 1e3) * 1e-3;
  t.saturation = parsePolicy(s, "saturation", t.saturation);
  s.finish();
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
    q.position_per_mm2 = w.number("position_per_mm2", 0.0, 1e9, q.position_per_mm2);
    q.velocity_per_mm2_s2 = w.number("velocity_per_mm2_s2", 0.0, 1e9, q.velocity_per_mm2_s2);
    q.terminal_position_per_mm2 = w.number("terminal_position_per_mm2", 0.0, 1e9, q.terminal_position_per_mm2);
    q.axis = w.number("axis", 0.0, 1e9, q.axis);
    q.field_magnitude_per_mt2 = w.number("field_magnitude_per_mt2", 0.0, 1e9, q.field_magnitude_per_mt2);
    q.power_per_w = w.number("power_per_w", 0.0, 1e9, q.power_per_w);
    q.current_rate_per_a2 = w.number("current_rate_per_a2", 0.0, 1e9, q.current_rate_per_a2);
    w.finish();
  }
  n.time_budget_s = s.number("time_budget_ms", 0.1, 1e4, n.time_budget_s * 1e3) * 1e-3;
  n.cold_time_budget_s = s.number("cold_time_budget_ms", 0.1, 1e5, n.cold_time_budget_s * 1e3) * 1e-3;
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
    n.ipopt_options.clear();
    for (const std::string& name : ipopt.keys()) n.ipopt_options.emplace_back(name, ipopt.text(name));
    ipopt.finish();
  }
  n.mumps_mem_percent = s.integer("mumps_mem_percent", 1, 10000, n.mumps_mem_percent);
  s.finish();
}

ControllerSettings parse(YamlSection root) {
  ControllerSettings settings;
  if (root.has("pid")) parsePid(root.section("pid"), settings.pid);
  if (root.has("nmpc")) parseNmpc(root.section("nmpc"), settings.nmpc);
  root.finish();
  return settings;
}

}  // namespace

ControllerSettings loadControllerSettings(const std::string& file) { return parse(YamlSection::fromFile(file)); }

ControllerSettings parseControllerSettings(const std::string& yaml_text, const std::string& label) {
  return parse(YamlSection::fromText(yaml_text, label));
}

}  // namespace ferro::app
