#include "ferro/estimation/droplet_filter_model.hpp"

#include <cmath>

namespace ferro::estimation {

DropletFilterModel::DropletFilterModel(const Actuation& actuation, double mass_kg, double drag_n_s_per_m,
                                       double disturbance_time_constant_s)
    : actuation_(actuation),
      mass_kg_(mass_kg),
      drag_n_s_per_m_(drag_n_s_per_m),
      disturbance_time_constant_s_(disturbance_time_constant_s) {}

void DropletFilterModel::step(const DropletFilterState& x, const Currents& currents, double h, ActuationData& data,
                              DropletFilterStep& out) const {
  using I = DropletFilterIndex;
  const Vec2 p = x.segment<2>(I::kPosition);
  const Vec2 v = x.segment<2>(I::kVelocity);
  const Vec2 d = x.segment<2>(I::kDisturbance);
  const double drag_gain = std::exp(x(I::kLogDrag));
  const double force_gain = std::exp(x(I::kLogMobility)) * drag_gain;
  actuation_.evaluate(p, currents, 1, data);
  const double drag = drag_n_s_per_m_ * drag_gain;
  const DragStepCoefficients c = dragStepCoefficients(mass_kg_, drag, h);
  const DragStepCoefficients dc = dragStepSensitivities(mass_kg_, drag, h);
  const double decay = std::exp(-h / disturbance_time_constant_s_);
  const Vec2 model_force = force_gain * data.force;
  const Vec2 force = model_force + d;
  out.next << p + c.pv * v + c.pf * force, c.vv * v + c.vf * force, decay * d, x.tail<2>();
  out.model_force = model_force;
  out.drag_step = c;

  const Mat2 identity = Mat2::Identity();
  const Mat2 df_dp = force_gain * data.df_dp;
  DropletFilterJacobian& a = out.jacobian;
  a.setIdentity();
  a.block<2, 2>(I::kPosition, I::kPosition) = identity + c.pf * df_dp;
  a.block<2, 2>(I::kPosition, I::kVelocity) = c.pv * identity;
  a.block<2, 2>(I::kPosition, I::kDisturbance) = c.pf * identity;
  a.block<2, 2>(I::kVelocity, I::kPosition) = c.vf * df_dp;
  a.block<2, 2>(I::kVelocity, I::kVelocity) = c.vv * identity;
  a.block<2, 2>(I::kVelocity, I::kDisturbance) = c.vf * identity;
  a.block<2, 2>(I::kDisturbance, I::kDisturbance) = decay * identity;
  // ln mu scales the force; ln r the force too (g = mu r) and the drag step's coefficients.
  a.block<2, 1>(I::kPosition, I::kLogMobility) = c.pf * model_force;
  a.block<2, 1>(I::kVelocity, I::kLogMobility) = c.vf * model_force;
  a.block<2, 1>(I::kPosition, I::kLogDrag) = dc.pv * v + dc.pf * force + c.pf * model_force;
  a.block<2, 1>(I::kVelocity, I::kLogDrag) = dc.vv * v + dc.vf * force + c.vf * model_force;
}

}  // namespace ferro::estimation
