#pragma once
// The rig description (paper IV.A): coils and their limits, droplet, deformation law, ball,
// camera and control cycle. Loaded from YAML once, validated once; all members are SI.

#include <array>
#include <string>

#include "ferro/model/types.hpp"

namespace ferro {

struct CoilSettings {
  /// Azimuth of each coil's axis, counter-clockwise from +x [rad].
  std::array<double, kNumCoils> angle_rad{};
  double resistance_ohm = 8.0;
  double supply_v = 20.0;
  /// Hard current limit of every coil; at most supply_v / resistance_ohm.
  double max_current_a = 2.5;
  /// Distance of each coil's equivalent point monopole from the workspace centre [m].
  double source_distance_m = 0.065;
  /// Field magnitude at the workspace centre from one coil at max_current_a [T].
  double centre_field_t = 6.5e-3;
};

struct DropletSettings {
  double volume_m3 = 2e-8;
  double density_kg_m3 = 1200.0;
  /// Initial magnetic susceptibility chi_0.
  double susceptibility = 0.8;
  /// Applied field at which the magnetisation saturates [T].
  double saturation_field_t = 0.045;
  /// Effective viscous drag k_d of eq. (7) [N s/m].
  double drag_n_s_per_m = 1.5e-3;
  /// Radius of the undeformed footprint disc R_0 [m].
  double footprint_radius_m = 2.5e-3;

  double massKg() const { return volume_m3 * density_kg_m3; }
  /// k = V chi / (mu_0 (1 + chi)) of eq. (5) [SI].
  double forceCoefficient() const;
};

struct DeformationSettings {
  /// d sigma / d|B| at zero field [1/T].
  double sigma_per_t = 300.0;
  /// The aspect ratio the droplet tends to at very strong fields.
  double sigma_max = 4.0;
};

struct BallSettings {
  double diameter_m = 2e-3;
  /// Over-damped translational drag of the ball on the dish floor [N s/m].
  double drag_n_s_per_m = 2e-4;
  /// Rolling-friction force the push must overcome [N].
  double friction_n = 5e-9;
  /// Stiffness of the soft droplet-ball contact [N/m].
  double contact_stiffness_n_per_m = 0.02;
  /// Length over which the contact force is smoothed [m].
  double contact_smoothing_m = 5e-5;
};

struct CameraSettings {
  int width_px = 512;
  int height_px = 384;
  double fps = 50.0;
  double mm_per_px = 0.11;
  /// Pixel of the world origin (workspace centre), x right, y down in the image.
  Vec2 centre_px{256.0, 192.0};
};

/// The field map the controllers plan on (rig key `field_map`, optional); the plant always keeps
/// its own analytic truth. See makeControllerFieldMap.
struct FieldMapSettings {
  enum class Kind { kAnalytic, kCalibrated };
  Kind kind = Kind::kAnalytic;
  /// FIELD.yaml of a calibrated map, resolved against the rig file's folder.
  std::string file;
};

struct Rig {
  std::string name = "paper";
  CoilSettings coils;
  DropletSettings droplet;
  DeformationSettings deformation;
  BallSettings ball;
  CameraSettings camera;
  FieldMapSettings field_map;
  double cycle_s = 0.02;
  double dish_diameter_m = 0.07;

  double maxPowerPerCoilW() const { return coils.max_current_a * coils.max_current_a * coils.resistance_ohm; }
};

/// Loads a rig file, or the built-in rig of that name ("paper"). Throws ConfigError.
Rig loadRig(const std::string& file_or_builtin);
/// Parses rig YAML text (`label` names it in messages; a calibrated field map's file is taken
/// relative to `base_dir`). Throws ConfigError.
Rig parseRig(const std::string& yaml_text, const std::string& label, const std::string& base_dir = "");
/// The YAML text of a built-in rig, or an empty string when there is none of that name.
std::string builtinRigText(const std::string& name);

}  // namespace ferro
