#include "ferro/model/rig_file.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "ferro/model/config_error.hpp"

namespace ferro {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;
constexpr double kToMm = 1e3;
constexpr double kToMt = 1e3;
constexpr double kToMl = 1e6;

/// Fifteen significant digits: every double reads back within an ulp or two, and a value
/// that went through a unit conversion (72° -> rad -> °) reads as the round number it was.
std::string num(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.15g", v);
  return text;
}

/// A YAML double-quoted string: whatever the text holds, it reads back as itself.
std::string quoted(const std::string& text) {
  std::string out = "\"";
  for (char ch : text) {
    if (ch == '"' || ch == '\\') out += '\\';
    out += ch;
  }
  return out + "\"";
}

std::string pair(double a, double b) { return "[" + num(a) + ", " + num(b) + "]"; }

const char* channelName(TrackerThresholds::Channel c) {
  switch (c) {
    case TrackerThresholds::Channel::kBlue: return "blue";
    case TrackerThresholds::Channel::kGreen: return "green";
    case TrackerThresholds::Channel::kRed: return "red";
  }
  return "red";
}

}  // namespace

std::string rigText(const Rig& rig, const std::vector<std::string>& comment, const std::string& folder) {
  std::ostringstream out;
  out << "# Rig file (docs/rig.md). Units are in the key names.\n";
  for (const std::string& line : comment) out << "# " << line << "\n";
  out << "name: " << quoted(rig.name) << "\n";
  out << "coils:\n  angles_deg: [";
  for (int i = 0; i < kNumCoils; ++i) out << (i > 0 ? ", " : "") << num(rig.coils.angle_rad[static_cast<std::size_t>(i)] * kRadToDeg);
  out << "]\n";
  out << "  resistance_ohm: " << num(rig.coils.resistance_ohm) << "\n";
  out << "  supply_v: " << num(rig.coils.supply_v) << "\n";
  out << "  max_current_a: " << num(rig.coils.max_current_a) << "\n";
  out << "  source_distance_mm: " << num(rig.coils.source_distance_m * kToMm) << "\n";
  out << "  centre_field_mt: " << num(rig.coils.centre_field_t * kToMt) << "\n";
  out << "droplet:\n";
  out << "  volume_ml: " << num(rig.droplet.volume_m3 * kToMl) << "\n";
  out << "  density_kg_m3: " << num(rig.droplet.density_kg_m3) << "\n";
  out << "  susceptibility: " << num(rig.droplet.susceptibility) << "\n";
  out << "  saturation_field_mt: " << num(rig.droplet.saturation_field_t * kToMt) << "\n";
  out << "  drag_n_s_per_m: " << num(rig.droplet.drag_n_s_per_m) << "\n";
  out << "  footprint_radius_mm: " << num(rig.droplet.footprint_radius_m * kToMm) << "\n";
  out << "deformation:\n";
  out << "  sigma_per_mt: " << num(rig.deformation.sigma_per_t / kToMt) << "\n";
  out << "  sigma_max: " << num(rig.deformation.sigma_max) << "\n";
  out << "ball:\n";
  out << "  diameter_mm: " << num(rig.ball.diameter_m * kToMm) << "\n";
  out << "  drag_n_s_per_m: " << num(rig.ball.drag_n_s_per_m) << "\n";
  out << "  friction_n: " << num(rig.ball.friction_n) << "\n";
  out << "  contact_stiffness_n_per_m: " << num(rig.ball.contact_stiffness_n_per_m) << "\n";
  out << "  contact_smoothing_mm: " << num(rig.ball.contact_smoothing_m * kToMm) << "\n";
  const CameraSettings& c = rig.camera;
  out << "camera:\n";
  out << "  width_px: " << c.width_px << "\n";
  out << "  height_px: " << c.height_px << "\n";
  out << "  fps: " << num(c.fps) << "\n";
  out << "  mm_per_px: " << num(c.mm_per_px) << "\n";
  out << "  centre_px: " << pair(c.centre_px.x(), c.centre_px.y()) << "\n";
  out << "  rotation_deg: " << num(c.rotation_rad * kRadToDeg) << "\n";
  if (c.lens.distorts()) {
    const auto& k = c.lens.distortion;
    out << "  lens:\n";
    out << "    focal_px: " << pair(c.lens.focal_px.x(), c.lens.focal_px.y()) << "\n";
    out << "    principal_px: " << pair(c.lens.principal_px.x(), c.lens.principal_px.y()) << "\n";
    out << "    distortion: [" << num(k[0]) << ", " << num(k[1]) << ", " << num(k[2]) << ", " << num(k[3]) << ", "
        << num(k[4]) << "]   # k1, k2, p1, p2, k3\n";
  }
  const TrackerThresholds& t = rig.tracker;
  out << "tracker:\n";
  out << "  droplet_channel: " << channelName(t.droplet_channel) << "\n";
  out << "  droplet_contrast_threshold: " << num(t.droplet_contrast_threshold) << "\n";
  out << "  ball_colour: " << channelName(t.ball_colour) << "\n";
  out << "  ball_threshold: " << num(t.ball_threshold) << "\n";
  out << "  min_area_fraction: " << num(t.min_area_fraction) << "\n";
  out << "  max_area_fraction: " << num(t.max_area_fraction) << "\n";
  out << "  background_outlier_fraction: " << num(t.background_outlier_fraction) << "\n";
  out << "  blur_sigma_px: " << num(t.blur_sigma_px) << "\n";
  out << "  droplet_search_margin_mm: " << num(t.droplet_search_margin_m * kToMm) << "\n";
  out << "  ball_search_margin_mm: " << num(t.ball_search_margin_m * kToMm) << "\n";
  out << "control:\n  cycle_ms: " << num(rig.cycle_s * 1e3) << "\n";
  out << "workspace:\n  dish_diameter_mm: " << num(rig.dish_diameter_m * kToMm) << "\n";
  if (rig.field_map.kind == FieldMapSettings::Kind::kCalibrated) {
    const std::filesystem::path file = std::filesystem::absolute(rig.field_map.file);
    const std::filesystem::path base = std::filesystem::absolute(folder.empty() ? "." : folder);
    out << "field_map: {kind: calibrated, file: " << quoted(file.lexically_relative(base).string()) << "}\n";
  } else {
    out << "field_map: {kind: analytic}\n";
  }
  return out.str();
}

void saveRigFile(const std::string& file, const Rig& rig, const std::vector<std::string>& comment) {
  const std::string text = rigText(rig, comment, std::filesystem::path(file).parent_path().string());
  std::ofstream out(file);
  out << text;
  out.flush();
  if (!out) throw ConfigError(file, "", "cannot write the rig file");
}

}  // namespace ferro
