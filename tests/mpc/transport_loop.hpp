#pragma once
// A closed loop for the transport tests: the plant, and a controller that sees the plant's
// true state as its estimate (the estimator and camera have their own tests).

#include <functional>
#include <memory>

#include "ferro/model/plant.hpp"
#include "ferro/mpc/controller.hpp"
#include "ferro/mpc/transport_geometry.hpp"

namespace ferro::mpc::testing {

struct LoopResult {
  /// The controller said it was done, at this time.
  bool done = false;
  double done_s = 0.0;
  /// Largest distance of the ball from the path after it first moved 0.2 mm.
  double max_cross_track_m = 0.0;
  double max_current_a = 0.0;
  Vec2 ball = Vec2::Zero();
};

/// Runs up to `duration_s`; `done` is asked after every cycle, `hook` (may be empty) may change
/// the plant before it.
inline LoopResult runTransport(Plant& plant, Controller& controller, const Path& path, double duration_s,
                               const std::function<bool()>& done,
                               const std::function<void(Plant&)>& hook = {}) {
  LoopResult result;
  const Vec2 start = plant.state().ball_position;
  bool pushed = false;
  PathProgress progress(path);
  const double cycle = plant.rig().cycle_s;
  while (plant.state().t_s < duration_s) {
    if (hook) hook(plant);
    const PlantState& s = plant.state();
    const Command& c = controller.step(exactEstimate(s), s.t_s);
    result.max_current_a = std::max(result.max_current_a, c.currents.cwiseAbs().maxCoeff());
    plant.step(c.currents, cycle);
    const Vec2& ball = plant.state().ball_position;
    progress.update(ball);
    pushed = pushed || (ball - start).norm() > 0.2e-3;
    if (pushed) result.max_cross_track_m = std::max(result.max_cross_track_m, progress.crossTrack());
    if (done()) {
      result.done = true;
      result.done_s = plant.state().t_s;
      break;
    }
  }
  result.ball = plant.state().ball_position;
  return result;
}

}  // namespace ferro::mpc::testing
