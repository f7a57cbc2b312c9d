#pragma once
// The high-fidelity simulator that stands in for the rig (design §4). It is deliberately richer
// than the controllers' model; every effect has a knob, documented in docs/plant.md, whose
// default is what we believe the paper's rig does. A seed makes a run repeatable.

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <vector>

#include "ferro/model/actuation.hpp"
#include "ferro/model/contact.hpp"
#include "ferro/model/deformation.hpp"
#include "ferro/model/estimate.hpp"
#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/model/scene.hpp"

namespace ferro {

struct PlantSettings {
  std::uint64_t seed = 1;
  /// Langevin magnetisation M = Ms L(3|B|/B_sat) instead of the linear chi of eq. (1).
  bool saturating_magnetisation = true;
  /// Force averaged over the deformed footprint (quadrature points) instead of the centre.
  bool finite_size_force = true;
  /// Time constants with which sigma and the long axis follow the field [s]; 0 = instant.
  double shape_time_constant_s = 0.06;
  double axis_time_constant_s = 0.04;
  /// Below this field magnitude the long axis is held where it is [T]: the shape it would align
  /// is too round for its axis to be seen or torqued.
  double axis_hold_field_t = 1e-4;
  /// Drag along the long axis k_d sigma^-e, across it k_d sigma^+e; 0 = isotropic.
  double drag_anisotropy_exponent = 0.3;
  /// Contact-line pinning of the droplet on the dish floor, a smoothed static friction with a
  /// stick threshold: the droplet moves only with the part of the net force beyond the pinning
  /// force. For a round droplet that is pinning_static_force_n at rest and falls towards
  /// pinning_sliding_force_n, e-folding with the speed over pinning_release_speed_m_s [N], [N],
  /// [m/s]; it scales with the footprint's width across the force (Furmidge). 0 = no pinning.
  double pinning_static_force_n = 0.0;
  double pinning_sliding_force_n = 0.0;
  double pinning_release_speed_m_s = 5e-4;
  /// Width of the smooth onset at the threshold, as a fraction of the pinning force.
  double pinning_onset_width = 0.1;
  /// Defects on the floor: the pinning force varies over the floor with this relative standard
  /// deviation (a seeded smooth random field); 0 = a uniform floor.
  double pinning_heterogeneity = 0.0;
  /// The ball's true rolling friction [N]; unset: the rig's ball.friction_n.
  std::optional<double> ball_friction_n;
  /// The floor is not flat: its slopes push the ball downhill with this standard deviation per
  /// axis [N] (its buoyant weight times the slope; a seeded smooth random height); 0 = flat.
  double floor_slope_force_n = 0.0;
  /// Correlation length of the floor's defects and undulation [m].
  double floor_correlation_length_m = 5e-4;
  /// Teardrop: in a field gradient the side towards the pull stretches more and narrows. The
  /// footprint's width falls towards the pull by taper_gain (1 - 1/sigma) R0 |grad |B|| / |B|
  /// per R0 (docs/plant.md); 0 = an ellipse. Relaxes with shape_time_constant_s.
  double taper_gain = 0.0;
  /// First-order lag of each coil's current, L/R [s]; 0 = instant.
  double coil_time_constant_s = 0.005;
  /// Current resolution of the driver [A]; 0 = continuous.
  double current_quantum_a = 0.001;
  /// Standard deviation of each coil's true-vs-nominal strength ratio.
  double calibration_error = 0.03;
  /// Rolling friction of the ball (the rig's ball friction_n) on or off.
  bool ball_friction = true;
  /// Width of the smooth onset of that friction, as a fraction of friction_n: narrow, so that
  /// a ball pushed below its friction does not creep (docs/plant.md).
  double ball_friction_width = 0.01;
  /// The dish rim (the rig's dish_diameter_m) as a soft wall holding droplet and ball inside.
  bool dish_wall = true;
  /// Stiffness of the rim [N/m]; the smoothing length is the ball contact's.
  double dish_wall_stiffness_n_per_m = 0.2;
  /// Contacts of objects with each other and with obstacles (issue 15): stiffness [N/m] and
  /// smoothing length [m]. Shorter than the droplet's: hard objects that start touching should
  /// stay within a few hundredths of a millimetre of each other, not drift a quarter apart.
  /// Obstacles are as stiff as the rim.
  double object_contact_stiffness_n_per_m = 0.02;
  double object_contact_smoothing_m = 1e-5;
  /// A slowly wandering force on the droplet: contact-line pinning on the floor, convection in
  /// the water, a slight tilt. Ornstein-Uhlenbeck per axis with this standard deviation [N]
  /// (≈ 20 % of the drag force of the paper's 2.6 mm/s circle) and correlation time [s].
  double disturbance_force_n = 5e-7;
  double disturbance_time_constant_s = 1.0;
  /// Integration sub-step [s].
  double substep_s = 5e-4;
  /// Coils (0-based) that deliver no current whatever they are commanded.
  std::vector<int> disabled_coils;
  /// Wiring mistakes, for the bring-up check (`ferro check-rig`) to find; both off by default.
  /// Pairs of coils (0-based) whose cables are swapped: the driver channel of each drives the
  /// other coil. Its current sense still measures its own channel, as a DSP's shunt does.
  std::vector<std::array<int, 2>> swapped_coils;
  /// Coils (0-based) wired the other way round: each carries minus the current its channel
  /// drives (its field points the other way; its channel still measures what it drives).
  std::vector<int> inverted_coils;
  /// The droplet's true drag k_d and force coefficient k of eq. (5) as multiples of what the
  /// rig file says: a droplet unlike its description, for `ferro identify` to find.
  double drag_scale = 1.0;
  double force_scale = 1.0;
  /// The droplet's volume changing during a run, as a fraction of its volume at t = 0 per second
  /// (negative: shrinking): V(t) = V(0) · max(kMinVolumeFraction, 1 + rate · t). The force
  /// coefficient k and the mass follow V; the footprint and the drag are kept (docs/plant.md).
  double volume_change_per_s = 0.0;
};

/// The smallest fraction of its first volume a drifting droplet shrinks to.
constexpr double kMinVolumeFraction = 0.25;

/// Every mismatch knob off: the plant reduces to the controllers' model (for tests that compare
/// the two).
PlantSettings reducedPlantSettings();

/// The plant fitted so that the paper's PID reproduces the paper's own measurements (the `paper`
/// profile; every number and its source in docs/plant.md, "Fitted to the paper").
PlantSettings paperPlantSettings();

/// The largest taper the teardrop takes (per R0): the map keeps the footprint's width positive
/// out to the longest reach the deformation law allows (2 R0 at sigma_max = 4) with room.
inline constexpr double kMaxTeardropTaper = 0.3;

/// The teardrop footprint as a map of its ellipse: a point q of the ellipse, relative to its
/// centre, goes to q with its part across the taper t scaled by (1 - t·q / R0). The map keeps
/// the area; `centre_shift` moves the ellipse so that the teardrop's area centroid is the
/// droplet's position.
struct TeardropOutline {
  Footprint ellipse;
  Vec2 taper = Vec2::Zero();
  double radius_m = 0.0;
  /// Whether p lies inside the teardrop.
  bool contains(const Vec2& p) const;
};
TeardropOutline teardropOutline(const Footprint& footprint, const Vec2& taper, double radius_m);

struct PlantState {
  double t_s = 0.0;
  Vec2 droplet_position = Vec2::Zero();
  Vec2 droplet_velocity = Vec2::Zero();
  double droplet_sigma = 1.0;
  Vec2 droplet_axis = Vec2::UnitX();
  /// The teardrop: the footprint narrows along this direction by its length per R0 (zero: an
  /// ellipse). The footprint's area centroid stays at droplet_position (teardropOutline).
  Vec2 droplet_taper = Vec2::Zero();
  /// Currents actually flowing in the coils.
  Currents coil_currents = Currents::Zero();
  bool has_ball = false;
  Vec2 ball_position = Vec2::Zero();
  Vec2 ball_velocity = Vec2::Zero();
  /// Contact force on the ball at the end of the last step.
  Vec2 contact_force = Vec2::Zero();
  /// The wandering disturbance force on the droplet now.
  Vec2 disturbance_force = Vec2::Zero();
  /// Every object of the plant's scene (Plant::scene()), indexed like it. has_ball and the
  /// ball_ fields above mirror object 0, the object the one-ball tasks push.
  int object_count = 0;
  ObjectStates objects{};
};

/// What a perfect estimator would report: the true state itself. For tests and benchmarks of a
/// controller alone, without the camera and the estimator.
Estimate exactEstimate(const PlantState& state);

class Plant {
 public:
  /// Throws std::invalid_argument for settings or a state it cannot simulate: among them a
  /// substep past longestBallSubstep with a ball, and a calibrationGains draw that is not positive.
  /// With a scene, the objects start at initial.objects[i].position (object_count must be the
  /// scene's); without one, a state with has_ball holds the rig's ball (oneBallScene).
  Plant(const Rig& rig, const PlantSettings& settings, const PlantState& initial, const Scene& scene = Scene{});

