#include "ferro/hardware/coil_health.hpp"

#include <cmath>
#include <stdexcept>

namespace ferro::hardware {

CoilHealth::CoilHealth(const CoilHealthSettings& settings) : settings_(settings) {
  if (!(settings.min_command_a > 0.0) || !std::isfinite(settings.min_command_a)) {
    throw std::invalid_argument("coil health: min_command_a must be a positive number of amperes");
  }
  if (!(settings.max_measured_fraction > 0.0 && settings.max_measured_fraction < 1.0)) {
    throw std::invalid_argument("coil health: max_measured_fraction must be in (0, 1)");
  }
  if (!(settings.dead_after_s >= 0.0) || !std::isfinite(settings.dead_after_s)) {
    throw std::invalid_argument("coil health: dead_after_s must be a non-negative number of seconds");
  }
  suspect_since_s_.fill(-1.0);
  dead_at_s_.fill(-1.0);
}

const std::array<bool, kNumCoils>& CoilHealth::update(const Currents& commanded, const Currents& measured, double t_s) {
  for (int c = 0; c < kNumCoils; ++c) {
    const auto i = static_cast<size_t>(c);
    found_now_[i] = false;
    if (dead(c)) continue;
    const double command = std::abs(commanded[c]);
    if (command < settings_.min_command_a) continue;  // tells nothing; a streak goes on
    if (!(std::abs(measured[c]) < settings_.max_measured_fraction * command)) {
      suspect_since_s_[i] = -1.0;
      continue;
    }
    if (suspect_since_s_[i] < 0.0) suspect_since_s_[i] = t_s;
    if (t_s - suspect_since_s_[i] >= settings_.dead_after_s) {
      dead_at_s_[i] = t_s;
      found_now_[i] = true;
    }
  }
  return found_now_;
}

}  // namespace ferro::hardware
