#include "ferro/mpc/latency_predictor.hpp"

#include <algorithm>

namespace ferro::mpc {

LatencyPredictor::LatencyPredictor(const Rig& rig, const FieldMap& map)
    : actuation_(map, rig.droplet.forceCoefficient()),
      mass_kg_(rig.droplet.massKg()),
      drag_n_s_per_m_(rig.droplet.drag_n_s_per_m),
      cycle_s_(rig.cycle_s) {}

void LatencyPredictor::recordCommand(double t_s, const Currents& currents) {
  sent_[count_ % kHistory] = Sent{t_s, currents};
  ++count_;
}

void LatencyPredictor::reset() { count_ = 0; }

const Currents& LatencyPredictor::commandAt(double t_s) const {
  // Newest first: the latest command sent at or before t.
  const std::size_t available = std::min(count_, kHistory);
  for (std::size_t back = 1; back <= available; ++back) {
    const Sent& s = sent_[(count_ - back) % kHistory];
    if (s.t_s <= t_s + 1e-9) return t_s < s.t_s + cycle_s_ + 1e-9 ? s.currents : zero_;
  }
  return zero_;
}

DropletState LatencyPredictor::predict(const Estimate& estimate, double t_s) {
  DropletState state{estimate.droplet_position, estimate.droplet_velocity};
  const DropletDynamics dynamics(mass_kg_, drag_n_s_per_m_ * estimate.drag_gain);
  const double force_gain = estimate.mobility_gain * estimate.drag_gain;
  double t = estimate.t_s;
  // Step to each command boundary so that every piece has one command held over it.
  while (t < t_s - 1e-9) {
    const double h = std::min(cycle_s_, t_s - t);
    actuation_.evaluate(state.position, commandAt(t), 0, data_);
    state = dynamics.step(state, force_gain * data_.force + estimate.disturbance_force, h);
    t += h;
  }
  return state;
}

}  // namespace ferro::mpc
