#pragma once
// Per-coil gains from the droplet's long axis (docs/estimation.md, "Coil gains"). A coil whose
// field is γ_i times the rig file's turns the field the controllers plan by a few degrees, and
// the stretched droplet's axis with it. The identifier runs the axis open loop — the model's
// axis relaxing towards ±B with the axis time constant, never corrected by a frame — so that
// its difference from the measured axis is the model's error, and it estimates ln γ from that
// difference with a Kalman filter on the open-loop axis's sensitivities to ln γ (an output-error
// identifier). The axis shows the field's direction only: a gain common to all coils does not
// turn it (the sensitivities sum to zero), so the estimates keep a zero mean and the common gain
// is the mobility's (Estimator's adaptation).

#include <cmath>

#include <Eigen/Core>

#include "ferro/model/types.hpp"

namespace ferro::estimation {

struct CoilGainSettings {
  bool enabled = true;
  /// Prior spread of each ln γ_i (the calibration's error).
  double prior_std = 0.15;
  /// How fast a coil's true gain may wander [1/sqrt(s)] (it warms up).
  double random_walk_per_sqrt_s = 0.002;
  /// Bounds on each gain.
  double min_gain = 0.7;
  double max_gain = 1.3;
  /// A coil's gain is handed to the controllers once the spread of its logarithm, without the
  /// common part nothing shows, is below this; the nominal 1 while it is above.
  double excited_std = 0.03;
  /// The handed gains' logarithms change by at most this per second.
  double max_rate_per_s = 0.05;
  /// Frames of a droplet rounder than this show too little of its axis to be used.
  double min_sigma = 1.3;
  /// An open-loop axis this far from the measured one has lost it (the droplet was pushed,
  /// pinned, lost): it restarts at the measured axis [rad].
  double restart_residual_rad = 20.0 * M_PI / 180.0;
};

/// The model's axis, run open loop, and its sensitivity to each coil's ln γ.
struct OpenLoopAxis {
  bool started = false;
  double angle_rad = 0.0;
  Currents sensitivity = Currents::Zero();
};

/// One step of the open-loop axis: towards the angle of the field B = M I with time constant
/// tau (held below `hold_field_t`); `field_matrix` is the gained map's at the droplet.
void propagateOpenLoopAxis(OpenLoopAxis& axis, const FieldMatrix& field_matrix, const Currents& currents, double h_s,
                           double axis_time_constant_s, double hold_field_t);

class CoilGainIdentifier {
 public:
  /// Throws std::invalid_argument for settings that cannot work.
  explicit CoilGainIdentifier(const CoilGainSettings& settings);

  /// Starts `axis` at the measured angle (a new track, or an axis that has lost the droplet's).
  static void restart(OpenLoopAxis& axis, double measured_angle_rad);
  /// Folds in a measured axis of variance `variance_rad2` against `axis`; corrects the axis to
  /// the new gains. Restarts the axis when it has lost the measured one.
  void correct(OpenLoopAxis& axis, double measured_angle_rad, double variance_rad2);
  /// The random walk, the bounds and the handed gains' move after `elapsed_s`.
  void adapt(double elapsed_s);

  /// The estimates (for the estimator's own model) and what the controllers get.
  Currents gains() const { return log_gains_.array().exp(); }
  Currents handedGains() const { return used_log_gains_.array().exp(); }
  /// Each coil's spread of ln γ without the common part.
  Currents spreads() const;
  const CoilGainSettings& settings() const { return settings_; }

 private:
  using CoilMatrix = Eigen::Matrix<double, kNumCoils, kNumCoils>;

  CoilGainSettings settings_;
  Currents log_gains_ = Currents::Zero();
  CoilMatrix covariance_;
  Currents used_log_gains_ = Currents::Zero();
};

}  // namespace ferro::estimation
