#pragma once
// A simulated rig paced at the wall clock (`ferro sim --realtime`), so that a person at the
// console can watch and act: each cycle waits for its wall-clock deadline, then for the
// simulated clock. Time as the loop sees it stays the simulation's, so the run is the same as
// without pacing.

#include "ferro/hardware/loop_clock.hpp"

namespace ferro::hardware {

class PacedClock final : public LoopClock {
 public:
  /// `simulated` must outlive this clock.
  explicit PacedClock(LoopClock& simulated) : simulated_(simulated), wall_(simulated.period()) {}

  double period() const override { return simulated_.period(); }
  double now() override { return simulated_.now(); }
  bool waitForCycle(long k) override { return wall_.waitForCycle(k) && simulated_.waitForCycle(k); }

 private:
  LoopClock& simulated_;
  RealTimeClock wall_;
};

}  // namespace ferro::hardware
