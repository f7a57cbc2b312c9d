#include "ferro/hardware/schedule_drive.hpp"

#include <cmath>
#include <exception>

#include <fmt/format.h>

namespace ferro::hardware {
namespace {

/// Keeps an end that is a whole number of cycles from gaining a cycle to rounding [s].
constexpr double kTimeSlackS = 1e-9;

}  // namespace

DriveResult driveSchedule(const CurrentSchedule& schedule, CoilDriver& driver, LoopClock& clock,
                          DriveObserver& observer, const StopRequest* stop) {
  DriveResult result;
  const auto stopping = [stop] { return stop != nullptr && stop->requested(); };
  const long cycles = static_cast<long>(std::ceil(schedule.endS() / clock.period() - kTimeSlackS));
  try {
    for (long k = 0; k < cycles && result.reason == StopReason::kNone; ++k) {
      while (!clock.waitForCycle(k) && !stopping()) {
      }
      if (stopping()) {
        result.reason = stop->reason();
        result.message = std::string("stopped by ") + stop->who();
        break;
      }
      const double t = static_cast<double>(k) * clock.period();
      if (!driver.send(schedule.at(t))) {
        result.reason = stopFor(driver.status().fault);
        result.message = fmt::format("coil driver: {}: {}", toString(driver.status().fault), driver.status().detail);
        break;
      }
      ++result.cycles;
      observer.onCycle(DriveCycle{k, t, schedule.stepAt(t), driver.status().sent, driver.status().measured});
    }
    if (result.reason == StopReason::kNone) {
      result.reason = StopReason::kCompleted;
      result.message =
          fmt::format("drove {} step{} over {:.3f} s ({} cycles)", schedule.steps().size(),
                      schedule.steps().size() == 1 ? "" : "s", static_cast<double>(cycles) * clock.period(), cycles);
    }
  } catch (const std::exception& e) {
    result.reason = StopReason::kError;
    result.message = e.what();
  } catch (...) {
    result.reason = StopReason::kError;
    result.message = "an unknown exception";
  }
  driver.safeStop();
  result.driver = driver.status();
  return result;
}

}  // namespace ferro::hardware
