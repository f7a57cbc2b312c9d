#include "ferro/sim/sim_rig.hpp"

namespace ferro::sim {
namespace {

/// Separates the camera's random streams from the plant's own draws of the same seed.
constexpr std::uint64_t kCameraStreamSalt = 0x9E3779B97F4A7C15ULL;

}  // namespace

SimRig::SimRig(const Rig& rig, const PlantSettings& plant, const PlantState& initial, const SimRigSettings& settings,
               const Scene& scene)
    : period_s_(rig.cycle_s),
      plant_(settings.true_rig.value_or(rig), plant, initial, scene),
      driver_(settings.true_rig.value_or(rig).coils.max_current_a) {
  if (settings.camera) {
    SimCameraSettings camera_settings = settings.camera_settings;
    camera_settings.seed = plant.seed ^ kCameraStreamSalt;
    // Camera and tracker see the plant's scene: the one given, or the rig's ball in a state with one.
    camera_.emplace(settings.true_rig.value_or(rig), camera_settings, plant_.scene());
    camera_tracker_.emplace(*camera_, rig, estimation::TrackerSettings{}, plant_.scene());
    for (int i = 0; i < plant_.state().object_count; ++i) {
      camera_tracker_->tracker().expectObjectAt(i, plant_.state().objects[static_cast<std::size_t>(i)].position);
    }
    showScene();
  } else {
    noisy_.emplace(plant_.state(), settings.camera_noise_m, plant.seed ^ kCameraStreamSalt);
  }
}

bool SimRig::waitForCycle(long k) {
  for (; cycle_ < k; ++cycle_) plant_.step(driver_.held(), period_s_);
  driver_.measure(plant_.state().coil_currents);
  if (camera_) showScene();
  return true;
}

void SimRig::showScene() {
  scene_ = plant_.state();
  // Frames are taken exactly at the cycle's start, on the loop's clock.
  scene_.t_s = now();
  camera_->setScene(scene_);
}

}  // namespace ferro::sim
