#pragma once
// The paper's controller (III.A), faithfully: a PID with integral wind-up limit on the position
// error gives the desired force; the desired field follows from (sigma, theta); the currents are
// I = G^+ [F; B] (11); then the 2.5 A limit. The paper does not say how it meets the limit;
// SaturationPolicy lists the choices (default: shorten the force demand, keep the field).

#include "ferro/model/actuation.hpp"
#include "ferro/model/deformation.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/control/controller.hpp"
#include "ferro/control/reference.hpp"
#include "ferro/control/reference_follower.hpp"

namespace ferro::mpc {

/// How a demand beyond the current limit is met.
/// kScale: all currents times limit / max|I_i|: F and B keep their directions, but F shrinks by
///   s² and B by s (s < 1). A demand far beyond the limit therefore delivers *less* force the
///   more it asks (s ∝ 1/|F_d|, F ∝ 1/|F_d|), so a growing error can make the loop collapse.
/// kClip: each coil clipped on its own: F and B change direction.
/// kReduceForce: F_d is shortened along its direction to the largest force the coils deliver
///   with the field kept at B_d exactly ((11) is linear in [F; B]); only when B_d alone exceeds
///   the limit are the field currents scaled as in kScale.
enum class SaturationPolicy { kScale, kClip, kReduceForce };

/// The zero defaults make a controller that does nothing; take the gains from paperPidSettings().
struct PidSettings {
  double kp_n_per_m = 0.0;
  double ki_n_per_m_s = 0.0;
  double kd_n_s_per_m = 0.0;
  /// Wind-up limit: |Ki ∫e| never exceeds this force [N]; the accumulated integral is clamped.
  double integral_limit_n = 0.0;
  /// Field magnitude used in mode `none`, along the desired force [T]: the force (5) needs a
  /// field, and G's force rows vanish without one.
  double free_field_t = 0.0;
  SaturationPolicy saturation = SaturationPolicy::kReduceForce;
};

/// How paperPidSettings() derives the gains from the rig physics: the one place the PID is tuned
/// (config/controllers.yaml, section `pid`, overrides it). With F = Kp e + Ki ∫e + Kd de/dt on
/// (8), the error obeys
///   e / p_ref = (m s³ + k_d s²) / (m s³ + (k_d + Kd) s² + Kp s + Ki).
/// Because m / k_d (≈ 24 ms) is far below the loop's time scales, the loop is over-damped and its
/// dominant pole sits at Kp / (k_d + Kd): that ratio is the bandwidth set here. docs/pid.md has
/// the measurements behind each default.
struct PidTuning {
  /// Kd / k_d. The droplet's own drag already makes the loop over-damped, so the derivative
  /// term is not needed for stability, and a backward difference of camera positions is noisy
  /// (0.05 mm differenced at 20 ms is ≈ 3.5 mm/s, comparable to the speeds being tracked).
  double derivative_drag_ratio = 0.25;
  /// Kp / (k_d + Kd) [rad/s]: well above the paper's 0.2-0.4 rad/s circles, well below the
  /// 50 Hz cycle, so one or two cycles of latency cost little phase.
  double bandwidth_rad_s = 4.0;
  /// Ki / Kp [rad/s]: the integral's corner, a factor four under the bandwidth. On a circle it
  /// supplies the drag force k_d r omega that a P-D loop would leave as lag.
  double integral_corner_rad_s = 1.0;
  /// Wind-up limit [N]: a few times the drag force of the paper's circles (k_d · 2.6 mm/s).
  double integral_limit_n = 1e-5;
  /// Field magnitude in mode `none` [T]. The pseudo-inverse currents for a given force fall as
  /// the field grows (the force is B times a gradient), so the field cannot be small; the price
  /// is a mild deformation whose long axis follows the force.
  double free_field_t = 3e-3;
  /// See SaturationPolicy and docs/pid.md: scaling and clipping lose the demanding circles.
  SaturationPolicy saturation = SaturationPolicy::kReduceForce;
};

/// The PID gains for `rig`: Kd = ratio · k_d, Kp = bandwidth · (k_d + Kd), Ki = corner · Kp.
PidSettings paperPidSettings(const Rig& rig, const PidTuning& tuning = PidTuning{});

/// Largest lambda in [0, 1] with |lambda a_i + c_i| <= limit for every coil, where a = G^+ [F; 0]
/// and c = G^+ [0; B]; 0 when the field part alone exceeds the limit.
double feasibleForceFraction(const Currents& force_part, const Currents& field_part, double limit_a);

/// Enforces |I_i| <= limit by the policy; returns true when the currents had to be limited.
/// kScale multiplies all currents by limit / max|I_i| (the peak coil lands exactly on the limit);
/// kClip clips each coil on its own. kReduceForce needs the force/field split the controller
/// has, not just the currents: here it scales like kScale. The currents must be finite.
bool applyCurrentLimit(Currents& currents, double limit_a, SaturationPolicy policy);

/// One step: e = p_ref(t) - p_est; ∫e by the rectangle rule over the measured step, clamped so
/// that |Ki ∫e| <= integral_limit_n; de/dt by backward difference (0 on the first step and
/// whenever t does not advance); F_d = Kp e + Ki ∫e + Kd de/dt. Desired field: with a
/// deformation reference |B_d| = fieldForSigma(sigma) along the reference axis, in mode `none`
/// |B_d| = free_field_t along F_d (along the previous field's axis, then the droplet's measured
/// axis, when F_d is zero). As F is quadratic in I, (B_d, I) and (-B_d, -I) give the same force,
/// so the sign of B_d is the one nearer the previous desired field (nearer F_d on the first step
/// or after a safe stop): the currents do not flip from cycle to cycle. The field map's jet at the
/// estimate gives G (10) and I = G^+ [F_d; B_d] (11) by SVD (the minimum-norm solution), then
/// the rig's current limit by `settings.saturation`. A lost estimate, a position outside the field map, or anything
/// non-finite gives zero currents and kSafeStop, and leaves the integrator and derivative
/// memory as they were. No heap allocation after construction.
class PidBaseline final : public control::Controller, public control::ReferenceFollower {
 public:
  /// Throws std::invalid_argument for negative or non-finite settings, a deformation sigma the
  /// rig cannot produce or that needs no field (sigma must lie in (1, sigma_max)), or mode `none`
  /// with free_field_t <= 0. `controller_map` must outlive the controller.
  PidBaseline(const Rig& rig, const FieldMap& controller_map, control::Reference reference,
              const PidSettings& settings);

