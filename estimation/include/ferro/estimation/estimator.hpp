#pragma once
// The state estimator (design §6): an extended Kalman filter for the droplet, using the
// commanded currents through the controllers' own model as its input, plus filters for its
// shape and for the ball; and the forward prediction over the camera latency.
//
// Droplet state: position p, velocity v and a slowly wandering force d the model does not
// explain (contact-line pinning, convection, tilt, the model's own errors). Over a step of h
// with currents I held, the exact drag step of eq. (8) with F = F_model(p, I) + d:
//   p+ = p + pv v + pf F,  v+ = vv v + vf F,  d+ = e^(-h/tau) d   (an Ornstein-Uhlenbeck d)
// (DropletFilterModel).
// Estimating d makes the model-based controllers offset-free.
// Online adaptation (docs/estimation.md, "Adaptation"): two more states, ln mu and ln r, scale
// the model as m dv/dt = mu r F − r k_d v. Any error of the droplet's volume, force coefficient
// or drag is such a pair (divide eq. (8) by the mass's error). The mobility mu (force over drag)
// is what any motion shows; the drag r only how fast the droplet takes up a new speed, which
// frames resolve when m/k_d spans a few of them. Each is handed to the controllers once its
// spread says it is excited (else the nominal 1), bounded and rate-limited, and both are held
// while an object touches the droplet (a push looks like drag). Each coil's gain is learnt from
// the droplet's long axis (CoilGainIdentifier) and planned with through the map.
// Shape: sigma relaxes towards the deformation law at the modelled |B|, the long axis towards
// the field's axis (axial, so its angle is filtered modulo pi); both are corrected by the
// tracker's measurements. Ball and every other object of the scene: constant velocity with white
// acceleration, one filter per object index (Observation::objects; object 0 is the ball).
//
// Timing: correct() folds in a frame at the time it was taken; estimate(t) replays the
// commands sent since then to predict the state at t, when the next currents take effect.

#include <array>
#include <limits>

#include <Eigen/Core>

#include "ferro/estimation/coil_gain_identifier.hpp"
#include "ferro/estimation/droplet_filter_model.hpp"
#include "ferro/estimation/observation.hpp"
#include "ferro/model/actuation.hpp"
#include "ferro/model/deformation.hpp"
#include "ferro/model/droplet_dynamics.hpp"
#include "ferro/model/estimate.hpp"
#include "ferro/model/field_map.hpp"
#include "ferro/model/masked_field_map.hpp"
#include "ferro/model/rig.hpp"

namespace ferro::estimation {

struct AdaptationSettings {
  bool enabled = true;
  /// Prior spread of ln mu and ln r; their spreads are also kept below it while unexcited.
  double prior_std = 0.35;
  /// How fast the true mobility and drag may wander [1/sqrt(s)] (a droplet losing volume).
  double mobility_random_walk_per_sqrt_s = 0.03;
  double drag_random_walk_per_sqrt_s = 0.03;
  /// Bounds on both gains.
  double min_gain = 0.4;
  double max_gain = 2.5;
  /// Each gain is handed to the controllers once the spread of its logarithm is below this;
  /// the nominal 1 while it is above.
  double mobility_excited_std = 0.2;
  double drag_excited_std = 0.2;
  /// The handed gains' logarithms change by at most this per second.
  double max_rate_per_s = 0.2;
  /// An object closer to the droplet's outline than this holds the estimates [m].
  double contact_margin_m = 1e-3;
  /// Each coil's gain, learnt from the droplet's long axis (off with `enabled` above too).
  CoilGainSettings coil_gains;
};

struct EstimatorSettings {
  /// Standard deviation of a measured droplet or ball position [m]. The tracker's on SimCamera
  /// frames (docs/estimation.md); the loop without a camera sets the scenario's camera noise.
  double position_noise_m = 1e-5;
  /// Standard deviation of a measured aspect ratio.
  double sigma_noise = 0.02;
  /// Standard deviation of a measured long-axis angle at sigma = 2 [rad]; it grows as
  /// 1 / (sigma - 1) towards a round droplet, whose axis cannot be seen.
  double angle_noise_rad = 0.01;
  /// White error of the modelled force, as a fraction of it, per cycle: calibration (≈ 3 %),
  /// saturation and the finite footprint change the force from cycle to cycle as the droplet
  /// moves; what persists is the disturbance's.
  double force_error_fraction = 0.05;
  /// The disturbance force's standard deviation [N] and correlation time [s]: the plant's
  /// defaults (PlantSettings), which are our guess at the paper's rig.
  double disturbance_force_n = 5e-7;
  double disturbance_time_constant_s = 1.0;
  /// Prior spread of a droplet's or ball's speed when its track starts [m/s]: it starts at rest
  /// or moves at a few mm/s.
  double initial_speed_std_m_s = 3e-3;
  /// Time constants with which sigma and the long axis follow the field (the plant's defaults).
  double shape_time_constant_s = 0.06;
  double axis_time_constant_s = 0.04;
  /// Below this field magnitude the model holds the axis still [T] (the plant's default).
  double axis_hold_field_t = 1e-4;
  /// Random walks for what the deformation law misses [1/sqrt(s)] and [rad/sqrt(s)].
  double sigma_random_walk = 0.3;
  double angle_random_walk_rad = 0.3;
  /// White acceleration of the ball [m/s^1.5]: pushes change its speed by mm/s within 0.1 s.
  double ball_acceleration_noise = 0.05;
  /// Positions of blobs seen with less confidence are trusted correspondingly less (the
  /// measurement variance grows as 1 / confidence²), down to this floor.
  double min_confidence = 0.1;
  /// Frames in a row without the droplet after which the estimate is flagged lost; the next
  /// sighting then restarts the track.
  int lost_after_frames = 5;
  AdaptationSettings adaptation;
};

class Estimator {
 public:
  /// `map` is the controllers' field map and must outlive the estimator. Throws
  /// std::invalid_argument for settings that cannot work.
  Estimator(const Rig& rig, const FieldMap& map, const EstimatorSettings& settings = EstimatorSettings{});

