#include "ferro/app/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

#include "ferro/app/input_bounds.hpp"
#include "ferro/app/sha256.hpp"
#include "ferro/model/config_error.hpp"
#include "ferro/model/plant.hpp"
#include "ferro/model/yaml_section.hpp"
#include "ferro/tasks/task_goals.hpp"

namespace ferro::app {
namespace {

constexpr double kMm = 1e-3;
constexpr double kDeg = M_PI / 180.0;
/// Generous bounds on coordinates in files [mm]; the dish check is separate.
constexpr double kCoordMm = 1000.0;
/// A droplet whose volume changes by more than 1 % a second is gone within the minute.
constexpr double kMaxVolumeChangePerS = 0.01;
/// The plant's true drag and force coefficient may be a tenth to ten times the rig's.
constexpr double kMinTrueScale = 0.1;
constexpr double kMaxTrueScale = 10.0;
/// Objects' sizes (issue 15): the paper's balls and discs are 1 to 4 mm across.
constexpr double kMinObjectDiameterMm = 1.0;
constexpr double kMaxObjectDiameterMm = 4.0;
/// Bodies may start touching, overlapping by at most this much [mm]: a tenth of a pixel more
/// would start with a push the objects' contact resolves with a jolt.
constexpr double kStartOverlapToleranceMm = 0.05;
/// Obstacles' sizes [mm]: from a hair-thin wall to a post as wide as the droplet is long.
constexpr double kMinObstacleSizeMm = 0.1;
constexpr double kMaxObstacleSizeMm = 20.0;

/// The scenario's name names its run folders (runs/<name>-<controller>, a study's
/// runs/<name>/...): plain letters, digits, '.', '_' and '-', not starting with a dot, so that
/// no name can climb out of the output folder or hide in it.
void requireSafeName(YamlSection& s, const std::string& key, const std::string& name) {
  const auto plain = [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
           c == '-';
  };
  const bool ok = !name.empty() && name.size() <= bounds::kMaxNameLength && name.front() != '.' &&
                  name.front() != '-' && std::all_of(name.begin(), name.end(), plain);
  if (!ok) {
    s.fail(key, fmt::format("expected a name of 1 to {} letters, digits, '.', '_' or '-', not starting with '.' or '-' "
                            "(it names the run's folders), got {}",
                            bounds::kMaxNameLength, quoteExcerpt(name)));
  }
}

void requireInDish(YamlSection& s, const std::string& key, const Vec2& p, const Rig& rig);

/// A body of `radius` at p lies wholly inside the dish.
void requireWhollyInDish(YamlSection& s, const std::string& key, const Vec2& p, double radius, const Rig& rig) {
  if (p.norm() + radius >= rig.dish_diameter_m / 2.0) {
    s.fail(key,
           fmt::format("expected it wholly inside the dish (radius {:g} mm), but it reaches {:g} mm from the centre",
                       rig.dish_diameter_m / 2.0 / kMm, (p.norm() + radius) / kMm));
  }
}

ObjectColour parseColour(YamlSection& s) {
  const std::string colour = s.choice("colour", {"red", "green", "blue", "yellow", "white"});
  return colour == "red"      ? ObjectColour::kRed
         : colour == "green"  ? ObjectColour::kGreen
         : colour == "blue"   ? ObjectColour::kBlue
         : colour == "yellow" ? ObjectColour::kYellow
                              : ObjectColour::kWhite;
}

/// `objects:`: each with its id, shape, size, colour and start; drag and friction scale from
/// the rig's ball unless given.
void parseObjects(YamlSection& root, Scenario& sc) {
  std::vector<YamlSection> items = root.sections("objects");
  const int already = static_cast<int>(sc.scene.objects.size());
  if (items.empty() || already + static_cast<int>(items.size()) > kMaxObjects) {
    root.fail("objects", fmt::format("expected 1 to {} objects in the scene{}, got {}", kMaxObjects,
                                     already > 0 ? " (with the ball of initial.ball_mm)" : "",
                                     already + static_cast<int>(items.size())));
  }
  for (YamlSection& item : items) {
    const std::string id = item.text("id");
    requireSafeName(item, "id", id);
    if (sc.scene.indexOf(id) >= 0) {
      item.fail("id", fmt::format("expected a unique id, but '{}' names an earlier object{}", id,
                                  id == "ball" && already > 0 ? " (the ball of initial.ball_mm is 'ball')" : ""));
    }
    const ObjectShape shape =
        item.choice("shape", {"ball", "disc"}) == "disc" ? ObjectShape::kDisc : ObjectShape::kBall;
    const double diameter = item.number("diameter_mm", kMinObjectDiameterMm, kMaxObjectDiameterMm) * kMm;
    SceneObject object = sizedObject(sc.rig, shape, diameter);
    object.id = id;
    object.colour = parseColour(item);
    object.drag_n_s_per_m = item.number("drag_n_s_per_m", 1e-9, 1.0, object.drag_n_s_per_m);
    object.friction_n = item.number("friction_n", 0.0, 1e-3, object.friction_n);
    const Vec2 at = item.vec2("at_mm", -kCoordMm, kCoordMm) * kMm;
    requireWhollyInDish(item, "at_mm", at, diameter / 2.0, sc.rig);
    item.finish();
    sc.scene.objects.push_back(object);
    sc.initial_objects.push_back(at);
  }
}

/// `obstacles:`: walls (segments with a thickness) and posts (discs), wholly inside the dish.
void parseObstacles(YamlSection& root, Scenario& sc) {
  std::vector<YamlSection> items = root.sections("obstacles");
  if (items.empty() || static_cast<int>(items.size()) > kMaxObstacles) {
    root.fail("obstacles", fmt::format("expected 1 to {} obstacles, got {}", kMaxObstacles, items.size()));
  }
  for (YamlSection& item : items) {
    Obstacle obstacle;
    if (item.choice("kind", {"wall", "post"}) == "wall") {
      obstacle.kind = Obstacle::Kind::kWall;
      obstacle.from = item.vec2("from_mm", -kCoordMm, kCoordMm) * kMm;
      obstacle.to = item.vec2("to_mm", -kCoordMm, kCoordMm) * kMm;
      if ((obstacle.to - obstacle.from).norm() <= 0.0) item.fail("to_mm", "expected a point different from from_mm");
      obstacle.radius_m = item.number("thickness_mm", kMinObstacleSizeMm, kMaxObstacleSizeMm) * kMm / 2.0;
      requireWhollyInDish(item, "from_mm", obstacle.from, obstacle.radius_m, sc.rig);
      requireWhollyInDish(item, "to_mm", obstacle.to, obstacle.radius_m, sc.rig);
    } else {
      obstacle.kind = Obstacle::Kind::kPost;
      obstacle.from = obstacle.to = item.vec2("at_mm", -kCoordMm, kCoordMm) * kMm;
      obstacle.radius_m = item.number("diameter_mm", kMinObstacleSizeMm, kMaxObstacleSizeMm) * kMm / 2.0;
      requireWhollyInDish(item, "at_mm", obstacle.from, obstacle.radius_m, sc.rig);
    }
    item.finish();
    sc.scene.obstacles.push_back(obstacle);
  }
}

/// Where the bodies start: objects may touch but not overlap by more than the tolerance, and
/// start clear of the droplet's undeformed disc; the droplet starts clear of every obstacle.
void requireApartAtStart(const std::string& label, const Scenario& sc, bool ball_from_initial) {
  const double tolerance = kStartOverlapToleranceMm * kMm;
  const double droplet_radius = sc.rig.droplet.footprint_radius_m;
  const auto fail = [&](const std::string& key, const std::string& problem) {
    YamlSection(YAML::Node(YAML::NodeType::Map), label, "").fail(key, problem);
  };
  const auto objectKey = [&](std::size_t i) {
    return ball_from_initial && i == 0 ? std::string("initial.ball_mm")
                                       : fmt::format("objects[{}].at_mm", i - (ball_from_initial ? 1 : 0));
  };
  const auto obstacleKey = [&](std::size_t k) { return fmt::format("obstacles[{}]", k); };
  for (std::size_t k = 0; k < sc.scene.obstacles.size(); ++k) {
    const Obstacle& obstacle = sc.scene.obstacles[k];
    const double gap = (sc.initial_droplet - obstacle.nearestAxisPoint(sc.initial_droplet)).norm() - obstacle.radius_m -
                       droplet_radius;
    if (gap < 0.0) {
      fail("initial.droplet_mm", fmt::format("expected the droplet (radius {:g} mm) to start clear of {}, but they "
                                             "overlap by {:.3f} mm",
                                             droplet_radius / kMm, obstacleKey(k), -gap / kMm));
    }
  }
  for (std::size_t i = 0; i < sc.scene.objects.size(); ++i) {
    const Vec2& p = sc.initial_objects[i];
    const double r = sc.scene.objects[i].diameter_m / 2.0;
    const std::string& id = sc.scene.objects[i].id;
    // The ball of initial.ball_mm has its own check below, with the message it always had.
    if (!(ball_from_initial && i == 0) && (p - sc.initial_droplet).norm() < droplet_radius + r) {
      fail(objectKey(i),
           fmt::format("expected object {} to start clear of the droplet (centres at least {:g} mm apart)", id,
                       (droplet_radius + r) / kMm));
    }
    for (std::size_t j = 0; j < i; ++j) {
      const double gap = (p - sc.initial_objects[j]).norm() - r - sc.scene.objects[j].diameter_m / 2.0;
      if (gap < -tolerance) {
        fail(objectKey(i), fmt::format("objects {} and {} overlap by {:.3f} mm at the start; they may touch, "
                                       "overlapping by at most {:g} mm",
                                       id, sc.scene.objects[j].id, -gap / kMm, kStartOverlapToleranceMm));
      }
    }
    for (std::size_t k = 0; k < sc.scene.obstacles.size(); ++k) {
      const Obstacle& obstacle = sc.scene.obstacles[k];
      const double gap = (p - obstacle.nearestAxisPoint(p)).norm() - r - obstacle.radius_m;
      if (gap < -tolerance) {
        fail(objectKey(i), fmt::format("object {} overlaps {} by {:.3f} mm at the start; it may touch it, "
                                       "overlapping by at most {:g} mm",
                                       id, obstacleKey(k), -gap / kMm, kStartOverlapToleranceMm));
      }
    }
  }
}

void requireInDish(YamlSection& s, const std::string& key, const Vec2& p, const Rig& rig) {
  if (p.norm() >= rig.dish_diameter_m / 2.0) {
    s.fail(key, fmt::format("expected a point inside the dish (radius {:g} mm)", rig.dish_diameter_m / 2.0 / kMm));
  }
}

struct ParsedPath {
  std::shared_ptr<const control::Path> path;
  bool is_circle = false;
  Vec2 circle_center = Vec2::Zero();
};

/// `needs_end`: a transport delivers its ball at the path's end, so a circle must have laps.
ParsedPath parsePath(YamlSection s, const Rig& rig, bool needs_end) {
  const std::string kind = s.choice("kind", {"circle", "line", "polyline"});
  ParsedPath parsed;
  std::shared_ptr<const control::Path>& path = parsed.path;
  if (kind == "circle") {
    const Vec2 center = s.vec2("center_mm", -kCoordMm, kCoordMm) * kMm;
    parsed.is_circle = true;
    parsed.circle_center = center;
    const double radius = s.number("diameter_mm", 1e-3, kCoordMm) * kMm / 2.0;
    // The dish is a disc: the circle lies in it when its farthest point does.
    if (center.norm() + radius >= rig.dish_diameter_m / 2.0) {
      s.fail("diameter_mm",
             fmt::format("expected the circle inside the dish (radius {:g} mm)", rig.dish_diameter_m / 2.0 / kMm));
    }
    const bool has_omega = s.has("omega_rad_s");
    const bool has_speed = s.has("speed_mm_s");
    if (has_omega == has_speed) s.fail("omega_rad_s", "give exactly one of omega_rad_s and speed_mm_s");
    double omega = 0.0;
    if (has_omega) {
      omega = s.number("omega_rad_s", -100.0, 100.0);
      if (omega == 0.0) s.fail("omega_rad_s", "expected a non-zero rate (its sign is the direction)");
    } else {
      const double speed = s.number("speed_mm_s", -1000.0, 1000.0) * kMm;
      if (speed == 0.0) s.fail("speed_mm_s", "expected a non-zero speed (its sign is the direction)");
      omega = speed / radius;
    }
    const double phase = s.number("phase_deg", -360.0, 360.0, 0.0) * kDeg;
    const double laps = s.number("laps", 0.0, 1e4, 0.0);
    if (needs_end && laps == 0.0) {
      s.fail("laps", "expected laps > 0: a transport's ball is delivered at the end of its path");
    }
    path = control::makeCircle(center, radius, omega, phase, laps);
  } else if (kind == "line") {
    const Vec2 from = s.vec2("from_mm", -kCoordMm, kCoordMm) * kMm;
    const Vec2 to = s.vec2("to_mm", -kCoordMm, kCoordMm) * kMm;
    // The dish is convex: a segment lies in it when its ends do.
    requireInDish(s, "from_mm", from, rig);
    requireInDish(s, "to_mm", to, rig);
    if ((to - from).norm() <= 0.0) s.fail("to_mm", "expected a point different from from_mm");
    path = control::makeLine(from, to, s.number("speed_mm_s", 1e-3, 1000.0) * kMm);
  } else {
    std::vector<Vec2> points = s.points("points_mm", -kCoordMm, kCoordMm);
    if (points.size() < 2) s.fail("points_mm", "expected at least two points");
    for (std::size_t i = 1; i < points.size(); ++i) {
      if (points[i] == points[i - 1])
        s.fail("points_mm", fmt::format("consecutive points {} and {} coincide", i - 1, i));
    }
    for (Vec2& p : points) {
      p *= kMm;
      requireInDish(s, "points_mm", p, rig);
    }
    const double speed = s.number("speed_mm_s", 1e-3, 1000.0) * kMm;
    path = control::makePolyline(points, speed, s.boolean("closed", false));
  }
  s.finish();
  return parsed;
}

control::DeformationSpec parseDeformation(YamlSection s, const ParsedPath& path, const Rig& rig) {
  control::DeformationSpec spec;
  const std::string mode = s.choice("mode", {"none", "radial", "tangential", "fixed"});
  if (mode == "none") {
    spec.mode = control::DeformationMode::kNone;
  } else {
    spec.mode = mode == "radial"       ? control::DeformationMode::kRadial
                : mode == "tangential" ? control::DeformationMode::kTangential
                                       : control::DeformationMode::kFixed;
    spec.sigma = s.number("sigma", 1.0, rig.deformation.sigma_max - 1e-6);
    if (spec.sigma == 1.0)
      s.fail("sigma", "expected more than 1: a round droplet needs no field to hold it (mode: none)");
    if (spec.mode == control::DeformationMode::kFixed) spec.angle_rad = s.number("angle_deg", -360.0, 360.0) * kDeg;
    spec.tolerance_rad = s.number("tolerance_deg", 0.1, 45.0, spec.tolerance_rad / kDeg) * kDeg;
    if (s.has("sigma_tolerance")) {
      spec.sigma_tolerance = s.number("sigma_tolerance", 1e-3, rig.deformation.sigma_max - 1.0);
      if (!(spec.sigma + spec.sigma_tolerance < rig.deformation.sigma_max)) {
        s.fail("sigma_tolerance", fmt::format("sigma + sigma_tolerance must stay below the rig's sigma_max ({})",
                                              rig.deformation.sigma_max));
      }
    }
    if (spec.mode == control::DeformationMode::kRadial) {
      if (!path.is_circle) s.fail("mode", "radial deformation needs a circle path (it points at the centre)");
      spec.center = path.circle_center;
    }
  }
  s.finish();
  return spec;
}

/// The scene with plant_rig's ball behind every object whose drag or friction is the rig ball's:
/// an object's value equal to what sizedObject makes of the controllers' rig came from it.
Scene plantScene(const Scenario& sc) {
  Scene scene = sc.scene;
  for (SceneObject& object : scene.objects) {
    const SceneObject nominal = sizedObject(sc.rig, object.shape, object.diameter_m);
    const SceneObject truth = sizedObject(sc.plant_rig, object.shape, object.diameter_m);
    if (object.drag_n_s_per_m == nominal.drag_n_s_per_m) object.drag_n_s_per_m = truth.drag_n_s_per_m;
    if (object.friction_n == nominal.friction_n) object.friction_n = truth.friction_n;
  }
  return scene;
}

void parsePlant(YamlSection s, Scenario& sc, std::optional<PlantProfile> profile) {
  // The profile is read first: every other key's default is the profile's.
  const std::string named = s.choice("profile", plantProfileNames(), toString(PlantProfile::kIdeal));
  sc.profile = profile ? *profile : plantProfileFromName(named);
  const PlantProfileDefaults defaults = plantProfileDefaults(sc.profile);
  if (defaults.paper_rig_drag_n_s_per_m && !builtinRigText(sc.rig_source).empty()) {
    sc.rig.droplet.drag_n_s_per_m = *defaults.paper_rig_drag_n_s_per_m;
  }
  sc.plant = defaults.plant;
  sc.camera = defaults.camera;
  sc.tracker_noise_m = defaults.tracker_noise_m;
  PlantSettings& p = sc.plant;
  p.seed = static_cast<std::uint64_t>(s.integer("seed", 0, 2147483647, static_cast<int>(defaults.plant.seed)));
  sc.camera_noise_m = s.number("camera_noise_mm", 0.0, 10.0, defaults.camera_noise_m / kMm) * kMm;
  sc.latency_cycles = s.integer("latency_cycles", 0, 50, defaults.latency_cycles);
  const std::vector<int> disabled =
      s.has("disabled_coils") ? s.integers("disabled_coils", 1, kNumCoils) : std::vector<int>{};
  p.disabled_coils.clear();
  for (int coil : disabled) {
    if (std::count(disabled.begin(), disabled.end(), coil) > 1) {
      s.fail("disabled_coils", fmt::format("names coil {} twice", coil));
    }
    p.disabled_coils.push_back(coil - 1);
  }
  if (kNumCoils - static_cast<int>(disabled.size()) < kMinLiveCoils) {
    s.fail("disabled_coils", fmt::format("leaves {} coils working; at least {} are needed to steer",
                                         kNumCoils - static_cast<int>(disabled.size()), kMinLiveCoils));
  }
  p.saturating_magnetisation = s.boolean("saturating_magnetisation", p.saturating_magnetisation);
  p.finite_size_force = s.boolean("finite_size_force", p.finite_size_force);
  p.shape_time_constant_s = s.number("shape_time_constant_ms", 0.0, 1e4, p.shape_time_constant_s * 1e3) * 1e-3;
  p.axis_time_constant_s = s.number("axis_time_constant_ms", 0.0, 1e4, p.axis_time_constant_s * 1e3) * 1e-3;
  p.drag_anisotropy_exponent = s.number("drag_anisotropy_exponent", 0.0, 3.0, p.drag_anisotropy_exponent);
  p.coil_time_constant_s = s.number("coil_time_constant_ms", 0.0, 1e3, p.coil_time_constant_s * 1e3) * 1e-3;
  p.current_quantum_a = s.number("current_quantum_ma", 0.0, 1e3, p.current_quantum_a * 1e3) * 1e-3;
  p.calibration_error = s.number("calibration_error", 0.0, 0.5, p.calibration_error);
  p.axis_hold_field_t = s.number("axis_hold_field_mt", 0.0, 10.0, p.axis_hold_field_t * 1e3) * 1e-3;
  p.ball_friction = s.boolean("ball_friction", p.ball_friction);
  p.ball_friction_width = s.number("ball_friction_width", 1e-3, 10.0, p.ball_friction_width);
  p.dish_wall = s.boolean("dish_wall", p.dish_wall);
  p.dish_wall_stiffness_n_per_m = s.number("dish_wall_stiffness_n_per_m", 1e-6, 1e3, p.dish_wall_stiffness_n_per_m);
  p.object_contact_stiffness_n_per_m =
      s.number("object_contact_stiffness_n_per_m", 1e-6, 1e3, p.object_contact_stiffness_n_per_m);
  p.object_contact_smoothing_m =
      s.number("object_contact_smoothing_mm", 1e-4, 1.0, p.object_contact_smoothing_m / kMm) * kMm;
  p.disturbance_force_n = s.number("disturbance_force_n", 0.0, 1e-3, p.disturbance_force_n);
  p.disturbance_time_constant_s = s.number("disturbance_time_constant_s", 1e-3, 1e4, p.disturbance_time_constant_s);
  p.pinning_static_force_n = s.number("pinning_static_force_n", 0.0, 1e-3, p.pinning_static_force_n);
  p.pinning_sliding_force_n = s.number("pinning_sliding_force_n", 0.0, 1e-3, p.pinning_sliding_force_n);
  if (p.pinning_sliding_force_n > p.pinning_static_force_n) {
    s.fail("pinning_sliding_force_n",
           fmt::format("expected at most pinning_static_force_n ({:g} N): a contact line holds at rest at least as "
                       "hard as while it slides",
                       p.pinning_static_force_n));
  }
  p.pinning_release_speed_m_s =
      s.number("pinning_release_speed_mm_s", 1e-3, 1e3, p.pinning_release_speed_m_s / kMm) * kMm;
  p.pinning_onset_width = s.number("pinning_onset_width", 1e-3, 10.0, p.pinning_onset_width);
  p.pinning_heterogeneity = s.number("pinning_heterogeneity", 0.0, 2.0, p.pinning_heterogeneity);
  if (s.has("ball_friction_n")) p.ball_friction_n = s.number("ball_friction_n", 0.0, 1e-3);
  p.floor_slope_force_n = s.number("floor_slope_force_n", 0.0, 1e-3, p.floor_slope_force_n);
  p.floor_correlation_length_m =
      s.number("floor_correlation_length_mm", 1e-3, 1e3, p.floor_correlation_length_m / kMm) * kMm;
  p.taper_gain = s.number("taper_gain", 0.0, 10.0, p.taper_gain);
  p.substep_s = s.number("substep_ms", 1e-3, 20.0, p.substep_s * 1e3) * 1e-3;
  // Wiring mistakes for `ferro check-rig` to find, 1-based in the file.
  p.swapped_coils.clear();
  std::array<int, kNumCoils> swapped{};
  for (const std::array<int, 2>& pair :
       s.has("swapped_coils") ? s.integerPairs("swapped_coils", 1, kNumCoils) : std::vector<std::array<int, 2>>{}) {
    if (pair[0] == pair[1]) s.fail("swapped_coils", fmt::format("swaps coil {} with itself", pair[0]));
    for (int coil : pair) {
      if (++swapped[static_cast<size_t>(coil - 1)] > 1) {
        s.fail("swapped_coils", fmt::format("names coil {} in more than one pair", coil));
      }
    }
    p.swapped_coils.push_back({pair[0] - 1, pair[1] - 1});
  }
  const std::vector<int> inverted =
      s.has("inverted_coils") ? s.integers("inverted_coils", 1, kNumCoils) : std::vector<int>{};
  p.inverted_coils.clear();
  for (int coil : inverted) {
    if (std::count(inverted.begin(), inverted.end(), coil) > 1) {
      s.fail("inverted_coils", fmt::format("names coil {} twice", coil));
    }
    p.inverted_coils.push_back(coil - 1);
  }
  p.drag_scale = s.number("drag_scale", kMinTrueScale, kMaxTrueScale, p.drag_scale);
  p.force_scale = s.number("force_scale", kMinTrueScale, kMaxTrueScale, p.force_scale);
  p.volume_change_per_s =
      s.number("volume_change_per_s", -kMaxVolumeChangePerS, kMaxVolumeChangePerS, p.volume_change_per_s);
  sc.plant_rig = s.has("true_rig") ? overrideRig(sc.rig, s.section("true_rig")) : sc.rig;
  sc.plant_scene = plantScene(sc);
  const double longest_s = Plant::longestBallSubstep(sc.plant_rig, p);
  if (sc.has_ball && !(p.substep_s < longest_s)) {
    s.fail("substep_ms", fmt::format("expected less than {:g} ms with a ball (2 x ball drag / contact stiffness: the "
                                     "ball is stepped explicitly)",
                                     longest_s * 1e3));
  }
  s.finish();
}

/// The object of a task's `key` by its id.
int objectIndex(YamlSection& s, const std::string& key, const std::string& id, const Scenario& sc) {
  const int index = sc.scene.indexOf(id);
  if (index < 0) {
    std::string ids;
    for (const SceneObject& o : sc.scene.objects) ids += (ids.empty() ? "" : ", ") + o.id;
    s.fail(key, fmt::format("expected the id of one of the scene's objects ({}), got {}", ids, quoteExcerpt(id)));
  }
  return index;
}

tasks::ObjectSelector parseSelector(YamlSection s) {
  tasks::ObjectSelector select;
  if (s.has("colour")) select.colour = parseColour(s);
  if (s.has("shape")) {
    select.shape = s.choice("shape", {"ball", "disc"}) == "disc" ? ObjectShape::kDisc : ObjectShape::kBall;
  }
  if (s.has("diameter_mm")) {
    const std::vector<double> range = s.numbers("diameter_mm", 0.0, 1e3);
    if (range.size() != 2 || range[0] > range[1]) {
      s.fail("diameter_mm", "expected a range [smallest, largest] of diameters in mm");
    }
    select.diameter_m = std::array<double, 2>{range[0] * kMm, range[1] * kMm};
  }
  s.finish();
  return select;
}

/// A place for an object of radius r at p: inside the usable area and clear of every obstacle.
void requirePlaceForObject(YamlSection& s, const std::string& key, const Vec2& p, double radius, const Scenario& sc) {
  const UsableArea area = sc.rig.usableArea();
  if (!area.contains(p)) {
    s.fail(key, "expected a point the droplet can push an object to, " + area.text());
  }
  for (std::size_t k = 0; k < sc.scene.obstacles.size(); ++k) {
    const Obstacle& obstacle = sc.scene.obstacles[k];
    if ((p - obstacle.nearestAxisPoint(p)).norm() < obstacle.radius_m + radius) {
      s.fail(key, fmt::format("expected a place clear of the obstacles, but an object there would overlap "
                              "obstacles[{}]",
                              k));
    }
  }
}

/// `task:` of kind sort, arrange or separate, read once the objects and obstacles are known.
void parseManipulation(YamlSection& s, const std::string& kind, Scenario& sc) {
  tasks::ManipulationTask& m = sc.manipulation;
  m.speed_m_s = s.number("speed_mm_s", 0.1, 20.0, m.speed_m_s / kMm) * kMm;
  if (kind == "sort") {
    m.kind = tasks::ManipulationKind::kSort;
    std::vector<YamlSection> goals = s.sections("goals");
    if (goals.empty() || goals.size() > static_cast<std::size_t>(kMaxObjects)) {
      s.fail("goals", fmt::format("expected 1 to {} goals", kMaxObjects));
    }
    for (std::size_t g = 0; g < goals.size(); ++g) {
      YamlSection& item = goals[g];
      tasks::SortGoal goal;
      YamlSection region = item.section("region");
      goal.region.center = region.vec2("center_mm", -kCoordMm, kCoordMm) * kMm;
      goal.region.radius_m = region.number("radius_mm", 0.5, 30.0) * kMm;
      requireInDish(region, "center_mm", goal.region.center, sc.rig);
      region.finish();
      if (item.has("select")) goal.select = parseSelector(item.section("select"));
      item.finish();
      // Room for the smallest object it takes, clear of the obstacles: a region inside a wall
      // has none.
      double smallest = 0.0;
      for (const SceneObject& o : sc.scene.objects) {
        if (goal.select.matches(o) && (smallest == 0.0 || o.diameter_m < smallest)) smallest = o.diameter_m;
      }
      bool room = smallest == 0.0;
      const UsableArea area = sc.rig.usableArea();
      const double step = 0.25 * kMm;
      for (double y = -goal.region.radius_m; y <= goal.region.radius_m && !room; y += step) {
        for (double x = -goal.region.radius_m; x <= goal.region.radius_m && !room; x += step) {
          const Vec2 q = goal.region.center + Vec2(x, y);
          if ((q - goal.region.center).norm() > goal.region.radius_m || !area.contains(q)) continue;
          room = true;
          for (const Obstacle& obstacle : sc.scene.obstacles) {
            room = room && (q - obstacle.nearestAxisPoint(q)).norm() >= obstacle.radius_m + smallest / 2.0;
          }
        }
      }
      if (!room) {
        s.fail(fmt::format("goals[{}].region", g),
               "expected room for an object inside the dish's usable part, in the camera's view and clear of the "
               "obstacles, but there is none");
      }
      m.goals.push_back(goal);
    }
  } else if (kind == "arrange") {
    m.kind = tasks::ManipulationKind::kArrange;
    std::vector<YamlSection> targets = s.sections("targets");
    if (targets.empty() || targets.size() > static_cast<std::size_t>(kMaxObjects)) {
      s.fail("targets", fmt::format("expected 1 to {} targets", kMaxObjects));
    }
    for (YamlSection& item : targets) {
      tasks::ArrangeTarget target;
      target.object = objectIndex(item, "object", item.text("object"), sc);
      for (const tasks::ArrangeTarget& earlier : m.targets) {
        if (earlier.object == target.object) item.fail("object", "expected each object in one target only");
      }
      target.to = item.vec2("to_mm", -kCoordMm, kCoordMm) * kMm;
      requirePlaceForObject(item, "to_mm", target.to,
                            sc.scene.objects[static_cast<size_t>(target.object)].diameter_m / 2, sc);
      item.finish();
      m.targets.push_back(target);
    }
    m.tolerance_m = s.number("tolerance_mm", 0.05, 10.0, m.tolerance_m / kMm) * kMm;
  } else {
    m.kind = tasks::ManipulationKind::kSeparate;
    const std::vector<std::string> ids = s.texts("objects");
    if (ids.size() < 2 || ids.size() > static_cast<std::size_t>(kMaxObjects)) {
      s.fail("objects", "expected the ids of 2 or more objects to separate");
    }
    for (std::size_t i = 0; i < ids.size(); ++i) {
      const int index = objectIndex(s, fmt::format("objects[{}]", i), ids[i], sc);
      if (std::find(m.separate.begin(), m.separate.end(), index) != m.separate.end()) {
        s.fail(fmt::format("objects[{}]", i), fmt::format("names {} twice", ids[i]));
      }
      m.separate.push_back(index);
    }
    m.min_gap_m = s.number("min_gap_mm", 0.1, 20.0, m.min_gap_m / kMm) * kMm;
  }
  s.finish();
  try {
    const tasks::TaskGoals goals(sc.scene, m);
  } catch (const std::invalid_argument&) {
    s.fail("goals", "expected a task about at least one of the scene's objects, but no object matches a goal's select");
  }
}

Scenario parse(YamlSection root, const std::string& label, std::optional<PlantProfile> profile) {
  Scenario sc;
  sc.file = label;
  sc.name = root.text("name");
  requireSafeName(root, "name", sc.name);
  const std::string rig_name = root.text("rig", "paper");
  sc.rig_source = rig_name;
  try {
    sc.rig = loadRig(rig_name);
  } catch (const ConfigError& e) {
    root.fail("rig", std::string("cannot load the rig: ") + e.what());
  }
  sc.duration_s = root.number("duration_s", 1e-3, 1e5);
  const double cycles = std::round(sc.duration_s / sc.rig.cycle_s);
  if (cycles < 1.0 || cycles > static_cast<double>(bounds::kMaxRunCycles)) {
    root.fail("duration_s", fmt::format("expected 1 to {} control cycles of {:g} ms, got {:g}", bounds::kMaxRunCycles,
                                        sc.rig.cycle_s * 1e3, cycles));
  }
  sc.settle_s = root.number("settle_s", 0.0, 1e5, 0.0);
  if (sc.settle_s >= sc.duration_s) root.fail("settle_s", "expected less than duration_s");
  sc.max_tracking_error_m = root.number("max_tracking_error_mm", 0.01, 1e3, sc.max_tracking_error_m / kMm) * kMm;
  sc.max_tracking_error_s = root.number("max_tracking_error_s", 0.02, 1e5, sc.max_tracking_error_s);

  YamlSection task = root.section("task");
  const std::string kind = task.choice("kind", {"track", "transport", "sort", "arrange", "separate"});
  sc.task = kind == "track" ? TaskKind::kTrack : kind == "transport" ? TaskKind::kTransport : TaskKind::kManipulate;
  if (sc.task != TaskKind::kManipulate) {
    const ParsedPath path = parsePath(task.section("path"), sc.rig, sc.task == TaskKind::kTransport);
    sc.path = path.path;
    if (task.has("deformation")) {
      if (sc.task == TaskKind::kTransport) task.fail("deformation", "only track tasks take a deformation reference");
      sc.deformation = parseDeformation(task.section("deformation"), path, sc.rig);
    }
    task.finish();
  }

  YamlSection initial = root.section("initial");
  sc.initial_droplet = initial.vec2("droplet_mm", -kCoordMm, kCoordMm) * kMm;
  requireInDish(initial, "droplet_mm", sc.initial_droplet, sc.rig);
  // A transport task pushes the ball of initial.ball_mm, or else the first of its objects.
  if (sc.task == TaskKind::kTransport && (initial.has("ball_mm") || !root.has("objects"))) {
    sc.has_ball = true;
    sc.initial_ball = initial.vec2("ball_mm", -kCoordMm, kCoordMm) * kMm;
    requireInDish(initial, "ball_mm", sc.initial_ball, sc.rig);
  } else if (initial.has("ball_mm")) {
    initial.fail("ball_mm", "only transport tasks have a ball (other tasks may have objects:)");
  }
  initial.finish();

  if (root.has("ball")) {
    YamlSection ball = root.section("ball");
    sc.rig.ball.diameter_m = ball.number("diameter_mm", 0.1, 20.0, sc.rig.ball.diameter_m / kMm) * kMm;
    ball.finish();
  }
  // Overlapping bodies would start with a contact force the plant cannot resolve gently.
  const double touching_m = sc.rig.droplet.footprint_radius_m + sc.rig.ball.diameter_m / 2.0;
  if (sc.has_ball && (sc.initial_ball - sc.initial_droplet).norm() < touching_m) {
    YamlSection(YAML::Node(YAML::NodeType::Map), label, "initial")
        .fail("ball_mm", fmt::format("expected the ball to start clear of the droplet (centres at least {:g} mm apart)",
                                     touching_m / kMm));
  }
  const bool ball_from_initial = sc.has_ball;
  if (ball_from_initial) {
    sc.scene = oneBallScene(sc.rig);
    sc.initial_objects.push_back(sc.initial_ball);
  }
  if (root.has("objects")) parseObjects(root, sc);
  if (root.has("obstacles")) parseObstacles(root, sc);
  if (!sc.scene.objects.empty()) {
    sc.has_ball = true;
    sc.initial_ball = sc.initial_objects.front();
  }
  requireApartAtStart(label, sc, ball_from_initial);
  if (sc.task == TaskKind::kManipulate) {
    if (sc.scene.objects.empty())
      task.fail("kind", fmt::format("a {} task needs the scene's objects: (none given)", kind));
    parseManipulation(task, kind, sc);
    // No reference for the droplet: the task layer plans its way. It starts where it is, held.
    sc.path = control::makeStationary(sc.initial_droplet);
  }
  // An absent plant section means every knob at its default.
  parsePlant(root.has("plant") ? root.section("plant") : YamlSection(YAML::Node(YAML::NodeType::Map), label, "plant"),
             sc, profile);
  root.finish();
  return sc;
}

}  // namespace

std::string taskKindName(const Scenario& scenario) {
  switch (scenario.task) {
    case TaskKind::kTrack:
      return "track";
    case TaskKind::kTransport:
      return "transport";
    case TaskKind::kManipulate:
      return tasks::toString(scenario.manipulation.kind);
  }
  return "unknown";
}

void requireBuildablePlant(const Scenario& scenario) {
  const Currents gains = Plant::calibrationGains(scenario.plant);
  for (int c = 0; c < kNumCoils; ++c) {
    if (gains[c] > 0.0) continue;
    throw ConfigError(scenario.file, "plant.calibration_error",
                      fmt::format("{:g} with seed {} gives coil {} a strength of {:.3f} (1 + calibration_error * N(0, "
                                  "1)); expected every coil's above 0: a smaller error or another seed",
                                  scenario.plant.calibration_error, scenario.plant.seed, c + 1, gains[c]));
  }
}

PlantState initialPlantState(const Scenario& scenario) {
  PlantState initial;
  initial.droplet_position = scenario.initial_droplet;
  initial.has_ball = scenario.has_ball;
  initial.ball_position = scenario.initial_ball;
  initial.object_count = static_cast<int>(scenario.initial_objects.size());
  for (std::size_t i = 0; i < scenario.initial_objects.size(); ++i)
    initial.objects[i].position = scenario.initial_objects[i];
  return initial;
}

Scenario loadScenario(const std::string& file, std::optional<PlantProfile> profile) {
  Scenario scenario = parse(YamlSection::fromFile(file), file, profile);
  scenario.sha256 = fileSha256(file);
  return scenario;
}

Scenario parseScenario(const std::string& yaml_text, const std::string& label, std::optional<PlantProfile> profile) {
  Scenario scenario = parse(YamlSection::fromText(yaml_text, label), label, profile);
  scenario.sha256 = sha256Hex(yaml_text);
  return scenario;
}

std::vector<std::string> scenarioFiles(const std::string& dir, const std::vector<std::string>& prefixes,
                                       const std::string& hint) {
  namespace fs = std::filesystem;
  std::error_code unreadable;  // a name too long or a loop of links: no directory either
  if (!fs::is_directory(dir, unreadable)) throw InputError(dir + ": no scenario directory (" + hint + ")");
  std::vector<std::string> files;
  for (const std::string& prefix : prefixes) {
    std::vector<std::string> group;
    for (fs::directory_iterator it(dir, unreadable), end; !unreadable && it != end; it.increment(unreadable)) {
      const fs::directory_entry& entry = *it;
      const std::string name = entry.path().filename().string();
      std::error_code vanished;
      if (entry.is_regular_file(vanished) && name.rfind(prefix, 0) == 0 && entry.path().extension() == ".yaml") {
        group.push_back(entry.path().string());
      }
    }
    if (unreadable) throw InputError(dir + ": cannot be read: " + unreadable.message());
    std::sort(group.begin(), group.end());
    files.insert(files.end(), group.begin(), group.end());
  }
  if (files.empty()) {
    std::string named;
    for (size_t i = 0; i < prefixes.size(); ++i) {
      named += (i == 0 ? "" : i + 1 == prefixes.size() ? " or " : ", ") + prefixes[i];
    }
    throw InputError(dir + ": holds no " + named + "*.yaml scenario");
  }
  return files;
}

}  // namespace ferro::app
