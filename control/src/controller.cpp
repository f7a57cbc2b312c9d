#include "ferro/control/controller.hpp"

namespace ferro::control {

// These strings are the `status` column of log.csv; keep them stable.
const char* toString(SolveStatus status) {
  switch (status) {
    case SolveStatus::kOk:
      return "ok";
    case SolveStatus::kSaturated:
      return "saturated";
    case SolveStatus::kPartial:
      return "partial";
    case SolveStatus::kTimeout:
      return "timeout";
    case SolveStatus::kFailed:
      return "failed";
    case SolveStatus::kSafeStop:
      return "safe_stop";
    case SolveStatus::kBraking:
      return "braking";
  }
  // Only reachable through a value cast from outside the enumeration.
  return "unknown";
}

const char* toString(TaskPhase phase) {
  switch (phase) {
    case TaskPhase::kNone:
      return "";
    case TaskPhase::kApproach:
      return "approach";
    case TaskPhase::kAdjust:
      return "adjust";
    case TaskPhase::kPush:
      return "push";
    case TaskPhase::kDone:
      return "done";
  }
  return "unknown";
}

}  // namespace ferro::control
