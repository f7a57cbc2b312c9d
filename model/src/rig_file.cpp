#include "ferro/model/rig_file.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>

#include <fmt/format.h>

#include "ferro/model/config_error.hpp"

namespace ferro {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;
constexpr double kToMm = 1e3;
constexpr double kToMt = 1e3;
constexpr double kToMl = 1e6;

/// Fifteen significant digits: every double reads back within an ulp or two, and a value
/// that went through a unit conversion (72° -> rad -> °) reads as the round number it was.
std::string num(double v) { return fmt::format("{:.15g}", v); }

/// A YAML double-quoted string: whatever the text holds, it reads back as itself.
std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (char ch : text) {
    if (ch == '"' || ch == '\\') out += '\\';
    out += ch;
  }
  return out + "\"";
}

std::string pair(double a, double b) { return fmt::format("[{}, {}]", num(a), num(b)); }

const char* channelName(TrackerThresholds::Channel c) {
  switch (c) {
    case TrackerThresholds::Channel::kBlue:
      return "blue";
    case TrackerThresholds::Channel::kGreen:
      return "green";
    case TrackerThresholds::Channel::kRed:
      return "red";
  }
  return "red";
}

}  // namespace

std::string rigText(const Rig& rig, const std::vector<std::string>& comment, const std::string& folder) {
  std::string out;
  const auto o = std::back_inserter(out);
  out += "# Rig file (docs/rig.md). Units are in the key names.\n";
  for (const std::string& line : comment) fmt::format_to(o, "# {}\n", line);
  fmt::format_to(o, "name: {}\n", quoted(rig.name));
  out += "coils:\n  angles_deg: [";
  for (int i = 0; i < kNumCoils; ++i) {
    fmt::format_to(o, "{}{}", i > 0 ? ", " : "", num(rig.coils.angle_rad[static_cast<std::size_t>(i)] * kRadToDeg));
  }
  out += "]\n";
  fmt::format_to(o, "  resistance_ohm: {}\n", num(rig.coils.resistance_ohm));
  fmt::format_to(o, "  supply_v: {}\n", num(rig.coils.supply_v));
  fmt::format_to(o, "  max_current_a: {}\n", num(rig.coils.max_current_a));
  fmt::format_to(o, "  source_distance_mm: {}\n", num(rig.coils.source_distance_m * kToMm));
  fmt::format_to(o, "  centre_field_mt: {}\n", num(rig.coils.centre_field_t * kToMt));
  out += "droplet:\n";
  fmt::format_to(o, "  volume_ml: {}\n", num(rig.droplet.volume_m3 * kToMl));
  fmt::format_to(o, "  density_kg_m3: {}\n", num(rig.droplet.density_kg_m3));
  fmt::format_to(o, "  susceptibility: {}\n", num(rig.droplet.susceptibility));
  fmt::format_to(o, "  saturation_field_mt: {}\n", num(rig.droplet.saturation_field_t * kToMt));
  fmt::format_to(o, "  drag_n_s_per_m: {}\n", num(rig.droplet.drag_n_s_per_m));
  fmt::format_to(o, "  footprint_radius_mm: {}\n", num(rig.droplet.footprint_radius_m * kToMm));
  out += "deformation:\n";
  fmt::format_to(o, "  sigma_per_mt: {}\n", num(rig.deformation.sigma_per_t / kToMt));
  fmt::format_to(o, "  sigma_max: {}\n", num(rig.deformation.sigma_max));
  out += "ball:\n";
  fmt::format_to(o, "  diameter_mm: {}\n", num(rig.ball.diameter_m * kToMm));
  fmt::format_to(o, "  drag_n_s_per_m: {}\n", num(rig.ball.drag_n_s_per_m));
  fmt::format_to(o, "  friction_n: {}\n", num(rig.ball.friction_n));
  fmt::format_to(o, "  contact_stiffness_n_per_m: {}\n", num(rig.ball.contact_stiffness_n_per_m));
  fmt::format_to(o, "  contact_smoothing_mm: {}\n", num(rig.ball.contact_smoothing_m * kToMm));
  const CameraSettings& c = rig.camera;
  out += "camera:\n";
  fmt::format_to(o, "  width_px: {}\n", c.width_px);
  fmt::format_to(o, "  height_px: {}\n", c.height_px);
  fmt::format_to(o, "  fps: {}\n", num(c.fps));
  fmt::format_to(o, "  mm_per_px: {}\n", num(c.mm_per_px));
  fmt::format_to(o, "  centre_px: {}\n", pair(c.centre_px.x(), c.centre_px.y()));
  fmt::format_to(o, "  rotation_deg: {}\n", num(c.rotation_rad * kRadToDeg));
  if (c.lens.distorts()) {
    const auto& k = c.lens.distortion;
    out += "  lens:\n";
    fmt::format_to(o, "    focal_px: {}\n", pair(c.lens.focal_px.x(), c.lens.focal_px.y()));
    fmt::format_to(o, "    principal_px: {}\n", pair(c.lens.principal_px.x(), c.lens.principal_px.y()));
    fmt::format_to(o, "    distortion: [{}, {}, {}, {}, {}]   # k1, k2, p1, p2, k3\n", num(k[0]), num(k[1]), num(k[2]),
                   num(k[3]), num(k[4]));
  }
  const TrackerThresholds& t = rig.tracker;
  out += "tracker:\n";
  fmt::format_to(o, "  droplet_channel: {}\n", channelName(t.droplet_channel));
  fmt::format_to(o, "  droplet_contrast_threshold: {}\n", num(t.droplet_contrast_threshold));
  fmt::format_to(o, "  ball_colour: {}\n", channelName(t.ball_colour));
  fmt::format_to(o, "  ball_threshold: {}\n", num(t.ball_threshold));
  fmt::format_to(o, "  min_area_fraction: {}\n", num(t.min_area_fraction));
  fmt::format_to(o, "  max_area_fraction: {}\n", num(t.max_area_fraction));
  fmt::format_to(o, "  background_outlier_fraction: {}\n", num(t.background_outlier_fraction));
  fmt::format_to(o, "  blur_sigma_px: {}\n", num(t.blur_sigma_px));
  fmt::format_to(o, "  droplet_search_margin_mm: {}\n", num(t.droplet_search_margin_m * kToMm));
  fmt::format_to(o, "  ball_search_margin_mm: {}\n", num(t.ball_search_margin_m * kToMm));
  fmt::format_to(o, "control:\n  cycle_ms: {}\n", num(rig.cycle_s * 1e3));
  fmt::format_to(o, "workspace:\n  dish_diameter_mm: {}\n", num(rig.dish_diameter_m * kToMm));
  if (rig.field_map.kind == FieldMapSettings::Kind::kCalibrated) {
    const std::filesystem::path file = std::filesystem::absolute(rig.field_map.file);
    const std::filesystem::path base = std::filesystem::absolute(folder.empty() ? "." : folder);
    fmt::format_to(o, "field_map: {{kind: calibrated, file: {}}}\n", quoted(file.lexically_relative(base).string()));
  } else {
    out += "field_map: {kind: analytic}\n";
  }
  return out;
}

void saveRigFile(const std::string& file, const Rig& rig, const std::vector<std::string>& comment) {
  const std::string text = rigText(rig, comment, std::filesystem::path(file).parent_path().string());
  std::ofstream out(file);
  out << text;
  out.flush();
  if (!out) throw ConfigError(file, "", "cannot write the rig file");
}

}  // namespace ferro
