#pragma once
// What a task layer (sort, arrange, separate, poke: issue 15) drives: a transport controller
// that pushes any object of the scene along a path, one push after another. Both transport
// controllers are one (TransportNmpc, PidTransport); built, they push object 0 along the path
// they were given, the one-ball transport. A new push keeps the controller and its solver (no
// allocation, nothing rebuilt): the task's object and path change, and the approach begins
// again. ShootingController and PushController derive from Controller virtually: the NMPC is
// both, with one Controller in it.

#include <memory>

#include "ferro/model/scene.hpp"
#include "ferro/control/controller.hpp"
#include "ferro/control/reference.hpp"
#include "ferro/mpc/ball_task.hpp"

namespace ferro::mpc {

/// A transport controller a task layer drives push by push: which object of the scene, along which path.
class PushController : public virtual control::Controller {
 public:
  /// Starts a new push of scene object `object` (index into Scene::objects and Estimate::objects) along `path`
  /// (its end is where the object should stop), done once the object is within `done_tolerance_m` of that end
  /// along the path (the transport settings' done_tolerance_m, or finer where a task's goal is): the approach
  /// starts again and the warm start is forgotten. No solver is rebuilt. Throws std::invalid_argument for an
  /// index outside the scene, a path without an end or a tolerance that is not > 0.
  virtual void startPush(std::shared_ptr<const control::Path> path, int object, double done_tolerance_m) = 0;
  virtual const BallTask& task() const = 0;  // progress, done(), offset, gap of the current push
  /// Times the approach was entered in the current push: 1 for the first, more after detachments.
  virtual int approaches() const = 0;
};

/// The scene a push controller is built on: 1 to kMaxObjects objects (object 0 is pushed first),
/// else std::invalid_argument naming `owner`.
const Scene& requirePushableScene(const Scene& scene, const char* owner);
/// The radius of the scene's object `object` [m]; std::invalid_argument naming `owner` for an
/// index outside the scene.
double pushedObjectRadius(const Scene& scene, int object, const char* owner);

}  // namespace ferro::mpc
