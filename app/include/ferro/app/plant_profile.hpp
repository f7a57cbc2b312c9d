#pragma once
// A plant profile: the simulated rig a scenario runs on, as one named set of defaults for its
// `plant` section (docs/plant.md, "Profiles"). `ideal` is the plant, renderer and estimator
// Ferro had before the paper's measurements were fitted; `paper` is fitted so that the paper's
// PID reproduces the paper's own figures. The scenario's own keys apply on top.

#include <optional>
#include <string>
#include <vector>

#include "ferro/model/plant.hpp"
#include "ferro/sim/sim_camera.hpp"

namespace ferro::app {

enum class PlantProfile { kIdeal, kPaper };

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
  /// The built-in paper rig's droplet drag k_d as this profile identifies it [N s/m]: the rig
  /// plant and controllers share then has it (a rig file of one's own keeps its own); unset:
  /// the rig file's.
  std::optional<double> paper_rig_drag_n_s_per_m;
};

PlantProfileDefaults plantProfileDefaults(PlantProfile profile);

}  // namespace ferro::app