  /// The per-coil strength factors g_i = 1 + calibration_error * N(0, 1) this plant draws from
  /// settings.seed; every one must be positive.
  static Currents calibrationGains(const PlantSettings& settings);
  /// The longest substep that keeps the explicitly stepped ball stable with `settings`'s contact
  /// stiffnesses: h k / c < 2 [s]; infinity without a stiffness.
  static double longestBallSubstep(const Rig& rig, const PlantSettings& settings);

  /// Advances by dt with `command` held at the driver input (clamped to the rig limit).
  void step(const Currents& command, double dt_s);
  /// The droplet's volume now as a fraction of its volume at t = 0 (volume_change_per_s).
  double volumeFraction() const;

  const PlantState& state() const { return state_; }
  const Rig& rig() const { return rig_; }
  const PlantSettings& settings() const { return settings_; }
  /// The objects and obstacles this plant simulates.
  const Scene& scene() const { return scene_; }
  /// The true field map (nominal map with this plant's calibration error and wiring), by driver
  /// channel.
  const MonopoleFieldMap& trueFieldMap() const { return true_map_; }
  /// The net magnetic force on the droplet at the current state and coil currents.
  Vec2 magneticForce() const;
  /// The contact line's pinning force on a round droplet at p sliding at `speed` [N]: the
  /// threshold below which it stays put (a footprint scales it by its width across the pull).
  double pinningForceAt(const Vec2& p, double speed_m_s) const;
  /// The force with which the floor's slope at p pushes the ball downhill [N].
  Vec2 floorSlopeForce(const Vec2& p) const;

