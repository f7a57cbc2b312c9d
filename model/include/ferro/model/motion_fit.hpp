#pragma once
// Identification of the droplet's drag k_d and force coefficient k from its logged motion under
// logged currents (`ferro identify`, docs/calibration.md "Identifying the droplet"), by least
// squares on eq. (8), m dv/dt = k (B·∇)B - k_d v + d.
//
// What the motion can tell: divided by k_d, eq. (8) reads τ dv/dt = μ (B·∇)B - v + d / k_d with
// τ = m / k_d and μ = k / k_d. Scaling m, k and k_d together leaves the motion unchanged, so the
// log fixes the mobility μ (how fast a force moves the droplet) and the time constant τ (how
// quickly it gets there), and only through the mass m = V ρ of the rig file does τ turn into
// k_d and μ into k. τ shows only in transients — the cycle after a change of current, where the
// droplet has not yet reached its new speed; a log of smooth motion fixes μ alone, and the fit
// says so in its uncertainty.
//
// The velocity is not logged: it is eliminated from each three consecutive positions with the
// exact drag step (DropletDynamics, per axis of the deformed droplet, whose drag is anisotropic),
// which leaves one equation per cycle, linear in μ, nonlinear in τ, the drag's anisotropy and
// per-coil gains, with the coils' current lag integrated within the cycle. A slowly wandering
// force d (contact-line pinning, convection) is kept out of k by differencing consecutive
// equations, or by a constant per window, projected out. The rest is Levenberg–Marquardt.

#include <vector>

#include "ferro/model/field_map.hpp"
#include "ferro/model/types.hpp"

namespace ferro {

/// One cycle of a log: when it began, where the droplet was then (if seen) and the currents
/// sent for the cycle.
struct MotionSample {
  double t_s = 0.0;
  bool seen = false;
  Vec2 position = Vec2::Zero();
  /// The droplet's aspect ratio and long axis (1 and any when the log does not say).
  double sigma = 1.0;
  double axis_angle_rad = 0.0;
  Currents currents = Currents::Zero();
};

struct MotionFitSettings {
  /// The coils' current lag L/R, or the coil driver's current-loop rise time [s]: the force
  /// within a cycle follows it. 0: the currents step at the cycle.
  double coil_time_constant_s = 0.0;
  /// Fit each coil's strength relative to the field map (their geometric mean held at 1, k
  /// absorbing the common scale).
  bool per_coil_gains = false;
  /// Length of the windows over which the unexplained force d is held constant [s]; 0 fits none.
  double disturbance_window_s = 0.0;
  /// Fit the differences of consecutive equations: a force that wanders slowly (the plant's
  /// over ≈ 1 s) changes little from one cycle to the next and drops out, with what the motion
  /// says at low frequencies; the transients, which fix the time constant, stay.
  bool difference_equations = true;
  /// The drag along the droplet's long axis is k_d σ^-e, across it k_d σ^e (the plant's
  /// drag_anisotropy_exponent): e is fitted when the log has shapes, else held at this value.
  bool fit_drag_anisotropy = true;
  double drag_anisotropy_exponent = 0.0;
  /// Sub-steps per cycle over which the force is integrated: the current lag and the droplet's
  /// path vary within one (20: 1 ms on the paper rig, a fifth of the coils' lag).
  int substeps = 20;
  /// Cycles whose length differs from the log's median by more than this fraction break the
  /// chain of equations (a skipped deadline, a gap in the log).
  double cycle_tolerance = 0.1;
  /// Bounds of the time constant searched [s].
  double min_time_constant_s = 1e-4;
  double max_time_constant_s = 10.0;
  int max_iterations = 50;
};

struct MotionFit {
  /// τ = m / k_d [s] and μ = k / k_d [m/s per (T²/m)], with the standard errors of their logs
  /// (relative errors) and the correlation of the two logs.
  double time_constant_s = 0.0;
  double mobility = 0.0;
  double time_constant_rel_error = 0.0;
  double mobility_rel_error = 0.0;
  double correlation = 0.0;
  /// k_d = m / τ and k = μ m / τ, with their relative standard errors.
  double drag_n_s_per_m = 0.0;
  double force_coefficient = 0.0;
  double drag_rel_error = 0.0;
  double force_rel_error = 0.0;
  /// The drag's anisotropy exponent e (fitted or as given) and its standard error.
  double drag_anisotropy_exponent = 0.0;
  double drag_anisotropy_error = 0.0;
  bool drag_anisotropy_fitted = false;
  /// Per-coil strengths (1 when not fitted or a coil was never driven) and their relative errors.
  Currents gains = Currents::Ones();
  Currents gain_rel_errors = Currents::Zero();
  Eigen::Matrix<bool, kNumCoils, 1> gain_fitted = Eigen::Matrix<bool, kNumCoils, 1>::Constant(false);
  /// RMS of the equations' residuals and of what they explain — the per-cycle displacement
  /// less what the cycle before carries into it (differenced when the equations are) [m].
  double residual_rms_m = 0.0;
  double explained_rms_m = 0.0;
  /// Equations (one per three consecutive seen cycles), windows of d, iterations taken.
  int equations = 0;
  int windows = 0;
  int iterations = 0;
};

/// Fits the droplet's motion in `samples` (in time order) on `map`, the field map the
/// controllers plan on, for a droplet of mass `mass_kg`. Throws std::invalid_argument when
/// the log holds too few equations or no motion to fit.
MotionFit fitDropletMotion(const std::vector<MotionSample>& samples, const FieldMap& map, double mass_kg,
                           const MotionFitSettings& settings = MotionFitSettings{});

}  // namespace ferro
