#include "ferro/model/droplet_dynamics.hpp"

#include <cmath>

namespace ferro {

DragStepCoefficients dragStepCoefficients(double mass_kg, double drag_n_s_per_m, double dt_s) {
  const double tau = mass_kg / drag_n_s_per_m;
  // expm1 keeps the coefficients accurate when dt << tau.
  const double decay = -std::expm1(-dt_s / tau);  // 1 - exp(-dt/tau)
  DragStepCoefficients c;
  c.vv = 1.0 - decay;
  c.vf = decay / drag_n_s_per_m;
  c.pv = tau * decay;
  c.pf = (dt_s - tau * decay) / drag_n_s_per_m;
  return c;
}

DragStepCoefficients dragStepSensitivities(double mass_kg, double drag_n_s_per_m, double dt_s) {
  // With E = exp(-dt c/m): dE/dln c = -(dt c/m) E; the rest follows from the step's formulas.
  const DragStepCoefficients c = dragStepCoefficients(mass_kg, drag_n_s_per_m, dt_s);
  const double decay_term = dt_s * c.vv;  // dt E
  DragStepCoefficients d;
  d.vv = -drag_n_s_per_m / mass_kg * decay_term;
  d.vf = decay_term / mass_kg - c.vf;
  d.pv = decay_term - c.pv;
  d.pf = (c.pv - decay_term) / drag_n_s_per_m - c.pf;
  return d;
}

DropletDynamics::DropletDynamics(double mass_kg, double drag_n_s_per_m) : mass_(mass_kg), drag_(drag_n_s_per_m) {}

DragStepCoefficients DropletDynamics::coefficients(double dt_s) const {
  return dragStepCoefficients(mass_, drag_, dt_s);
}

DropletState DropletDynamics::step(const DropletState& state, const Vec2& force, double dt_s) const {
  const DragStepCoefficients c = coefficients(dt_s);
  DropletState next;
  next.position = state.position + c.pv * state.velocity + c.pf * force;
  next.velocity = c.vv * state.velocity + c.vf * force;
  return next;
}

}  // namespace ferro
