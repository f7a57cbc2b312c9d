#include "ferro/hardware/serial_coil_driver.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include <fmt/format.h>

namespace ferro::hardware {
namespace {

using Clock = std::chrono::steady_clock;

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("SerialCoilDriverSettings: " + what);
}

const SerialCoilDriverSettings& validated(const SerialCoilDriverSettings& s) {
  require(SerialPort::supportsBaud(s.baud), fmt::format("baud {} is not one termios offers", s.baud));
  require(s.reply_timeout_s > 0.0 && s.reply_timeout_s < 1.0, "reply_timeout_s must lie in (0, 1)");
  require(s.write_timeout_s > 0.0 && s.write_timeout_s < 1.0, "write_timeout_s must lie in (0, 1)");
  require(s.max_bad_replies >= 1, "max_bad_replies must be >= 1");
  require(s.max_late_replies >= 1, "max_late_replies must be >= 1");
  require(s.handshake_attempts >= 1, "handshake_attempts must be >= 1");
  require(s.handshake_timeout_factor >= 1.0, "handshake_timeout_factor must be >= 1");
  return s;
}

double secondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

}  // namespace

SerialCoilDriver::SerialCoilDriver(const std::string& port, double max_current_a,
                                   const SerialCoilDriverSettings& settings)
    : settings_(validated(settings)), max_current_a_(max_current_a), port_(port, settings.baud) {
  if (!(max_current_a > 0.0) || !std::isfinite(max_current_a)) {
    throw std::invalid_argument(port + ": the current limit must be a positive number of amperes");
  }
  const protocol::CoilMilliamps zero{};
  const double timeout_s = settings_.reply_timeout_s * settings_.handshake_timeout_factor;
  for (int attempt = 0; attempt < settings_.handshake_attempts; ++attempt) {
    const Outcome outcome = exchange(zero, false, timeout_s);
    if (outcome == Outcome::kGone) throw std::runtime_error(port + ": the serial device went away while opening it");
    if (outcome != Outcome::kAcknowledged) continue;
    if (reply_.faults != 0) {
      safe_ = true;
      throw std::runtime_error(port + ": the DSP reports faults it does not clear when disabled: " +
                               protocol::describeFaults(reply_.faults));
    }
    status_.measured = protocol::toAmps(reply_.measured_ma);
    return;
  }
  // Nothing answers: there is nothing to put into a safe state either.
  safe_ = true;
  throw std::runtime_error(
      fmt::format("{}: the coil driver does not answer (no valid reply to {} commands within {} "
                  "ms each)",
                  port, settings_.handshake_attempts, static_cast<int>(timeout_s * 1e3)));
}

SerialCoilDriver::~SerialCoilDriver() { safeStop(); }

bool SerialCoilDriver::send(const Currents& currents) {
  if (safe_) return false;
  if (!currents.allFinite()) {
    fail(DriverFault::kBadCommand, "asked for currents that are not finite");
    return false;
  }
  const protocol::CoilMilliamps ma = protocol::toMilliamps(clampCurrents(currents, max_current_a_), max_current_a_);
  const std::uint16_t previous = seq_;
  const Outcome outcome = exchange(ma, true, settings_.reply_timeout_s);
  status_.sent = protocol::toAmps(ma);
  // The previous command, counted unanswered, was answered after all before this one went out:
  // the link is slow, not gone.
  const bool previous_came_late = bad_in_a_row_ > 0 && drained_reply_to_ == previous;
  if (previous_came_late) {
    bad_in_a_row_ = 0;
    ++late_in_a_row_;
  }
  // A late reply that reports a fault is as good a report as a timely one.
  if (drained_faults_ != 0) {
    status_.dsp_faults = drained_faults_;
    failOnFaults(drained_faults_);
    return false;
  }
  switch (outcome) {
    case Outcome::kAcknowledged:
      bad_in_a_row_ = 0;
      late_in_a_row_ = 0;
      status_.measured = protocol::toAmps(reply_.measured_ma);
      status_.dsp_faults = reply_.faults;
      if (reply_.faults == 0) return true;
      failOnFaults(reply_.faults);
      return false;
    case Outcome::kGone:
      fail(DriverFault::kLinkDead, "the serial device went away");
      return false;
    case Outcome::kMissing:
    case Outcome::kLate:
    case Outcome::kCorrupt:
      ++status_.missing_replies;
      if (late_in_a_row_ >= settings_.max_late_replies) {
        fail(DriverFault::kLinkDead, "replies to consecutive commands came only after their wait (persistently late)");
        return false;
      }
      if (++bad_in_a_row_ < settings_.max_bad_replies) return true;
      fail(DriverFault::kLinkDead, outcome == Outcome::kCorrupt
                                       ? "no valid reply to consecutive commands (corrupt replies)"
                                   : outcome == Outcome::kLate ? "no valid reply to consecutive commands (late replies)"
                                                               : "no reply to consecutive commands");
      return false;
  }
  return false;
}

