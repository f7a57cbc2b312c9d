#pragma once
// The estimator's model of the droplet over one step, with its Jacobian: the state
// x = (p, v, d, ln mu, ln r) and the exact drag step of eq. (8) for
// m dv/dt = mu r F(p, I) + d − r k_d v: the drag r and the mobility mu (force over drag) as
// multiples of the rig file's, the disturbance d an Ornstein-Uhlenbeck process. Separate from
// the filter so that its derivatives can be checked against finite differences.

#include <Eigen/Core>

#include "ferro/model/actuation.hpp"
#include "ferro/model/droplet_dynamics.hpp"

namespace ferro::estimation {

using DropletFilterState = Eigen::Matrix<double, 8, 1>;
using DropletFilterJacobian = Eigen::Matrix<double, 8, 8>;

/// Where each part of DropletFilterState lies.
struct DropletFilterIndex {
  static constexpr int kPosition = 0;
  static constexpr int kVelocity = 2;
  static constexpr int kDisturbance = 4;
  static constexpr int kLogMobility = 6;
  static constexpr int kLogDrag = 7;
};

struct DropletFilterStep {
  DropletFilterState next = DropletFilterState::Zero();
  DropletFilterJacobian jacobian = DropletFilterJacobian::Identity();
  /// The modelled force mu r F(p, I) [N], and the drag step it was held over.
  Vec2 model_force = Vec2::Zero();
  DragStepCoefficients drag_step;
};

class DropletFilterModel {
 public:
  /// The actuation (with the rig file's force coefficient) must outlive the model.
  DropletFilterModel(const Actuation& actuation, double mass_kg, double drag_n_s_per_m,
                     double disturbance_time_constant_s);

  /// One step of h with `currents` held; `data` is the actuation's workspace (its field is the
  /// one at p afterwards).
  void step(const DropletFilterState& x, const Currents& currents, double h, ActuationData& data,
            DropletFilterStep& out) const;

 private:
  const Actuation& actuation_;
  double mass_kg_;
  double drag_n_s_per_m_;
  double disturbance_time_constant_s_;
};

}  // namespace ferro::estimation
