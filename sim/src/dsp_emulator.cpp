#include "ferro/sim/dsp_emulator.hpp"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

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

constexpr double kMilliampsPerAmp = 1e3;
constexpr double kMicrosPerSecond = 1e6;
/// Keeps a limit given in amperes (2.5) from rounding down a milliampere short (2499).
constexpr double kLimitRoundingSlack = 1e-9;
/// The firmware's watchdog counts in a 32-bit microsecond clock: timeouts far below its wrap.
constexpr double kMaxWatchdogS = 60.0;
static_assert(FERRO_DSP_REPLY_FRAME_SIZE == hardware::protocol::kReplyFrameSize &&
                  FERRO_DSP_COMMAND_FRAME_SIZE == hardware::protocol::kCommandFrameSize,
              "the firmware and the host speak the same frames");

const DspEmulatorSettings& validated(const DspEmulatorSettings& s) {
  require(s.max_current_a > 0.0 && s.max_current_a * kMilliampsPerAmp <= INT16_MAX,
          "max_current_a must lie in (0, 32.767]");
  require(s.watchdog_s > 0.0 && s.watchdog_s <= kMaxWatchdogS, "watchdog_s must lie in (0, 60]");
  // The injected over-current reads one milliampere beyond the trip level.
  require(s.trip_factor >= 1.0 && s.max_current_a * s.trip_factor * kMilliampsPerAmp < INT16_MAX,
          "trip_factor must be >= 1 and keep the trip level below 32.767 A");
  const FaultInjection& f = s.faults;
  require(f.after_commands >= 0, "faults.after_commands must be >= 0");
  require(
      isProbability(f.drop_probability) && isProbability(f.corrupt_probability) && isProbability(f.delay_probability),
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
    : settings_(validated(settings)), rng_(settings.faults.seed) {
  const double limit_ma = std::floor(settings_.max_current_a * kMilliampsPerAmp + kLimitRoundingSlack);
  trip_ma_ = static_cast<std::int16_t>(std::floor(limit_ma * settings_.trip_factor + kLimitRoundingSlack));
  ferro_dsp_config config{};
  config.limit_ma = static_cast<std::int16_t>(limit_ma);
  config.trip_ma = trip_ma_;
  config.watchdog_us = static_cast<std::uint32_t>(std::llround(settings_.watchdog_s * kMicrosPerSecond));
  ferro_dsp_hal hal{};
  hal.context = this;
  hal.set_current = &DspEmulator::setCurrent;
  hal.read_current = &DspEmulator::readCurrent;
  hal.send = &DspEmulator::sendReply;
  if (ferro_dsp_init(&device_, &config, &hal) != FERRO_DSP_INIT_OK) {
    throw std::invalid_argument(
        fmt::format("DspEmulatorSettings: the firmware refuses limit {} mA, trip {} mA, watchdog {} us",
                    config.limit_ma, config.trip_ma, config.watchdog_us));
  }
  ferro_dsp_parser_init(&ignored_parser_);
  hung_ = settings_.faults.stop_after_commands == 0;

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
  now_ = started_;
}

DspEmulator::~DspEmulator() {
  ::close(slave_);
  ::close(master_);
}

void DspEmulator::setCurrent(void* self, unsigned int coil, std::int16_t milliamps) {
  auto& emulator = *static_cast<DspEmulator*>(self);
  const bool open_winding = static_cast<int>(coil) == emulator.settings_.faults.dead_coil;
  emulator.coils_[coil] = open_winding ? 0 : milliamps;
}

std::int16_t DspEmulator::readCurrent(void* self, unsigned int coil) {
  auto& emulator = *static_cast<DspEmulator*>(self);
  const std::int64_t after = emulator.settings_.faults.overcurrent_after_commands;
  const bool armed = after >= 0 && !emulator.overcurrent_tripped_ && emulator.device_.commands > after;
  if (armed && (emulator.device_.faults & FERRO_DSP_FAULT_OVER_CURRENT) != 0) emulator.overcurrent_tripped_ = true;
  if (armed && !emulator.overcurrent_tripped_ && coil == 0) return static_cast<std::int16_t>(emulator.trip_ma_ + 1);
  return emulator.coils_[coil];
}

void DspEmulator::sendReply(void* self, const unsigned char* octets, unsigned int size) {
  static_cast<DspEmulator*>(self)->onReply(octets, size);
}

std::uint32_t DspEmulator::firmwareMicros(Clock::time_point now) const {
  const auto us = std::chrono::duration_cast<std::chrono::microseconds>(now - started_).count();
  return static_cast<std::uint32_t>(static_cast<std::uint64_t>(us));
}

bool DspEmulator::chance(double probability) { return probability > 0.0 && unit_(rng_) < probability; }

void DspEmulator::serve(double timeout_s) {
  const Clock::time_point end =
      Clock::now() + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(timeout_s));
  std::array<std::uint8_t, 256> buffer{};
  for (;;) {
    Clock::time_point now = Clock::now();
    sendDue(now);
    ferro_dsp_tick(&device_, firmwareMicros(now));
    refreshState();
    if (now >= end) return;
    Clock::time_point wake = end;
    if (pending_count_ > 0) wake = std::min(wake, pending_[0].due);
    std::uint32_t deadline_us = 0;
    if (ferro_dsp_watchdog_deadline(&device_, &deadline_us)) {
      // Just past the deadline, on the firmware's wrapping clock.
      const std::uint32_t left_us = deadline_us - firmwareMicros(now) + 1;
      wake = std::min(wake, now + std::chrono::microseconds(left_us));
    }
    const auto wait_us = std::chrono::duration_cast<std::chrono::microseconds>(wake - now).count();
    pollfd p{master_, POLLIN, 0};
    const int ready = ::poll(&p, 1, static_cast<int>((std::max<long long>(wait_us, 0) + 999) / 1000));
    // A signal ends the wait early so that whoever serves can look at why.
    if (ready < 0 && errno == EINTR) return;
    if (ready <= 0) continue;
    const ssize_t n = ::read(master_, buffer.data(), buffer.size());
    if (n <= 0) continue;
    now_ = Clock::now();
    receive(buffer.data(), static_cast<std::size_t>(n));
  }
}

void DspEmulator::receive(const std::uint8_t* bytes, std::size_t size) {
  const std::uint32_t now_us = firmwareMicros(now_);
  const std::int64_t stop_after = settings_.faults.stop_after_commands;
  for (std::size_t i = 0; i < size; ++i) {
    if (hung_) {
      ferro_dsp_command ignored;
      ignored_commands_ += ferro_dsp_parser_push(&ignored_parser_, bytes[i], &ignored);
      continue;
    }
    if (!ferro_dsp_receive(&device_, bytes[i], now_us)) continue;
    refreshState();
    if (on_command_) on_command_(state_.last_command, std::chrono::duration<double>(now_ - started_).count());
    hung_ = stop_after >= 0 && static_cast<std::int64_t>(device_.commands) >= stop_after;
  }
  refreshState();
}

void DspEmulator::refreshState() {
  state_.coils = coils_;
  state_.enabled = device_.enabled != 0;
  state_.faults = device_.faults;
  state_.commands = static_cast<std::int64_t>(device_.commands) + ignored_commands_;
  state_.has_command = device_.has_command != 0;
  const ferro_dsp_command& c = device_.last_command;
  state_.last_command.seq = c.seq;
  for (int i = 0; i < kNumCoils; ++i) state_.last_command.current_ma[static_cast<size_t>(i)] = c.current_ma[i];
  state_.last_command.enable = c.enable != 0;
  state_.rejected_frames = static_cast<std::int64_t>(device_.parser.rejected_frames);
  state_.watchdog_trips = static_cast<std::int64_t>(device_.watchdog_trips);
}

void DspEmulator::onReply(const unsigned char* octets, unsigned int size) {
  // The firmware sends nothing but reply frames (static_assert below); called from C, so no
  // exception may leave here.
  Pending out;
  const std::size_t n = std::min<std::size_t>(size, out.bytes.size());
  for (std::size_t i = 0; i < n; ++i) out.bytes[i] = static_cast<std::uint8_t>(octets[i]);
  const FaultInjection& f = settings_.faults;
  if (static_cast<std::int64_t>(device_.commands) > f.after_commands) {
    if (chance(f.drop_probability)) {
      ++state_.dropped;
      return;
    }
    if (chance(f.corrupt_probability)) {
      std::uniform_int_distribution<std::size_t> where(0, out.bytes.size() - 1);
      std::uniform_int_distribution<int> flip(1, 255);
      out.bytes[where(rng_)] ^= static_cast<std::uint8_t>(flip(rng_));
      ++state_.corrupted;
    }
    if (chance(f.delay_probability) && f.delay_s > 0.0) {
      if (pending_count_ == kMaxPending) {
        ++state_.dropped;
        return;
      }
      out.due = now_ + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(f.delay_s));
      pending_[pending_count_++] = out;
      ++state_.delayed;
      return;
    }
  }
  writeReply(out.bytes.data(), out.bytes.size());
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

}  // namespace ferro::sim
