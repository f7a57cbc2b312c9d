#include "ferro/hardware/current_schedule.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace ferro::hardware {
namespace {

[[noreturn]] void reject(std::size_t step, const std::string& problem) {
  throw std::invalid_argument(fmt::format("step {}: {}", step + 1, problem));
}

}  // namespace

CurrentSchedule::CurrentSchedule(std::vector<CurrentStep> steps, double end_s, double max_current_a)
    : steps_(std::move(steps)), end_s_(end_s) {
  if (!(max_current_a > 0.0) || !std::isfinite(max_current_a)) {
    throw std::invalid_argument("the current limit must be a positive number of amperes");
  }
  if (steps_.empty()) throw std::invalid_argument("a schedule needs at least one step");
  double reached_s = 0.0;
  for (std::size_t i = 0; i < steps_.size(); ++i) {
    const CurrentStep& s = steps_[i];
    if (!std::isfinite(s.start_s) || s.start_s < reached_s) {
      reject(i, fmt::format("starts at {:g} s, before the step before it has been reached ({:g} s)", s.start_s,
                            reached_s));
    }
    if (!(s.ramp_s >= 0.0) || !std::isfinite(s.ramp_s)) reject(i, "its ramp must be a finite number of seconds >= 0");
    for (int c = 0; c < kNumCoils; ++c) {
      if (!std::isfinite(s.currents(c))) reject(i, fmt::format("coil {}'s current is not finite", c + 1));
      if (std::abs(s.currents(c)) > max_current_a) {
        reject(i, fmt::format("coil {} at {:g} A is beyond the rig's limit of {:g} A", c + 1, s.currents(c),
                              max_current_a));
      }
    }
    reached_s = s.start_s + s.ramp_s;
  }
  if (!std::isfinite(end_s_) || end_s_ < reached_s) {
    throw std::invalid_argument(
        fmt::format("the schedule ends at {:g} s, before its last step is reached ({:g} s)", end_s_, reached_s));
  }
}

CurrentSchedule CurrentSchedule::hold(const Currents& currents, double hold_s, double ramp_s, double max_current_a) {
  if (!(hold_s > 0.0)) throw std::invalid_argument(fmt::format("the hold time must be positive, got {:g} s", hold_s));
  std::vector<CurrentStep> steps = {CurrentStep{0.0, ramp_s, currents}};
  if (ramp_s > 0.0) steps.push_back(CurrentStep{ramp_s + hold_s, ramp_s, Currents::Zero()});
  return CurrentSchedule(std::move(steps), 2.0 * ramp_s + hold_s, max_current_a);
}

CurrentSchedule CurrentSchedule::pulse(int coil, double current_a, double pulse_s, double max_current_a) {
  if (coil < 0 || coil >= kNumCoils) throw std::invalid_argument(fmt::format("no coil {}", coil + 1));
  if (!(pulse_s > 0.0))
    throw std::invalid_argument(fmt::format("the pulse must last a positive time, got {:g} s", pulse_s));
  Currents currents = Currents::Zero();
  currents(coil) = current_a;
  return CurrentSchedule({CurrentStep{0.0, 0.0, currents}}, pulse_s, max_current_a);
}

int CurrentSchedule::stepAt(double t_s) const {
  if (t_s >= end_s_) return -1;
  int index = -1;
  for (std::size_t i = 0; i < steps_.size() && steps_[i].start_s <= t_s; ++i) index = static_cast<int>(i);
  return index;
}

double CurrentSchedule::stepEndS(int index) const {
  const std::size_t next = static_cast<std::size_t>(index) + 1;
  return next < steps_.size() ? steps_[next].start_s : end_s_;
}

Currents CurrentSchedule::at(double t_s) const {
  const int index = stepAt(t_s);
  if (index < 0) return Currents::Zero();
  const CurrentStep& step = steps_[static_cast<std::size_t>(index)];
  const double into_s = t_s - step.start_s;
  if (step.ramp_s <= 0.0 || into_s >= step.ramp_s) return step.currents;
  const Currents from = index == 0 ? Currents::Zero() : steps_[static_cast<std::size_t>(index) - 1].currents;
  return from + (step.currents - from) * (into_s / step.ramp_s);
}

}  // namespace ferro::hardware
