#include "ferro/model/rig.hpp"

#include <algorithm>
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
/// A focal length from a tenth to a hundred image sizes: from a fish-eye to a long telephoto.
constexpr double kMinFocalImageSizes = 0.1;
constexpr double kMaxFocalImageSizes = 100.0;
/// OpenCV's fits of real lenses stay within a few units; far beyond is a typing error.
constexpr double kMaxDistortionCoefficient = 1e3;
/// Thresholds and fractions lie strictly between 0 and 1.
constexpr double kMinFraction = 1e-3;
constexpr double kMaxFraction = 1.0 - 1e-3;
/// A blob ten times the expected area is something else.
constexpr double kMaxAreaFraction = 10.0;
constexpr double kMaxBlurSigmaPx = 10.0;
constexpr double kMaxSearchMarginMm = 100.0;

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
    std::error_code unreadable;  // a name too long, a loop of links: none is a field map file
    if (!std::filesystem::is_regular_file(settings.file, unreadable)) {
      s.fail("file", "expected a field map file, and " + quoteExcerpt(settings.file) + " is none");
    }
  } else if (s.has("file")) {
    s.fail("file", "only a calibrated field map takes a file");
  }
  s.finish();
  return settings;
}

/// `camera.lens: {focal_px: [fx, fy], principal_px: [cx, cy], distortion: [k1, k2, p1, p2, k3]}`,
/// as cv::calibrateCamera finds them (`ferro calibrate-camera` writes it).
LensSettings parseLens(YamlSection s, const CameraSettings& camera) {
  LensSettings lens;
  const double size = std::max(camera.width_px, camera.height_px);
  lens.focal_px = s.vec2("focal_px", kMinFocalImageSizes * size, kMaxFocalImageSizes * size);
  lens.principal_px = s.vec2("principal_px", -size, 2.0 * size);
  const std::vector<double> k = s.numbers("distortion", -kMaxDistortionCoefficient, kMaxDistortionCoefficient);
  if (k.size() != lens.distortion.size()) {
    s.fail("distortion", fmt::format("expected the five coefficients k1, k2, p1, p2, k3, got {}", k.size()));
  }
  std::copy(k.begin(), k.end(), lens.distortion.begin());
  if (lensFoldsWithin(lens, camera.width_px, camera.height_px)) {
    s.fail("distortion", fmt::format("these coefficients fold the image over within its {} x {} pixels (two points of "
                                     "the dish would land on one pixel); expected a lens that can be undone over the "
                                     "whole image",
                                     camera.width_px, camera.height_px));
  }
  s.finish();
  return lens;
}

TrackerThresholds::Channel parseChannel(YamlSection& s, const std::string& key, TrackerThresholds::Channel fallback) {
  static const std::vector<std::string> kNames = {"blue", "green", "red"};
  const std::string name = s.choice(key, kNames, kNames[static_cast<std::size_t>(fallback)]);
  return static_cast<TrackerThresholds::Channel>(std::find(kNames.begin(), kNames.end(), name) - kNames.begin());
}

/// The optional `tracker` section: what a lab with other lighting or another ball tunes.
TrackerThresholds parseTracker(YamlSection s) {
  TrackerThresholds t;
  t.droplet_channel = parseChannel(s, "droplet_channel", t.droplet_channel);
  t.droplet_contrast_threshold =
      s.number("droplet_contrast_threshold", kMinFraction, kMaxFraction, t.droplet_contrast_threshold);
  t.ball_colour = parseChannel(s, "ball_colour", t.ball_colour);
  t.ball_threshold = s.number("ball_threshold", kMinFraction, kMaxFraction, t.ball_threshold);
  t.min_area_fraction = s.number("min_area_fraction", kMinFraction, kMaxFraction, t.min_area_fraction);
  t.max_area_fraction = s.number("max_area_fraction", 1.0 + kMinFraction, kMaxAreaFraction, t.max_area_fraction);
  t.background_outlier_fraction =
      s.number("background_outlier_fraction", kMinFraction, kMaxFraction, t.background_outlier_fraction);
  t.blur_sigma_px = s.number("blur_sigma_px", 0.0, kMaxBlurSigmaPx, t.blur_sigma_px);
  t.droplet_search_margin_m =
      s.number("droplet_search_margin_mm", 0.0, kMaxSearchMarginMm, t.droplet_search_margin_m * 1e3) * 1e-3;
  t.ball_search_margin_m =
      s.number("ball_search_margin_mm", 0.0, kMaxSearchMarginMm, t.ball_search_margin_m * 1e3) * 1e-3;
  s.finish();
  return t;
}