 private:
  /// `target` is what the driver outputs (clamped, masked, quantised); the coils lag behind it.
  void substep(const Currents& target, double h);
  /// The command as the driver delivers it: clamped, zero on disabled coils, quantised.
  Currents driverOutput(const Currents& command) const;
  /// Sigma and the long axis relax towards what the field at the centre asks for.
  void relaxShape(const Vec2& field, double h);
  Footprint footprint() const;
  Vec2 magneticForceAt(const Footprint& footprint, const Currents& currents) const;
  /// Force on a volume fraction at one point: V (M·∇)B with the chosen magnetisation law.
  Vec2 pointForce(const Vec2& p, const Currents& currents, double volume_fraction) const;
  /// Rim force on a body at `center` that reaches `extent_m` from it towards the rim.
  Vec2 wallForce(const Vec2& center, double extent_m) const;
  /// Object k's over-damped velocity under `force`, less its rolling friction.
  Vec2 objectVelocity(const Vec2& force, std::size_t k) const;
  /// Forces of the droplet, the other objects, the obstacles and the rim on every object into
  /// object_forces_, and their reaction on the droplet.
  Vec2 objectForces(const Footprint& shape);
  /// Advances the Ornstein-Uhlenbeck disturbance exactly over h.
  void wanderDisturbance(double h);
  /// has_ball and the ball_ fields from object 0.
  void mirrorBall();
  /// What of `force` moves the droplet of this footprint past the contact line's pinning.
  Vec2 depinnedForce(const Vec2& force, const Footprint& shape) const;
  /// The teardrop's taper that the field and its gradient at the centre ask for.
  Vec2 wantedTaper(const Vec2& field, const Mat2& jacobian) const;

  Rig rig_;
  PlantSettings settings_;
  MonopoleFieldMap true_map_;
  DeformationLaw deformation_;
  ContactSettings contact_;
  ContactSettings wall_;
  ContactSettings object_contact_;
  ContactSettings obstacle_contact_;
  Currents enabled_ = Currents::Ones();
  Scene scene_;
  PlantState state_;
  std::array<Vec2, kMaxObjects> object_forces_{};
  mutable FieldJet jet_;
  double drag_;
  /// The floor's defects and its height, each a sum of random plane waves (unit variance,
  /// Gaussian correlation).
  struct FloorWave {
    Vec2 wavevector = Vec2::Zero();
    double phase = 0.0;
  };
  static constexpr std::size_t kFloorWaves = 48;
  using FloorField = std::array<FloorWave, kFloorWaves>;
  FloorField floor_defects_{};
  FloorField floor_height_{};
  /// Each object's weight as a share of the rig's ball's (what the floor's slopes push), and its
  /// true rolling friction: the scene's, or with `ball_friction_n` that floor's for its weight.
  std::array<double, kMaxObjects> object_weight_share_{};
  std::array<double, kMaxObjects> object_friction_n_{};
  std::mt19937_64 disturbance_rng_;
  std::normal_distribution<double> unit_normal_{0.0, 1.0};
};

}  // namespace ferro
