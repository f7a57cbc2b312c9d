#pragma once
// Finds dead coils from the driver's measurements (design §7): a coil commanded a clear current
// that measures (almost) none, cycle after cycle, has an open winding, a burnt driver stage or a
// loose connector. The rig loop then tells the estimator and the controller (takeOutCoil), which
// take it out of the field they plan on instead of pushing on a coil that is not there.

#include <array>

#include "ferro/model/types.hpp"

namespace ferro::hardware {

struct CoilHealthSettings {
  /// Only commands at least this large tell anything [A]: near zero, a small measured current is
  /// what a healthy coil gives too.
  double min_command_a = 0.2;
  /// A coil is suspect while it measures less than this fraction of its command.
  double max_measured_fraction = 0.1;
  /// ... and dead once it has been suspect for this long without a healthy cycle between [s].
  /// Long against the coils' L/R (a few ms) and a reversal of a command's sign.
  double dead_after_s = 0.2;
};

class CoilHealth {
 public:
  /// Throws std::invalid_argument for settings that cannot work.
  explicit CoilHealth(const CoilHealthSettings& settings);

  /// Compares the last command with what was measured after it, at time t_s; returns the coils
  /// found dead by this call (1) or not (0). A coil found dead stays dead.
  const std::array<bool, kNumCoils>& update(const Currents& commanded, const Currents& measured, double t_s);

  bool dead(int coil) const { return deadSince(coil) >= 0.0; }
  /// When it was found dead [s]; negative for a coil that is not.
  double deadSince(int coil) const { return dead_at_s_[static_cast<size_t>(coil)]; }

 private:
  CoilHealthSettings settings_;
  std::array<double, kNumCoils> suspect_since_s_;
  std::array<double, kNumCoils> dead_at_s_;
  std::array<bool, kNumCoils> found_now_{};
};

}  // namespace ferro::hardware