/// A rig file's section read in full (every key required), or read over a rig it changes
/// (`plant.true_rig`: every key optional, the rig's value where none is given).
class RigKeys {
 public:
  RigKeys(YamlSection section, bool over) : s_(std::move(section)), over_(over) {}

  double number(const std::string& key, double min, double max, double base) {
    return over_ ? s_.number(key, min, max, base) : s_.number(key, min, max);
  }
  int integer(const std::string& key, int min, int max, int base) {
    return over_ ? s_.integer(key, min, max, base) : s_.integer(key, min, max);
  }
  Vec2 vec2(const std::string& key, double min, double max, const Vec2& base) {
    s_.allow(key);
    return over_ && !s_.has(key) ? base : s_.vec2(key, min, max);
  }
  std::vector<double> numbers(const std::string& key, double min, double max, const std::vector<double>& base) {
    s_.allow(key);
    return over_ && !s_.has(key) ? base : s_.numbers(key, min, max);
  }
  /// A nested section: required in a rig file, an empty one over a rig when not given.
  RigKeys section(const std::string& key) {
    s_.allow(key);
    if (over_ && !s_.has(key))
      return RigKeys(YamlSection(YAML::Node(YAML::NodeType::Map), s_.file(), s_.keyPath(key)), true);
    return RigKeys(s_.section(key), over_);
  }
  YamlSection& raw() { return s_; }
  bool over() const { return over_; }

 private:
  YamlSection s_;
  bool over_;
};

