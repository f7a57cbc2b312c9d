#include "ferro/sim/dsp_emulator.hpp"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

namespace ferro::sim {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("DspEmulatorSettings: " + what);
}

bool isProbability(double p) { return p >= 0.0 && p <= 1.0; }

const DspEmulatorSettings& validated(const DspEmulatorSettings& s) {
  require(s.max_current_a > 0.0 && s.max_current_a * 1e3 <= INT16_MAX, "max_current_a must lie in (0, 32.767]");
  require(s.watchdog_s > 0.0 && std::isfinite(s.watchdog_s), "watchdog_s must be positive");
  const FaultInjection& f = s.faults;
  require(f.after_commands >= 0, "faults.after_commands must be >= 0");
  require(isProbability(f.drop_probability) && isProbability(f.corrupt_probability) &&
              isProbability(f.delay_probability),
          "fault probabilities must lie in [0, 1]");
  require(f.delay_s >= 0.0 && f.delay_s <= 10.0, "faults.delay_s must lie in [0, 10]");
  require(f.stop_after_commands >= -1 && f.overcurrent_after_commands >= -1,
          "stop_after_commands and overcurrent_after_commands must be >= 0, or -1 for never");
  return s;
}

std::runtime_error ptyError(const char* step) {
  return std::runtime_error(std::string("cannot create a pseudo-terminal: ") + step + ": " + std::strerror(errno));
}

}  // namespace

DspEmulator::DspEmulator(const DspEmulatorSettings& settings)
    : settings_(validated(settings)),
      limit_ma_(static_cast<std::int16_t>(std::floor(settings.max_current_a * 1e3 + 1e-9))),
      watchdog_(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(settings.watchdog_s))),
      rng_(settings.faults.seed) {
  master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (master_ < 0) throw ptyError("posix_openpt");
  char name[128];
  if (::grantpt(master_) != 0 || ::unlockpt(master_) != 0 || ::ptsname_r(master_, name, sizeof name) != 0) {
    ::close(master_);
    throw ptyError("grantpt/unlockpt/ptsname");
  }
  path_ = name;
  slave_ = ::open(name, O_RDWR | O_NOCTTY | O_CLOEXEC);
  termios tio{};
  if (slave_ < 0 || ::tcgetattr(slave_, &tio) != 0) {
    ::close(master_);
    if (slave_ >= 0) ::close(slave_);
    throw ptyError("open the terminal");
  }
  // Raw from the start: an echoing terminal would hand the emulator its own replies back.
  ::cfmakeraw(&tio);
  ::tcsetattr(slave_, TCSANOW, &tio);
  ::fcntl(master_, F_SETFL, ::fcntl(master_, F_GETFL) | O_NONBLOCK);
  started_ = Clock::now();
  last_command_ = started_;
}

DspEmulator::~DspEmulator() {
  ::close(slave_);
  ::close(master_);
}

bool DspEmulator::chance(double probability) { return probability > 0.0 && unit_(rng_) < probability; }

void DspEmulator::serve(double timeout_s) {
  const Clock::time_point end =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  std::array<std::uint8_t, 256> buffer{};
  for (;;) {
    Clock::time_point now = Clock::now();
    sendDue(now);
    runWatchdog(now);
    if (now >= end) return;
    Clock::time_point wake = end;
    if (pending_count_ > 0) wake = std::min(wake, pending_[0].due);
    if (state_.enabled) wake = std::min(wake, last_command_ + watchdog_);
    const auto wait_us = std::chrono::duration_cast<std::chrono::microseconds>(wake - now).count();
    pollfd p{master_, POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>((std::max<long long>(wait_us, 0) + 999) / 1000));
    // A signal ends the wait early so that whoever serves can look at why.
    if (ready < 0 && errno == EINTR) return;
    if (ready <= 0) continue;
    const ssize_t n = ::read(master_, buffer.data(), buffer.size());
    if (n <= 0) continue;
    parser_.feed(buffer.data(), static_cast<std::size_t>(n));
    hardware::protocol::Command command;
    hardware::protocol::Reply ignored;
    hardware::protocol::Parser::Kind kind;
    now = Clock::now();
    while ((kind = parser_.next(command, ignored)) != hardware::protocol::Parser::Kind::kNone) {
      if (kind == hardware::protocol::Parser::Kind::kCommand) apply(command, now);
    }
    state_.rejected_frames = static_cast<std::int64_t>(parser_.rejectedFrames());
  }
}

