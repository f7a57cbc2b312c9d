#include "ferro/hardware/coil_driver.hpp"

namespace ferro::hardware {

// These strings name the fault in messages and in summary.json; keep them stable.
const char* toString(DriverFault fault) {
  switch (fault) {
    case DriverFault::kNone:
      return "none";
    case DriverFault::kLinkDead:
      return "link_dead";
    case DriverFault::kWatchdog:
      return "watchdog";
    case DriverFault::kDspFault:
      return "dsp_fault";
    case DriverFault::kBadCommand:
      return "bad_command";
  }
  // Only reachable through a value cast from outside the enumeration.
  return "unknown";
}

Currents clampCurrents(const Currents& currents, double max_current_a) {
  return currents.cwiseMax(-max_current_a).cwiseMin(max_current_a);
}

}  // namespace ferro::hardware
