#include "ferro/model/plant.hpp"

namespace ferro {

// Every number here was fitted with scripts/fit_paper_profile.py (the paper's PID on the paper's
// three 0.2 rad/s circles and two ball transports, five seeds, camera in the loop) to the
// paper's own measurements; docs/plant.md, "Fitted to the paper", gives each figure, the value
// the simulated PID reaches and why each effect is there.
PlantSettings paperPlantSettings() {
  PlantSettings s;
  // Contact-line pinning: 2.2 µN at rest is the retention force of a ferrofluid-water contact
  // line 5 mm wide with a few percent of contact-angle hysteresis; sliding, it holds a fifth of
  // 2 µN. The static threshold is bounded by the radial mode's fixed-field force budget (≈ 4.4 µN
  // at the worst point of the circle, docs/rig.md): broadside it is sqrt(2) larger. (2 µN until
  // the ball's friction onset narrowed, 2026-12-25: docs/plant.md, "Fitted to the paper".)
  s.pinning_static_force_n = 2.2e-6;
  s.pinning_sliding_force_n = 4e-7;
  s.pinning_release_speed_m_s = 5e-4;
  s.pinning_heterogeneity = 0.2;
  s.floor_correlation_length_m = 5e-4;
  // The ball on the same floor: rolling resistance 2.5e-3 of its buoyant weight, and slopes of
  // about 1.3e-3 (8e-8 N) from the moulded floor's undulation.
  s.ball_friction_n = 1.5e-7;
  s.floor_slope_force_n = 8e-8;
  // The magnetic normal stress grows as |B|²: twice the field's relative difference across the drop.
  s.taper_gain = 2.0;
  return s;
}

}  // namespace ferro
