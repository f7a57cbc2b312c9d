#pragma once
// The simulated rig's coil driver (design §7): holds the currents the plant is driven with
// until the next command, and reports the plant's coil currents as measured. Its only faults
// are the caller's: currents that are not finite.

#include "ferro/hardware/coil_driver.hpp"

namespace ferro::sim {

class SimCoilDriver final : public hardware::CoilDriver {
 public:
  explicit SimCoilDriver(double max_current_a);

  bool send(const Currents& currents) override;
  void safeStop() noexcept override;
  bool safe() const override { return safe_; }
  const hardware::DriverStatus& status() const override { return status_; }

  /// What the simulated DSP measured after the last command: the plant's coil currents (zero
  /// in a disabled coil, lagging the command by the coils' L/R).
  void measure(const Currents& coil_currents);

  /// What the coils are driven with now.
  const Currents& held() const { return status_.sent; }

 private:
  double max_current_a_;
  bool safe_ = false;
  hardware::DriverStatus status_;
};

}  // namespace ferro::sim
