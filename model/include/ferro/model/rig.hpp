#pragma once
// The rig description (paper IV.A): coils and their limits, droplet, deformation law, ball,
// camera and control cycle. Loaded from YAML once, validated once; all members are SI.

#include <array>
#include <cmath>
#include <string>

#include "ferro/model/lens.hpp"
#include "ferro/model/camera_view.hpp"
#include "ferro/model/types.hpp"

namespace ferro {

class YamlSection;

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

/// The camera and the pose of the dish plane in its image (docs/rig.md, "The camera"): an ideal
/// pixel is centre_px + R(rotation) F world / mm_per_px, with F = diag(1, -1) (image rows grow
/// downwards, world y upwards); the lens then distorts it into the pixel the sensor records.
struct CameraSettings {
  int width_px = 512;
  int height_px = 384;
  double fps = 50.0;
  double mm_per_px = 0.11;
  /// Ideal pixel of the world origin (workspace centre), x right, y down in the image.
  Vec2 centre_px{256.0, 192.0};
  /// Angle from the image's x axis to the world's, counter-clockwise as the image is viewed [rad].
  double rotation_rad = 0.0;
  /// An ideal lens unless the rig names one.
  LensSettings lens;
};

/// What the tracker looks for in the image (rig section `tracker`, every key optional;
/// docs/rig.md and docs/estimation.md say what each does and why its default is what it is).
/// Lengths that follow the scene are in mm and scale with the camera's mm_per_px; the blur is
/// the optics', in pixels.
struct TrackerThresholds {
  /// Colour channels in OpenCV's BGR order.
  enum class Channel { kBlue = 0, kGreen = 1, kRed = 2 };
  /// The droplet is found in this channel, the one in which the ball looks like the floor.
  Channel droplet_channel = Channel::kRed;
  /// A pixel is the droplet's when that channel is darker than the background by more than this fraction.
  double droplet_contrast_threshold = 0.45;
  /// The ball's colour: red, green or blue. Its pixels are where that channel exceeds a
  /// reference channel (red: green, green: red, blue: green) by more than ball_threshold of
  /// full scale.
  Channel ball_colour = Channel::kRed;
  double ball_threshold = 0.2;
  /// Blobs with this fraction of the expected area (the footprint disc, the ball's disc) are accepted.
  double min_area_fraction = 0.3;
  double max_area_fraction = 2.5;
  /// Background samples further than this fraction from the fitted lighting are refitted without.
  double background_outlier_fraction = 0.08;
  /// Standard deviation of the camera's blur [px].
  double blur_sigma_px = 0.6;
  /// How far the droplet and the ball may move between two frames and still be found in the
  /// region around their last position (beyond it, the whole frame is searched) [m].
  double droplet_search_margin_m = 2e-3;
  double ball_search_margin_m = 1.6e-3;
};

/// The field map the controllers plan on (rig key `field_map`, optional); the plant always keeps
/// its own analytic truth. See makeControllerFieldMap.
struct FieldMapSettings {
  enum class Kind { kAnalytic, kCalibrated };
  Kind kind = Kind::kAnalytic;
  /// FIELD.yaml of a calibrated map, resolved against the rig file's folder.
  std::string file;
};

/// Where the droplet, or an object it pushes, may be sent to (Rig::usableArea): inside the usable
/// dish and the part of the camera's view where it sees the droplet whole.
struct UsableArea {
  double dish_radius_m = 0.0;
  ViewRectangle view;
  bool contains(const Vec2& p) const { return p.norm() <= dish_radius_m && view.insideDistance(p) >= 0.0; }
  /// In words, for the messages that refuse a place outside it: "within 30 mm of the dish centre
  /// and ±23.16 mm by ±16.12 mm of the centre of the camera's view (…)".
  std::string text() const;
};

struct Rig {
  std::string name = "paper";
  CoilSettings coils;
  DropletSettings droplet;
  DeformationSettings deformation;
  BallSettings ball;
  CameraSettings camera;
  TrackerThresholds tracker;
  FieldMapSettings field_map;
  double cycle_s = 0.02;
  double dish_diameter_m = 0.07;

  double maxPowerPerCoilW() const { return coils.max_current_a * coils.max_current_a * coils.resistance_ohm; }
  /// The droplet's longest reach from its centre [m]: the long semi-axis a = R0 sqrt(σ) of the
  /// area-keeping ellipse at the largest aspect ratio the deformation law allows.
  double longestDropletSemiAxisM() const { return droplet.footprint_radius_m * std::sqrt(deformation.sigma_max); }
  /// The dish's usable radius: its radius less the droplet's longest reach (30 mm on the paper
  /// rig). Beyond it the droplet touches the rim, which then holds it: no reference there can be
  /// followed, no object pushed.
  double usableDishRadiusM() const { return dish_diameter_m / 2.0 - longestDropletSemiAxisM(); }
  /// Where the droplet's centre may go for the camera to see all of it: the camera's view
  /// inset by the droplet's longest reach (±16 mm across the paper rig's 42 mm). Beyond it
  /// the tracker sees part of the droplet, then loses it.
  ViewRectangle usableView() const { return cameraView(camera).inset(longestDropletSemiAxisM()); }
  /// Where the droplet (or an object it pushes) may be sent: the usable dish and the usable view.
  UsableArea usableArea() const { return UsableArea{usableDishRadiusM(), usableView()}; }
};

/// Loads a rig file, or the built-in rig of that name ("paper"). Throws ConfigError.
Rig loadRig(const std::string& file_or_builtin);
/// Parses rig YAML text (`label` names it in messages; a calibrated field map's file is taken
/// relative to `base_dir`). Throws ConfigError.
Rig parseRig(const std::string& yaml_text, const std::string& label, const std::string& base_dir = "");
/// `base` with the keys of a rig file's sections in `keys` put over it, every key optional: a
/// scenario's `plant.true_rig`, the rig the simulated plant is while the controllers keep
/// `base`. Validated as a rig file is, on the values that result. What the software is rather
/// than the rig (name, control, tracker, field_map) and what the scene and the tracker share
/// (ball.diameter_mm, camera width, height and fps) are refused. Throws ConfigError.
Rig overrideRig(const Rig& base, YamlSection keys);
/// The YAML text of a built-in rig, or an empty string when there is none of that name.
std::string builtinRigText(const std::string& name);

}  // namespace ferro