/// The sections of a rig file, read into `rig` (a whole rig from a file; or over `rig` when
/// `root.over()`).
void readRigSections(RigKeys root, const std::filesystem::path& base_dir, Rig& rig) {
  RigKeys coils = root.section("coils");
  std::vector<double> base_angles_deg;
  for (double a : rig.coils.angle_rad) base_angles_deg.push_back(a / kDegToRad);
  const std::vector<double> angles = coils.numbers("angles_deg", -360.0, 360.0, base_angles_deg);
  if (angles.size() != static_cast<std::size_t>(kNumCoils)) {
    coils.raw().fail("angles_deg", fmt::format("expected {} angles, got {}", kNumCoils, angles.size()));
  }
  for (int i = 0; i < kNumCoils; ++i)
    rig.coils.angle_rad[static_cast<size_t>(i)] = angles[static_cast<size_t>(i)] * kDegToRad;
  for (int i = 0; i < kNumCoils; ++i) {
    for (int j = 0; j < i; ++j) {
      const double apart = std::remainder(angles[static_cast<size_t>(i)] - angles[static_cast<size_t>(j)], 360.0);
      if (std::abs(apart) < kMinCoilSeparationDeg) {
        coils.raw().fail("angles_deg", fmt::format("coils {} and {} sit at the same angle; expected them at least {:g} "
                                                   "degrees apart",
                                                   j + 1, i + 1, kMinCoilSeparationDeg));
      }
    }
  }
  rig.coils.resistance_ohm = coils.number("resistance_ohm", 1e-3, 1e3, rig.coils.resistance_ohm);
  rig.coils.supply_v = coils.number("supply_v", 1e-3, 1e3, rig.coils.supply_v);
  rig.coils.max_current_a = coils.number("max_current_a", 1e-3, 100.0, rig.coils.max_current_a);
  if (rig.coils.max_current_a > rig.coils.supply_v / rig.coils.resistance_ohm * (1.0 + 1e-9)) {
    coils.raw().fail("max_current_a", fmt::format("expected at most supply_v / resistance_ohm = {:g} A",
                                                  rig.coils.supply_v / rig.coils.resistance_ohm));
  }
  rig.coils.source_distance_m =
      coils.number("source_distance_mm", 1.0, 1000.0, rig.coils.source_distance_m * 1e3) * 1e-3;
  rig.coils.centre_field_t = coils.number("centre_field_mt", 1e-3, 1e4, rig.coils.centre_field_t * 1e3) * 1e-3;
  coils.raw().finish();

  RigKeys droplet = root.section("droplet");
  DropletSettings& d = rig.droplet;
  d.volume_m3 = droplet.number("volume_ml", 1e-6, 10.0, d.volume_m3 * 1e6) * 1e-6;
  d.density_kg_m3 = droplet.number("density_kg_m3", 100.0, 20000.0, d.density_kg_m3);
  d.susceptibility = droplet.number("susceptibility", 1e-6, 100.0, d.susceptibility);
  d.saturation_field_t = droplet.number("saturation_field_mt", 1e-3, 1e4, d.saturation_field_t * 1e3) * 1e-3;
  d.drag_n_s_per_m = droplet.number("drag_n_s_per_m", 1e-9, 1.0, d.drag_n_s_per_m);
  d.footprint_radius_m = droplet.number("footprint_radius_mm", 1e-3, 100.0, d.footprint_radius_m * 1e3) * 1e-3;
  droplet.raw().finish();

  RigKeys deformation = root.section("deformation");
  rig.deformation.sigma_per_t =
      deformation.number("sigma_per_mt", 0.0, 100.0, rig.deformation.sigma_per_t * 1e-3) * 1e3;
  rig.deformation.sigma_max = deformation.number("sigma_max", 1.0 + 1e-6, 100.0, rig.deformation.sigma_max);
  deformation.raw().finish();

  RigKeys ball = root.section("ball");
  BallSettings& b = rig.ball;
  if (root.over() && ball.raw().has("diameter_mm")) {
    ball.raw().fail("diameter_mm",
                    "the objects' sizes are the scene's (the scenario's ball or objects), the same for "
                    "the plant and the tracker");
  }
  b.diameter_m = ball.number("diameter_mm", 1e-3, 100.0, b.diameter_m * 1e3) * 1e-3;
  b.drag_n_s_per_m = ball.number("drag_n_s_per_m", 1e-12, 1.0, b.drag_n_s_per_m);
  b.friction_n = ball.number("friction_n", 0.0, 1.0, b.friction_n);
  b.contact_stiffness_n_per_m = ball.number("contact_stiffness_n_per_m", 1e-9, 1e6, b.contact_stiffness_n_per_m);
  b.contact_smoothing_m = ball.number("contact_smoothing_mm", 1e-6, 10.0, b.contact_smoothing_m * 1e3) * 1e-3;
  ball.raw().finish();

  RigKeys camera = root.section("camera");
  CameraSettings& c = rig.camera;
  if (root.over()) {
    for (const char* key : {"width_px", "height_px", "fps"}) {
      if (camera.raw().has(key)) {
        camera.raw().fail(key, "the frames' size and rate are the camera's, the same for the renderer and the tracker");
      }
    }
  }
  c.width_px = camera.integer("width_px", bounds::kMinCameraSidePx, bounds::kMaxCameraSidePx, c.width_px);
  c.height_px = camera.integer("height_px", bounds::kMinCameraSidePx, bounds::kMaxCameraSidePx, c.height_px);
  if (static_cast<long>(c.width_px) * c.height_px > bounds::kMaxCameraPixels) {
    camera.raw().fail("height_px", fmt::format("expected at most {} pixels per frame, got {} x {}",
                                               bounds::kMaxCameraPixels, c.width_px, c.height_px));
  }
  c.fps = camera.number("fps", 0.1, bounds::kMaxCameraFps, c.fps);
  c.mm_per_px = camera.number("mm_per_px", 1e-4, 100.0, c.mm_per_px);
  c.centre_px = camera.vec2("centre_px", -1e5, 1e5, c.centre_px);
  c.rotation_rad = camera.raw().number("rotation_deg", -180.0, 180.0, c.rotation_rad / kDegToRad) * kDegToRad;
  if (camera.raw().has("lens")) c.lens = parseLens(camera.raw().section("lens"), c);
  camera.raw().finish();

  if (root.over()) {
    // What the software is, not the rig: the same for the plant and the controllers.
    static const std::pair<const char*, const char*> kSoftware[] = {
        {"name", "a rig's name"},
        {"control", "the control cycle is the loop's"},
        {"tracker", "the tracker's thresholds are the software's"},
        {"field_map", "the field map is what the controllers plan on; the plant keeps its own analytic truth"},
    };
    for (const auto& [key, why] : kSoftware) {
      if (root.raw().has(key)) root.raw().fail(key, std::string(why) + ", not the plant's: keep it in the rig file");
    }
  } else {
    if (root.raw().has("tracker")) rig.tracker = parseTracker(root.raw().section("tracker"));
    if (root.raw().has("field_map")) rig.field_map = parseFieldMap(root.raw().section("field_map"), base_dir);
    RigKeys control = root.section("control");
    rig.cycle_s = control.number("cycle_ms", 0.1, 10000.0, rig.cycle_s * 1e3) * 1e-3;
    control.raw().finish();
  }

  RigKeys workspace = root.section("workspace");
  rig.dish_diameter_m = workspace.number("dish_diameter_mm", 1.0, 10000.0, rig.dish_diameter_m * 1e3) * 1e-3;
  workspace.raw().finish();

  if (rig.dish_diameter_m / 2.0 >= rig.coils.source_distance_m) {
    workspace.raw().fail("dish_diameter_mm",
                         "expected the dish to lie inside the coils' sources (radius < coils.source_distance_mm)");
  }
  root.raw().finish();
}

