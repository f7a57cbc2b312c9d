#pragma once
// Eq. (8): m dv/dt = F - k_d v. m/k_d (≈ 10 ms) is shorter than the 20 ms cycle, so explicit
// Euler at the cycle is unstable; the step below is the exact solution for a force held
// constant over the step, stable and exact for any dt.

#include "ferro/model/types.hpp"

namespace ferro {

struct DropletState {
  Vec2 position = Vec2::Zero();
  Vec2 velocity = Vec2::Zero();
};

/// The step is linear: p+ = p + pv v + pf F, v+ = vv v + vf F (per axis).
struct DragStepCoefficients {
  double pv = 0.0;
  double pf = 0.0;
  double vv = 0.0;
  double vf = 0.0;
};

/// Coefficients of the exact step for mass m, drag c and duration dt.
DragStepCoefficients dragStepCoefficients(double mass_kg, double drag_n_s_per_m, double dt_s);
/// Their derivatives with respect to ln c, for a filter that estimates the drag as a gain.
DragStepCoefficients dragStepSensitivities(double mass_kg, double drag_n_s_per_m, double dt_s);

class DropletDynamics {
 public:
  DropletDynamics(double mass_kg, double drag_n_s_per_m);

  DropletState step(const DropletState& state, const Vec2& force, double dt_s) const;
  DragStepCoefficients coefficients(double dt_s) const;

  double massKg() const { return mass_; }
  double dragNsPerM() const { return drag_; }
  /// Speed reached under a constant force.
  double terminalSpeed(double force_n) const { return force_n / drag_; }

 private:
  double mass_;
  double drag_;
};

}  // namespace ferro