  const control::Command& step(const Estimate& estimate, double t_s) override;
  /// The same step towards a reference sample given by the caller instead of the stored
  /// reference's at t_s (a supervisor such as the transport state machine moves the reference).
  /// A deformation it asks for must have a sigma in (1, sigma_max).
  const control::Command& step(const Estimate& estimate, double t_s, const control::ReferenceSample& reference);
  void reset() override;
  std::string name() const override { return "pid"; }
  const control::Reference* reference() const override { return &reference_; }
  /// A new reference, with the integrator and the derivative's memory cleared. Throws
  /// std::invalid_argument for a deformation the constructor would refuse.
  void follow(control::Reference reference) override;

  /// The desired force and field of the last step [N], [T] (before the current limit); zero
  /// after a safe stop or reset.
  const Vec2& desiredForce() const { return desired_force_; }
  const Vec2& desiredField() const { return desired_field_; }

 private:
  /// Computes the command; false when the controller must stop safely instead.
  bool control(const Estimate& estimate, double t_s, const control::ReferenceSample& reference);
  Vec2 desiredFieldFor(const control::ReferenceSample& reference, const Vec2& force, const Estimate& estimate) const;
  void safeStop();
  /// Throws std::invalid_argument for a deformation this rig cannot hold or that needs no field.
  void requireFollowable(const control::Reference& reference) const;

  Rig rig_;
  Actuation actuation_;
  DeformationLaw deformation_;
  control::Reference reference_;
  PidSettings settings_;
  Vec2 integral_ = Vec2::Zero();
  Vec2 previous_error_ = Vec2::Zero();
  double previous_t_ = 0.0;
  bool first_ = true;
  Vec2 desired_force_ = Vec2::Zero();
  Vec2 desired_field_ = Vec2::Zero();
  FieldJet jet_;
  control::Command command_;
};

}  // namespace ferro::mpc