void DspEmulator::apply(const hardware::protocol::Command& command, Clock::time_point now) {
  ++state_.commands;
  const FaultInjection& f = settings_.faults;
  if (f.stop_after_commands >= 0 && state_.commands > f.stop_after_commands) return;

  last_command_ = now;
  state_.has_command = true;
  state_.last_command = command;
  if (!command.enable) {
    state_.coils.fill(0);
    state_.enabled = false;
    state_.faults = 0;
  } else if (state_.faults == 0) {
    const bool beyond = std::any_of(command.current_ma.begin(), command.current_ma.end(),
                                    [this](std::int16_t ma) { return std::abs(static_cast<int>(ma)) > limit_ma_; });
    if (beyond) {
      state_.faults |= hardware::protocol::kFaultCommandLimit;
    } else {
      state_.coils = command.current_ma;
      if (f.dead_coil >= 0 && f.dead_coil < kNumCoils) state_.coils[static_cast<size_t>(f.dead_coil)] = 0;
      state_.enabled = true;
    }
  }
  if (f.overcurrent_after_commands >= 0 && state_.commands > f.overcurrent_after_commands && !overcurrent_tripped_) {
    overcurrent_tripped_ = true;
    state_.faults |= hardware::protocol::kFaultOverCurrent;
  }
  if (state_.faults != 0) {
    state_.coils.fill(0);
    state_.enabled = false;
  }
  if (on_command_) on_command_(command, std::chrono::duration<double>(now - started_).count());
  reply(command.seq, now);
}

void DspEmulator::reply(std::uint16_t ack_seq, Clock::time_point now) {
  hardware::protocol::Reply r;
  r.seq = ++reply_seq_;
  r.ack_seq = ack_seq;
  r.measured_ma = state_.coils;
  r.faults = state_.faults;
  Pending out;
  const std::size_t size = hardware::protocol::encode(r, out.bytes.data());
  const FaultInjection& f = settings_.faults;
  if (state_.commands > f.after_commands) {
    if (chance(f.drop_probability)) {
      ++state_.dropped;
      return;
    }
    if (chance(f.corrupt_probability)) {
      std::uniform_int_distribution<std::size_t> where(0, size - 1);
      std::uniform_int_distribution<int> flip(1, 255);
      out.bytes[where(rng_)] ^= static_cast<std::uint8_t>(flip(rng_));
      ++state_.corrupted;
    }
    if (chance(f.delay_probability) && f.delay_s > 0.0) {
      if (pending_count_ == kMaxPending) {
        ++state_.dropped;
        return;
      }
      out.due = now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(f.delay_s));
      pending_[pending_count_++] = out;
      ++state_.delayed;
      return;
    }
  }
  writeReply(out.bytes.data(), size);
}

void DspEmulator::writeReply(const std::uint8_t* bytes, std::size_t size) {
  // A terminal nobody reads fills up; a reply that does not fit is lost, as on a real line.
  if (::write(master_, bytes, size) == static_cast<ssize_t>(size)) {
    ++state_.replies;
  } else {
    ++state_.dropped;
  }
}

void DspEmulator::sendDue(Clock::time_point now) {
  std::size_t sent = 0;
  while (sent < pending_count_ && pending_[sent].due <= now) {
    writeReply(pending_[sent].bytes.data(), pending_[sent].bytes.size());
    ++sent;
  }
  std::move(pending_.begin() + static_cast<std::ptrdiff_t>(sent),
            pending_.begin() + static_cast<std::ptrdiff_t>(pending_count_), pending_.begin());
  pending_count_ -= sent;
}

void DspEmulator::runWatchdog(Clock::time_point now) {
  if (!state_.enabled || now - last_command_ <= watchdog_) return;
  state_.coils.fill(0);
  state_.enabled = false;
  state_.faults |= hardware::protocol::kFaultWatchdog;
  ++state_.watchdog_trips;
}

}  // namespace ferro::sim
