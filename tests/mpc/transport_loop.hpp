#pragma once
// A closed loop for the transport tests: the plant, and a controller that sees the plant's
// true state as its estimate (the estimator and camera have their own tests); the rig and
// plant they share, and the knock that detaches the ball.

#include <algorithm>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/plant.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/control/controller.hpp"
#include "ferro/mpc/transport_geometry.hpp"

namespace ferro::mpc::testing {

/// The paper rig, its field map and the default plant.
struct TransportSetup {
  Rig rig = loadRig("paper");
  MonopoleFieldMap map = MonopoleFieldMap::fromRig(rig);
  PlantSettings plant;

  Plant makePlant(const Vec2& droplet, const Vec2& ball) const {
    PlantState initial;
    initial.droplet_position = droplet;
    initial.has_ball = true;
    initial.ball_position = ball;
    return Plant(rig, plant, initial);
  }

  /// A scene of balls of the rig's size (ids o0, o1, ...), and a plant with them at `at` and the
  /// droplet at `droplet`.
  Scene ballScene(int count) const {
    Scene scene;
    for (int i = 0; i < count; ++i) {
      SceneObject ball = sizedObject(rig, ObjectShape::kBall, rig.ball.diameter_m);
      ball.id = "o" + std::to_string(i);
      scene.objects.push_back(ball);
    }
    return scene;
  }
  Plant makeScenePlant(const Vec2& droplet, const Scene& scene, const std::vector<Vec2>& at) const {
    PlantState initial;
    initial.droplet_position = droplet;
    initial.object_count = static_cast<int>(scene.objects.size());
    for (size_t i = 0; i < at.size(); ++i) initial.objects[i].position = at[i];
    return Plant(rig, plant, initial, scene);
  }

  /// A hook for runTransport: once the ball has been pushed 1 mm along +x, it is knocked 8 mm
  /// on and 0.5 mm aside, out of the droplet's reach: closing the gap to the detach gap within
  /// the detach time would take ≈ 30 mm/s, and the rig gives ≈ 13 (a 3 mm knock the NMPC
  /// catches up with, stretching towards the ball). `knocked` says that it happened.
  std::function<void(Plant&)> knockBallOnce(bool& knocked) const {
    return [this, &knocked](Plant& p) {
      if (knocked || p.state().ball_position.x() < 1e-3) return;
      PlantState moved = p.state();
      // Object 0 is the ball; ball_position only mirrors it.
      moved.objects[0].position += Vec2(8e-3, 0.5e-3);
      moved.ball_position = moved.objects[0].position;
      p = Plant(rig, plant, moved);
      knocked = true;
    };
  }
};

/// How far each object got from where it was when the watch began [m].
struct Displacements {
  std::vector<Vec2> start;
  std::vector<double> max_m;

  explicit Displacements(const PlantState& s) {
    for (int i = 0; i < s.object_count; ++i) start.push_back(s.objects[static_cast<size_t>(i)].position);
    max_m.assign(start.size(), 0.0);
  }
  void update(const PlantState& s) {
    for (size_t i = 0; i < start.size(); ++i) max_m[i] = std::max(max_m[i], (s.objects[i].position - start[i]).norm());
  }
};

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
inline LoopResult runTransport(Plant& plant, control::Controller& controller, const control::Path& path,
                               double duration_s, const std::function<bool()>& done,
                               const std::function<void(Plant&)>& hook = {}) {
  LoopResult result;
  const Vec2 start = plant.state().ball_position;
  bool pushed = false;
  PathProgress progress(path);
  const double cycle = plant.rig().cycle_s;
  while (plant.state().t_s < duration_s) {
    if (hook) hook(plant);
    const PlantState& s = plant.state();
    const control::Command& c = controller.step(exactEstimate(s), s.t_s);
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
