#pragma once
// Delay compensation: an estimate describes the droplet when its frame was taken; the currents
// being computed take effect later. This predicts the state at that moment with the model,
// replaying the commands already sent in between.

#include <array>

#include "ferro/model/actuation.hpp"
#include "ferro/model/droplet_dynamics.hpp"
#include "ferro/model/estimate.hpp"
#include "ferro/model/rig.hpp"

namespace ferro::mpc {

class LatencyPredictor {
 public:
  /// The map must outlive the predictor.
  LatencyPredictor(const Rig& rig, const FieldMap& map);

  /// Remembers that `currents` were sent to act from t_s for one cycle.
  void recordCommand(double t_s, const Currents& currents);
  /// The droplet state at `t_s` predicted from the estimate (with its gains on the force and
  /// the drag) and the commands sent since it.
  DropletState predict(const Estimate& estimate, double t_s);
  void reset();

 private:
  struct Sent {
    double t_s = 0.0;
    Currents currents = Currents::Zero();
  };
  /// Enough for 15 cycles of latency; older commands are overwritten.
  static constexpr std::size_t kHistory = 16;

  /// The command in force at time t (zero before the first).
  const Currents& commandAt(double t_s) const;

  Actuation actuation_;
  double mass_kg_;
  double drag_n_s_per_m_;
  double cycle_s_;
  std::array<Sent, kHistory> sent_{};
  std::size_t count_ = 0;
  ActuationData data_;
  Currents zero_ = Currents::Zero();
};

}  // namespace ferro::mpc
