#pragma once
// The simulated rig (design §2): the Plant, seen by SimCamera and the Tracker (or, without
// images, through NoisyStateSource), driven through SimCoilDriver, on a virtual clock. The
// plant moves while the loop waits for its next cycle, with the currents the driver holds; the
// camera then shows the state at the cycle's exact time.

#include <cstdint>
#include <optional>

#include "ferro/hardware/camera_tracker.hpp"
#include "ferro/hardware/loop_clock.hpp"
#include "ferro/sim/noisy_state_source.hpp"
#include "ferro/sim/sim_camera.hpp"
#include "ferro/sim/sim_coil_driver.hpp"
#include "ferro/model/plant.hpp"
#include "ferro/model/rig.hpp"

namespace ferro::sim {

struct SimRigSettings {
  /// Close the loop through rendered frames and the tracker; otherwise the noisy state.
  bool camera = true;
  /// Standard deviation of the noise on observed positions without the camera [m].
  double camera_noise_m = 0.0;
  /// How the camera renders; its seed is replaced by one drawn from the plant's.
  SimCameraSettings camera_settings;
  /// The rig the plant and the rendered camera are, when not the one the tracker knows (a
  /// scenario's `plant.true_rig`); the driver's limit is then this rig's.
  std::optional<Rig> true_rig;
};

class SimRig final : public hardware::LoopClock {
 public:
  /// The camera's noise and the noisy observations draw from streams seeded by the plant's
  /// seed, apart from the plant's own.
  /// `scene` holds the objects and obstacles (empty: a state with has_ball holds the rig's ball).
  SimRig(const Rig& rig, const PlantSettings& plant, const PlantState& initial, const SimRigSettings& settings,
         const Scene& scene = Scene{});

  double period() const override { return period_s_; }
  /// The time of the cycle last waited for: virtual time stands still while the loop works.
  double now() override { return static_cast<double>(cycle_) * period_s_; }
  /// Steps the plant cycle by cycle up to cycle k.
  bool waitForCycle(long k) override;

  hardware::ObservationSource& source() {
    return camera_ ? static_cast<hardware::ObservationSource&>(*camera_tracker_) : *noisy_;
  }
  hardware::CoilDriver& driver() { return driver_; }
  /// The plant's true state now.
  const PlantState& state() const { return plant_.state(); }

 private:
  void showScene();

  double period_s_;
  Plant plant_;
  SimCoilDriver driver_;
  long cycle_ = 0;
  PlantState scene_;
  std::optional<SimCamera> camera_;
  std::optional<hardware::CameraTracker> camera_tracker_;
  std::optional<NoisyStateSource> noisy_;
};

}  // namespace ferro::sim
