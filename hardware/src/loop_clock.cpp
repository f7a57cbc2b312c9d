#include "ferro/hardware/loop_clock.hpp"

#include <cerrno>
#include <cmath>
#include <stdexcept>

#include <time.h>

namespace ferro::hardware {
namespace {

double monotonicS() {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

timespec toTimespec(double s) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(std::floor(s));
  ts.tv_nsec = static_cast<long>((s - std::floor(s)) * 1e9);
  return ts;
}

}  // namespace

RealTimeClock::RealTimeClock(double period_s) : period_s_(period_s) {
  if (!(period_s > 0.0) || !std::isfinite(period_s))
    throw std::invalid_argument("RealTimeClock: period must be positive");
}

double RealTimeClock::now() { return started_ ? monotonicS() - start_s_ : 0.0; }

bool RealTimeClock::waitForCycle(long k) {
  if (!started_) {
    started_ = true;
    start_s_ = monotonicS() - static_cast<double>(k) * period_s_;
    return true;
  }
  const timespec due = toTimespec(start_s_ + static_cast<double>(k) * period_s_);
  // Absolute: a wait resumed after a signal still ends at the deadline, not a period later.
  const int error = ::clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &due, nullptr);
  return error != EINTR;
}

}  // namespace ferro::hardware