Rig parseRigSection(YamlSection root, const std::filesystem::path& base_dir) {
  Rig rig;
  rig.name = root.text("name");
  readRigSections(RigKeys(std::move(root), false), base_dir, rig);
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

std::string UsableArea::text() const {
  constexpr double kMmPerM = 1e3;
  return fmt::format(
      "within {:g} mm of the dish centre and ±{:g} mm by ±{:g} mm of the centre of the camera's view (where it "
      "sees the droplet whole)",
      dish_radius_m * kMmPerM, view.half_width_m * kMmPerM, view.half_height_m * kMmPerM);
}

Rig loadRig(const std::string& file_or_builtin) {
  const std::string builtin = builtinRigText(file_or_builtin);
  if (!builtin.empty()) return parseRig(builtin, "built-in rig '" + file_or_builtin + "'");
  std::error_code unreadable;  // a name too long or a loop of links is no rig file either
  if (!std::filesystem::exists(file_or_builtin, unreadable)) {
    throw ConfigError(quoteExcerpt(file_or_builtin), "",
                      "no such rig file and no built-in rig of that name (built in: paper)");
  }
  return parseRigSection(YamlSection::fromFile(file_or_builtin), std::filesystem::path(file_or_builtin).parent_path());
}

Rig parseRig(const std::string& yaml_text, const std::string& label, const std::string& base_dir) {
  return parseRigSection(YamlSection::fromText(yaml_text, label), base_dir);
}

Rig overrideRig(const Rig& base, YamlSection keys) {
  Rig rig = base;
  readRigSections(RigKeys(std::move(keys), true), "", rig);
  return rig;
}

}  // namespace ferro
