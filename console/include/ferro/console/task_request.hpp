#pragma once
// An operator's task as the console's API takes it (docs/console.md): relative forms that start
// from the tracked state — push ball B to a point, move the droplet to a point, track a drawn
// polyline, hold still — in millimetres or in image pixels, or a task in the scenario file's
// `task` form. Parsing checks every field; building the controller is the TaskFactory's.

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ferro/console/live_snapshot.hpp"
#include "ferro/control/controller.hpp"
#include "ferro/control/reference.hpp"
#include "ferro/estimation/camera_model.hpp"

namespace ferro::console {

/// A request the console cannot carry out; its message is the HTTP answer's.
class TaskError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class TaskKind { kTransport, kMove, kTrack, kHold, kScenario };
const char* toString(TaskKind kind);

/// The most points a drawn polyline may have.
constexpr std::size_t kMaxTaskPoints = 64;

struct TaskRequest {
  TaskKind kind = TaskKind::kHold;
  /// kTransport: which ball (0-based).
  int ball = 0;
  /// kTransport, kMove: the goal [m].
  Vec2 to_m = Vec2::Zero();
  /// kTrack: the drawn points [m]; the droplet goes from where it is to the first.
  std::vector<Vec2> points_m;
  bool closed = false;
  /// The pace along the path [m/s]; 0 for the task's default.
  double speed_m_s = 0.0;
  control::DeformationSpec deformation;
  /// kScenario: the `task` section as given.
  nlohmann::json scenario_task;
};

/// Parses a request body. Points are given as `to_mm`/`points_mm` or, from the page,
/// `to_px`/`points_px` (mapped through `camera`). Throws TaskError naming the field.
TaskRequest parseTaskRequest(const nlohmann::json& body, const estimation::CameraModel& camera);

/// A task's controller and what the console needs to show and finish it.
struct BuiltTask {
  std::unique_ptr<control::Controller> controller;
  /// The droplet's reference for drawing, sampled over [path_from_s, path_to_s]; null for a
  /// transport (its ball's path is drawn from `ball_path`).
  std::shared_ptr<const control::Reference> reference;
  double path_from_s = 0.0;
  double path_to_s = 0.0;
  std::shared_ptr<const control::Path> ball_path;
  /// Done at this time (a track or move: its path's end) or, for a transport, when the ball is
  /// within done_tolerance_m of `goal_m`.
  double done_at_s = 0.0;
  Vec2 goal_m = Vec2::Zero();
  double done_tolerance_m = 0.0;
  std::string description;
};

class TaskFactory {
 public:
  virtual ~TaskFactory() = default;
  /// Builds the request's controller from the state in `now` (off the loop's thread). Throws
  /// TaskError when the task cannot be done from there (no ball, a goal outside the dish).
  virtual BuiltTask build(const TaskRequest& request, const LiveSnapshot& now) = 0;
};

}  // namespace ferro::console