  /// Folds in the frame taken at observation.t_s. Observations must come in time order;
  /// throws std::invalid_argument for one older than the last.
  void correct(const Observation& observation);
  /// Records that `currents` take effect at t_s and are held until the next command.
  /// Commands must come in time order (std::invalid_argument otherwise).
  void command(const Currents& currents, double t_s);
  /// The state at t_s (not before the last observation), predicted through the commands sent
  /// since the last observation. Does not change the filter and does not allocate.
  const Estimate& estimate(double t_s);
  /// Forgets everything: tracks, commands, the disturbance.
  void reset();
  /// The rig loop found coil `coil` (0-based) dead: the force model leaves it out from now on.
  void takeOutCoil(int coil) { map_.disableCoil(coil); }
  /// The coil gains learnt (not yet handed: Estimate::coil_gains) and their spreads.
  const CoilGainIdentifier& coilGains() const { return coil_gains_; }

  /// What the adaptation has learnt, beside what it hands the controllers (Estimate's gains).
  struct Adaptation {
    double log_mobility = 0.0;
    double log_mobility_std = 0.0;
    double log_drag = 0.0;
    double log_drag_std = 0.0;
  };
  Adaptation adaptation() const;

  /// Normalised innovation squared of the last droplet position correction (chi-square with
  /// two degrees of freedom when the filter is consistent); NaN before the first.
  double lastNis() const { return nis_; }
  const EstimatorSettings& settings() const { return settings_; }

 private:
  using Vec4 = Eigen::Matrix<double, 4, 1>;
  using Mat4 = Eigen::Matrix<double, 4, 4>;
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  using Vec8 = DropletFilterState;
  using Mat8 = DropletFilterJacobian;

  struct State {
    double t_s = 0.0;
    /// p, v, d, ln mu, ln r.
    Vec8 droplet = Vec8::Zero();
    Mat8 droplet_covariance = Mat8::Zero();
    /// The logarithms of the gains handed to the controllers.
    double used_log_mobility = 0.0;
    double used_log_drag = 0.0;
    /// The model's axis run open loop, for the coil gains.
    OpenLoopAxis axis_model;
    double sigma = 1.0;
    double sigma_variance = 0.0;
    double angle_rad = 0.0;
    double angle_variance = 0.0;
    /// Each object's position, velocity (object 0: the ball).
    std::array<Vec4, kMaxObjects> objects{};
    std::array<Mat4, kMaxObjects> object_covariances{};
  };
  struct Sent {
    double t_s = 0.0;
    Currents currents = Currents::Zero();
  };
  /// Latency up to this many cycles; older commands are forgotten.
  static constexpr std::size_t kHistory = 64;

  /// Advances `state` to t_s with each command held over its part of the way.
  void propagate(State& state, double t_s);
  void step(State& state, const Currents& currents, double h);
  /// The command in force at t_s, and when the next one starts (+infinity if none).
  const Currents& commandAt(double t_s, double& next_t_s) const;
  void startDroplet(const Observation& observation);
  void correctDroplet(const Observation& observation);
  /// Bounds the gains, caps their spreads, moves the handed ones after `elapsed_s`.
  void adapt(double elapsed_s);
  /// A tracked object within the contact margin of the droplet's outline.
  bool touching() const;
  /// The disturbance for the controllers' model, the one with the handed gains.
  Vec2 disturbanceForHandedGains(const State& state, double t_s);
  void correctObject(int k, const Vec2& measured);
  double positionVariance(const Observation& observation) const;
  double angleVariance(double measured_sigma) const;

  EstimatorSettings settings_;
  /// The map seen without the coils found dead; declared before the actuation that uses it.
  MaskedFieldMap map_;
  Actuation actuation_;
  DropletFilterModel model_;
  double drag_n_s_per_m_;
  CoilGainIdentifier coil_gains_;
  /// The learnt coil gains over the handed ones the map has: the open-loop axis's columns.
  Currents learnt_over_handed_ = Currents::Ones();
  double droplet_radius_m_;
  double ball_radius_m_;
  DeformationLaw deformation_;
  double cycle_s_;
  ActuationData data_;
  DropletFilterStep step_;

  State state_;
  State predicted_;
  bool droplet_started_ = false;
  std::array<bool, kMaxObjects> object_started_{};
  std::array<int, kMaxObjects> object_misses_{};
  /// Objects the observations have reported (0 with a tracker that knows no scene).
  int object_count_ = 0;
  int misses_ = 0;
  std::array<Sent, kHistory> sent_{};
  std::size_t sent_count_ = 0;
  Currents zero_ = Currents::Zero();
  double nis_ = std::numeric_limits<double>::quiet_NaN();
  Estimate estimate_;
};

}  // namespace ferro::estimation
