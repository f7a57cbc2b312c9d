#pragma once
// A scenario file (design §8): which rig, which task and reference, where things start, and
// how the simulated plant and camera behave. Parsed strictly: unknown keys are errors.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ferro/app/plant_profile.hpp"
#include "ferro/model/plant.hpp"
#include "ferro/model/rig.hpp"
#include "ferro/model/scene.hpp"
#include "ferro/control/reference.hpp"
#include "ferro/tasks/task_spec.hpp"

namespace ferro::app {

/// kManipulate: sort, arrange or separate the scene's objects (docs/tasks.md).
enum class TaskKind { kTrack, kTransport, kManipulate };

struct Scenario {
  std::string file;
  /// SHA-256 of the text it was parsed from.
  std::string sha256;
  std::string name;
  /// The scenario's `rig` value: a built-in rig's name or a rig file's path.
  std::string rig_source = "paper";
  /// The rig the controllers, the estimator and the tracker know.
  Rig rig;
  /// The rig the simulated plant and camera are: `rig` with `plant.true_rig`'s keys over it
  /// (docs/scenarios.md), `rig` itself when the file gives none.
  Rig plant_rig;
  double duration_s = 0.0;
  /// Metrics ignore the first settle_s seconds of track tasks.
  double settle_s = 0.0;
  TaskKind task = TaskKind::kTrack;
  /// Track and transport tasks: the path (null for kManipulate).
  std::shared_ptr<const control::Path> path;
  /// kManipulate: what is to be done with the objects.
  tasks::ManipulationTask manipulation;
  control::DeformationSpec deformation;
  Vec2 initial_droplet = Vec2::Zero();
  bool has_ball = false;
  Vec2 initial_ball = Vec2::Zero();
  /// The objects (`objects:`, or the one red ball "ball" of `initial.ball_mm` — then has_ball
  /// and initial_ball are object 0's) and the obstacles (`obstacles:`), and where each object
  /// starts, indexed like scene.objects. A transport task pushes object 0.
  Scene scene;
  std::vector<Vec2> initial_objects;
  /// The scene as the plant has it: each object whose drag or friction the file leaves to the
  /// rig's ball takes it from plant_rig's ball; what the file gives is the truth for both.
  Scene plant_scene;
  /// The simulated rig's profile (`plant.profile`), whose defaults the plant section's keys
  /// override: the plant, the rendered camera and the estimator's measurement noise.
  PlantProfile profile = PlantProfile::kIdeal;
  PlantSettings plant;
  sim::SimCameraSettings camera;
  /// Standard deviation of the measured droplet and ball positions without the camera [m].
  double camera_noise_m = 0.0;
  /// The estimator's position noise with the camera in the loop: the tracker's accuracy on the
  /// profile's frames [m].
  double tracker_noise_m = 0.0;
  /// Cycles between the frame being taken and its currents taking effect.
  int latency_cycles = 1;
  /// The tracking-error interlock (track tasks): the droplet may stay further than this from
  /// its reference for max_tracking_error_s before the run stops [m], [s].
  double max_tracking_error_m = 5e-3;
  double max_tracking_error_s = 1.0;

  control::Reference reference() const { return control::Reference(path, deformation); }
};

/// The task's kind as the scenario file names it: track, transport, sort, arrange or separate.
std::string taskKindName(const Scenario& scenario);

/// Throws ConfigError naming the file and key on any problem. A `profile` given here replaces
/// the file's `plant.profile` (`ferro sim --profile`, `ferro study --profile`); the file's other
/// plant keys still apply on top of it.
Scenario loadScenario(const std::string& file, std::optional<PlantProfile> profile = std::nullopt);
Scenario parseScenario(const std::string& yaml_text, const std::string& label,
                       std::optional<PlantProfile> profile = std::nullopt);

/// The plant's state at t = 0: the droplet and the ball where the scenario puts them, at rest.
PlantState initialPlantState(const Scenario& scenario);

/// Throws ConfigError naming plant.calibration_error when the plant's calibration draws for the
/// scenario's seed give a coil a strength that is not positive (the plant cannot be built). Not
/// checked when the file is read: --seed may change the seed after that.
void requireBuildablePlant(const Scenario& scenario);

/// The scenario files DIR/<prefix>*.yaml, grouped in the order of `prefixes`, sorted by name
/// within a group. Throws InputError when DIR is no directory (the message ends
/// with `hint`) or holds none.
std::vector<std::string> scenarioFiles(const std::string& dir, const std::vector<std::string>& prefixes,
                                       const std::string& hint);

}  // namespace ferro::app
