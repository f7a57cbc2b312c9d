#include "ferro/app/plant_profile.hpp"

#include <stdexcept>

namespace ferro::app {
namespace {

/// Half a pixel of the paper camera, the blob tracker's typical centre noise.
constexpr double kIdealCameraNoiseM = 5e-5;
/// Several times the tracker's error on the ideal renderer's frames, whose error is partly a
/// pose-dependent bias rather than white noise (docs/estimation.md).
constexpr double kIdealTrackerNoiseM = 1e-5;
/// A frame reaches the program two cycles after it was taken: the exposure, the USB camera's
/// driver buffer and the tracker (docs/plant.md, "Fitted to the paper").
constexpr int kPaperLatencyCycles = 2;
/// The tracker's centre error on the paper camera's frames, RMS over random poses (docs/estimation.md,
/// tests/sim/tracker_paper_camera_test.cpp): the estimator's measurement noise, and the
/// observation noise without the camera.
constexpr double kPaperTrackerNoiseM = 4e-5;
/// k_d re-identified from the paper's currents at its speeds (docs/plant.md, "Fitted to the paper").
constexpr double kPaperRigDragNsPerM = 4e-4;

}  // namespace

const std::vector<std::string>& plantProfileNames() {
  static const std::vector<std::string> names{"ideal", "paper"};
  return names;
}

const char* toString(PlantProfile profile) {
  switch (profile) {
    case PlantProfile::kIdeal:
      return "ideal";
    case PlantProfile::kPaper:
      return "paper";
  }
  return "unknown";
}

PlantProfile plantProfileFromName(const std::string& name) {
  if (name == "ideal") return PlantProfile::kIdeal;
  if (name == "paper") return PlantProfile::kPaper;
  std::string list;
  for (const std::string& known : plantProfileNames()) list += (list.empty() ? "" : ", ") + known;
  throw std::invalid_argument("unknown plant profile '" + name.substr(0, 40) + "' (expected " + list + ")");
}

PlantProfileDefaults plantProfileDefaults(PlantProfile profile) {
  PlantProfileDefaults d;
  switch (profile) {
    case PlantProfile::kIdeal:
      d.camera_noise_m = kIdealCameraNoiseM;
      d.tracker_noise_m = kIdealTrackerNoiseM;
      break;
    case PlantProfile::kPaper:
      d.plant = paperPlantSettings();
      d.camera = sim::paperCameraSettings();
      d.latency_cycles = kPaperLatencyCycles;
      d.paper_rig_drag_n_s_per_m = kPaperRigDragNsPerM;
      d.camera_noise_m = kPaperTrackerNoiseM;
      d.tracker_noise_m = kPaperTrackerNoiseM;
      break;
  }
  return d;
}

}  // namespace ferro::app
