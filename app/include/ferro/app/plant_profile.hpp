#pragma once
// A plant profile: the simulated rig a scenario runs on, as one named set of defaults for its
// `plant` section (docs/plant.md, "Profiles"). `ideal` is the plant, renderer and estimator
// Ferro had before the paper's measurements were fitted; the scenario's own keys apply on top.

#include <string>
#include <vector>

#include "ferro/model/plant.hpp"
#include "ferro/sim/sim_camera.hpp"

namespace ferro::app {

enum class PlantProfile { kIdeal };

/// Every profile's name, in the order `--help` and messages list them.
const std::vector<std::string>& plantProfileNames();
const char* toString(PlantProfile profile);
/// Throws std::invalid_argument naming the profiles for an unknown name.
PlantProfile plantProfileFromName(const std::string& name);

/// What a profile sets before the scenario's keys are read.
struct PlantProfileDefaults {
  PlantSettings plant;
  sim::SimCameraSettings camera;
  /// Cycles between a frame being taken and its currents taking effect.
  int latency_cycles = 1;
  /// Noise on the observed positions without the camera (--no-camera) [m].
  double camera_noise_m = 0.0;
  /// The estimator's measurement noise with the camera in the loop: the tracker's measured
  /// accuracy on this profile's frames (docs/estimation.md) [m].
  double tracker_noise_m = 0.0;
};

PlantProfileDefaults plantProfileDefaults(PlantProfile profile);

}  // namespace ferro::app
