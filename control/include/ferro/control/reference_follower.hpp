#pragma once
// What a controller that makes the droplet follow a reference adds when it can be given a new
// one between cycles: the task layer (tasks/) moves the droplet route after route, sweep after
// sweep, with one controller built once. A mixin beside Controller rather than a Controller of
// its own, so that a controller already derived from one (the shooting controllers) takes it on
// without a second Controller inside it.

#include "ferro/control/reference.hpp"

namespace ferro::control {

class ReferenceFollower {
 public:
  virtual ~ReferenceFollower() = default;
  /// Follows `reference` from the next step on, forgetting what was planned for the last one
  /// (warm start, integrators).
  virtual void follow(Reference reference) = 0;
};

}  // namespace ferro::control
