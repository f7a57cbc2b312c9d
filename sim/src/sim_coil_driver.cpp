#include "ferro/sim/sim_coil_driver.hpp"

#include <cmath>
#include <stdexcept>

namespace ferro::sim {

SimCoilDriver::SimCoilDriver(double max_current_a) : max_current_a_(max_current_a) {
  if (!(max_current_a > 0.0) || !std::isfinite(max_current_a)) {
    throw std::invalid_argument("SimCoilDriver: the current limit must be a positive number of amperes");
  }
}

bool SimCoilDriver::send(const Currents& currents) {
  if (safe_) return false;
  if (!currents.allFinite()) {
    status_.fault = hardware::DriverFault::kBadCommand;
    status_.detail = "asked for currents that are not finite";
    safeStop();
    return false;
  }
  status_.sent = hardware::clampCurrents(currents, max_current_a_);
  // The simulated link never fails: every command is acknowledged; what it measured comes from
  // the plant (measure()).
  ++status_.commands;
  ++status_.replies;
  return true;
}

void SimCoilDriver::measure(const Currents& coil_currents) {
  if (!safe_) status_.measured = coil_currents;
}

void SimCoilDriver::safeStop() noexcept {
  safe_ = true;
  status_.sent.setZero();
  status_.measured.setZero();
}

}  // namespace ferro::sim
