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

ControllerSettings parse(YamlSection root) {
  ControllerSettings settings;
  if (root.has("pid")) parsePid(root.section("pid"), settings.pid);
  root.finish();
  return settings;
}

}  // namespace

ControllerSettings loadControllerSettings(const std::string& file) { return parse(YamlSection::fromFile(file)); }

ControllerSettings parseControllerSettings(const std::string& yaml_text, const std::string& label) {
  return parse(YamlSection::fromText(yaml_text, label));
}

}  // namespace ferro::app
