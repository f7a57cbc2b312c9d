#include "ferro/model/rig.hpp"

#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "ferro/model/config_error.hpp"
#include "ferro/model/input_bounds.hpp"
#include "ferro/model/yaml_section.hpp"

namespace ferro {
namespace {

constexpr double kMu0 = 4e-7 * M_PI;
constexpr double kDegToRad = M_PI / 180.0;
/// Two coils closer than this act as one: the currents that share their pull are then
/// arbitrary, and the actuation matrix loses rank.
constexpr double kMinCoilSeparationDeg = 1.0;

const char* const kPaperRigText =
#include "ferro/model/builtin_rigs.inc"
    ;

/// `field_map: {kind: analytic}` or `{kind: calibrated, file: FIELD.yaml}`, the file relative to
/// `base_dir` (the rig file's folder).
FieldMapSettings parseFieldMap(YamlSection s, const std::filesystem::path& base_dir) {
  FieldMapSettings settings;
  if (s.choice("kind", {"analytic", "calibrated"}) == "calibrated") {
    settings.kind = FieldMapSettings::Kind::kCalibrated;
    const std::filesystem::path file = s.text("file");
    settings.file = (file.is_absolute() ? file : base_dir / file).string();
    if (!std::filesystem::is_regular_file(settings.file)) {
      s.fail("file", "expected a field map file, and " + quoteExcerpt(settings.file) + " is none");
    }
  } else if (s.has("file")) {
    s.fail("file", "only a calibrated field map takes a file");
  }
  s.finish();
  return settings;
}

Rig parseRigSection(YamlSection root, const std::filesystem::path& base_dir) {
  Rig rig;
  rig.name = root.text("name");

  YamlSection coils = root.section("coils");
  const std::vector<double> angles = coils.numbers("angles_deg", -360.0, 360.0);
  if (angles.size() != static_cast<std::size_t>(kNumCoils)) {
    coils.fail("angles_deg", fmt::format("expected {} angles, got {}", kNumCoils, angles.size()));
  }
  for (int i = 0; i < kNumCoils; ++i) rig.coils.angle_rad[static_cast<size_t>(i)] = angles[static_cast<size_t>(i)] * kDegToRad;
  for (int i = 0; i < kNumCoils; ++i) {
    for (int j = 0; j < i; ++j) {
      const double apart = std::remainder(angles[static_cast<size_t>(i)] - angles[static_cast<size_t>(j)], 360.0);
      if (std::abs(apart) < kMinCoilSeparationDeg) {
        coils.fail("angles_deg", fmt::format("coils {} and {} sit at the same angle; expected them at least {:g} "
                                             "degrees apart",
                                             j + 1, i + 1, kMinCoilSeparationDeg));
      }
    }
  }
  rig.coils.resistance_ohm = coils.number("resistance_ohm", 1e-3, 1e3);
  rig.coils.supply_v = coils.number("supply_v", 1e-3, 1e3);
  rig.coils.max_current_a = coils.number("max_current_a", 1e-3, 100.0);
  if (rig.coils.max_current_a > rig.coils.supply_v / rig.coils.resistance_ohm * (1.0 + 1e-9)) {
    coils.fail("max_current_a", fmt::format("expected at most supply_v / resistance_ohm = {:g} A",
                                            rig.coils.supply_v / rig.coils.resistance_ohm));
  }
  rig.coils.source_distance_m = coils.number("source_distance_mm", 1.0, 1000.0) * 1e-3;
  rig.coils.centre_field_t = coils.number("centre_field_mt", 1e-3, 1e4) * 1e-3;
  coils.finish();

  YamlSection droplet = root.section("droplet");
  rig.droplet.volume_m3 = droplet.number("volume_ml", 1e-6, 10.0) * 1e-6;
  rig.droplet.density_kg_m3 = droplet.number("density_kg_m3", 100.0, 20000.0);
  rig.droplet.susceptibility = droplet.number("susceptibility", 1e-6, 100.0);
  rig.droplet.saturation_field_t = droplet.number("saturation_field_mt", 1e-3, 1e4) * 1e-3;
  rig.droplet.drag_n_s_per_m = droplet.number("drag_n_s_per_m", 1e-9, 1.0);
  rig.droplet.footprint_radius_m = droplet.number("footprint_radius_mm", 1e-3, 100.0) * 1e-3;
  droplet.finish();

  YamlSection deformation = root.section("deformation");
  rig.deformation.sigma_per_t = deformation.number("sigma_per_mt", 0.0, 100.0) * 1e3;
  rig.deformation.sigma_max = deformation.number("sigma_max", 1.0 + 1e-6, 100.0);
  deformation.finish();

  YamlSection ball = root.section("ball");
  rig.ball.diameter_m = ball.number("diameter_mm", 1e-3, 100.0) * 1e-3;
  rig.ball.drag_n_s_per_m = ball.number("drag_n_s_per_m", 1e-12, 1.0);
  rig.ball.friction_n = ball.number("friction_n", 0.0, 1.0);
  rig.ball.contact_stiffness_n_per_m = ball.number("contact_stiffness_n_per_m", 1e-9, 1e6);
  rig.ball.contact_smoothing_m = ball.number("contact_smoothing_mm", 1e-6, 10.0) * 1e-3;
  ball.finish();

  YamlSection camera = root.section("camera");
  rig.camera.width_px = camera.integer("width_px", 16, 16384);
  rig.camera.height_px = camera.integer("height_px", 16, 16384);
  if (static_cast<long>(rig.camera.width_px) * rig.camera.height_px > bounds::kMaxCameraPixels) {
    camera.fail("height_px", fmt::format("expected at most {} pixels per frame, got {} x {}", bounds::kMaxCameraPixels,
                                         rig.camera.width_px, rig.camera.height_px));
  }
  rig.camera.fps = camera.number("fps", 0.1, 10000.0);
  rig.camera.mm_per_px = camera.number("mm_per_px", 1e-4, 100.0);
  rig.camera.centre_px = camera.vec2("centre_px", -1e5, 1e5);
  camera.finish();

  if (root.has("field_map")) rig.field_map = parseFieldMap(root.section("field_map"), base_dir);

  YamlSection control = root.section("control");
  rig.cycle_s = control.number("cycle_ms", 0.1, 10000.0) * 1e-3;
  control.finish();

  YamlSection workspace = root.section("workspace");
  rig.dish_diameter_m = workspace.number("dish_diameter_mm", 1.0, 10000.0) * 1e-3;
  workspace.finish();

  if (rig.dish_diameter_m / 2.0 >= rig.coils.source_distance_m) {
    workspace.fail("dish_diameter_mm", "expected the dish to lie inside the coils' sources (radius < coils.source_distance_mm)");
  }
  root.finish();
  return rig;
}

}  // namespace

double DropletSettings::forceCoefficient() const {
  return volume_m3 * susceptibility / (kMu0 * (1.0 + susceptibility));
}

std::string builtinRigText(const std::string& name) {
  if (name == "paper") return kPaperRigText;
  return {};
}

Rig loadRig(const std::string& file_or_builtin) {
  const std::string builtin = builtinRigText(file_or_builtin);
  if (!builtin.empty()) return parseRig(builtin, "built-in rig '" + file_or_builtin + "'");
  if (!std::filesystem::exists(file_or_builtin)) {
    throw ConfigError(file_or_builtin, "", "no such rig file and no built-in rig of that name (built in: paper)");
  }
  return parseRigSection(YamlSection::fromFile(file_or_builtin), std::filesystem::path(file_or_builtin).parent_path());
}

Rig parseRig(const std::string& yaml_text, const std::string& label, const std::string& base_dir) {
  return parseRigSection(YamlSection::fromText(yaml_text, label), base_dir);
}

}  // namespace ferro
