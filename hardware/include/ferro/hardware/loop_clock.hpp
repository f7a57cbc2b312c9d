#pragma once
// How time passes for the rig loop. Cycle k is due at k periods after the start: absolute
// deadlines, so a late cycle never shifts the ones after it. On the real rig this is the
// monotonic clock; on the simulated rig time is virtual and the plant moves while the loop
// waits.

namespace ferro::hardware {

class LoopClock {
 public:
  virtual ~LoopClock() = default;
  /// The cycle period [s].
  virtual double period() const = 0;
  /// Seconds since cycle 0 was due.
  virtual double now() = 0;
  /// Returns once cycle k is due (at once when it already is); the first call starts the
  /// clock. False when a signal cut the wait short: call again to keep waiting.
  virtual bool waitForCycle(long k) = 0;
};

class RealTimeClock final : public LoopClock {
 public:
  /// Throws std::invalid_argument for a period that is not positive.
  explicit RealTimeClock(double period_s);

  double period() const override { return period_s_; }
  double now() override;
  bool waitForCycle(long k) override;

 private:
  double period_s_;
  bool started_ = false;
  /// CLOCK_MONOTONIC at cycle 0 [s].
  double start_s_ = 0.0;
};

}  // namespace ferro::hardware
