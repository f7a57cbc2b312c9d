#pragma once
// A transport controller a task layer drives push by push: which object of the scene, along
// which path.

#include <memory>

#include "ferro/control/controller.hpp"
#include "ferro/control/reference.hpp"
#include "ferro/mpc/ball_task.hpp"

namespace ferro::mpc {

class PushController : public control::Controller {
 public:
  /// Starts a new push of scene object `object` (index into Scene::objects and
  /// Estimate::objects) along `path` (its end is where the object should stop): the approach
  /// starts again and the warm start is forgotten. No solver is rebuilt. Throws
  /// std::invalid_argument for an index outside the scene or a path without an end.
  virtual void startPush(std::shared_ptr<const control::Path> path, int object) = 0;
  /// Progress, done(), offset and gap of the current push.
  virtual const BallTask& task() const = 0;
  virtual int approaches() const = 0;
};

}  // namespace ferro::mpc
