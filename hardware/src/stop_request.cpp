#include "ferro/hardware/stop_request.hpp"

#include "ferro/hardware/rig_loop.hpp"

namespace ferro::hardware {

StopReason OperatorStop::reason() const { return StopReason::kOperator; }

const StopRequest* EitherStop::asked() const {
  if (first_ != nullptr && first_->requested()) return first_;
  if (second_ != nullptr && second_->requested()) return second_;
  return nullptr;
}

StopReason EitherStop::reason() const {
  const StopRequest* r = asked();
  return r != nullptr ? r->reason() : StopReason::kNone;
}

const char* EitherStop::who() const {
  const StopRequest* r = asked();
  return r != nullptr ? r->who() : "nobody";
}

}  // namespace ferro::hardware