void SerialCoilDriver::failOnFaults(std::uint16_t faults) noexcept {
  if ((faults & protocol::kFaultWatchdog) != 0) {
    fail(DriverFault::kWatchdog, "the DSP's watchdog zeroed the coils: commands did not arrive in time");
  } else {
    fail(DriverFault::kDspFault, "the DSP reports a fault and has zeroed the coils");
  }
}

void SerialCoilDriver::fail(DriverFault fault, const char* detail) noexcept {
  status_.fault = fault;
  status_.detail = detail;
  safeStop();
}

void SerialCoilDriver::safeStop() noexcept {
  if (safe_) return;
  safe_ = true;
  status_.sent.setZero();
  // Best effort: on a dead link nothing answers, and the DSP's watchdog zeroes the coils.
  if (exchange(protocol::CoilMilliamps{}, false, settings_.reply_timeout_s) == Outcome::kAcknowledged) {
    status_.measured = protocol::toAmps(reply_.measured_ma);
  }
}

bool SerialCoilDriver::drainStale() {
  drained_reply_to_.reset();
  drained_faults_ = 0;
  for (;;) {
    std::size_t received = 0;
    const SerialPort::Io io = port_.readAvailable(in_.data(), in_.size(), received);
    if (io == SerialPort::Io::kGone) return false;
    if (received == 0) break;
    parser_.feed(in_.data(), received);
  }
  bool saw_late = false;
  // Every command so far has had its wait: whatever answers them now is late.
  takeFrames(std::nullopt, saw_late);
  return true;
}

bool SerialCoilDriver::takeFrames(std::optional<std::uint16_t> awaited, bool& saw_late) {
  protocol::Command ignored;
  bool acknowledged = false;
  protocol::Parser::Kind kind;
  while (!acknowledged && (kind = parser_.next(ignored, reply_)) != protocol::Parser::Kind::kNone) {
    if (kind != protocol::Parser::Kind::kReply) {
      // Our own command coming back: a loop-back or echoing line, not a DSP.
      ++status_.corrupt_replies;
      continue;
    }
    ++status_.replies;
    if (awaited && reply_.ack_seq == *awaited) {
      acknowledged = true;
    } else {
      ++status_.late_replies;
      saw_late = true;
      if (!awaited) {
        drained_reply_to_ = reply_.ack_seq;
        drained_faults_ |= reply_.faults;
      }
    }
  }
  status_.corrupt_replies += static_cast<std::int64_t>(parser_.rejectedFrames() - rejected_seen_);
  rejected_seen_ = parser_.rejectedFrames();
  return acknowledged;
}

SerialCoilDriver::Outcome SerialCoilDriver::exchange(const protocol::CoilMilliamps& ma, bool enable, double timeout_s) {
  if (!drainStale()) return Outcome::kGone;
  const std::uint64_t rejected_before = parser_.rejectedFrames();
  command_.seq = ++seq_;
  command_.current_ma = ma;
  command_.enable = enable;
  const std::size_t size = protocol::encode(command_, out_.data());
  ++status_.commands;
  if (port_.write(out_.data(), size, settings_.write_timeout_s) != SerialPort::Io::kDone) return Outcome::kGone;

  const Clock::time_point start = Clock::now();
  bool saw_late = false;
  for (;;) {
    if (takeFrames(command_.seq, saw_late)) return Outcome::kAcknowledged;
    const double left_s = timeout_s - secondsSince(start);
    if (left_s <= 0.0) break;
    std::size_t received = 0;
    if (port_.read(in_.data(), in_.size(), left_s, received) == SerialPort::Io::kGone) return Outcome::kGone;
    parser_.feed(in_.data(), received);
  }
  if (parser_.rejectedFrames() > rejected_before) return Outcome::kCorrupt;
  return saw_late ? Outcome::kLate : Outcome::kMissing;
}

}  // namespace ferro::hardware
