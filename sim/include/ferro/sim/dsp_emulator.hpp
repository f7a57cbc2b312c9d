#pragma once
// An emulator of the coil driver's DSP on a pseudo-terminal (`ferro dsp-emulator`), so that
// the serial path can be run and tested without hardware. The DSP is the reference firmware
// (firmware/, docs/firmware.md), run as it is on an emulated board: ideal coils that carry what
// they are driven with, their current sense, and the UART as the pseudo-terminal. Every byte
// the driver writes goes through the firmware's parser, every reply is the firmware's. Faults
// are injected around the firmware, where they happen on a real rig: replies dropped,
// corrupted or delayed on the wire, the DSP's main loop hanging (its watchdog still runs), an
// over-current seen by the current sense, a coil with an open winding.

#include <array>
#include <chrono>
#include <cstdint>
#include <functional>
#include <random>
#include <string>

#include "ferro/hardware/coil_protocol.hpp"
#include "ferro_dsp/device.h"

namespace ferro::sim {

struct FaultInjection {
  /// Commands answered faithfully before drops, corruption and delays begin.
  std::int64_t after_commands = 0;
  /// Probabilities, per reply, that it is not sent, that one of its bytes is changed, that it
  /// is held back by delay_s.
  double drop_probability = 0.0;
  double corrupt_probability = 0.0;
  double delay_probability = 0.0;
  double delay_s = 0.0;
  /// After answering this many commands the DSP hangs: it neither applies nor answers any
  /// more, and its watchdog (a timer, still running) zeroes the coils. -1: never.
  std::int64_t stop_after_commands = -1;
  /// From the command after this many, coil 1's current sense reads beyond the trip level
  /// until the firmware has tripped on it once: coils zeroed, over-current reported. -1: never.
  std::int64_t overcurrent_after_commands = -1;
  /// This coil (0-based) has an open winding: it carries, and so measures, no current whatever
  /// it is commanded; no fault bit tells. -1: none.
  int dead_coil = -1;
  std::uint64_t seed = 1;
};

struct DspEmulatorSettings {
  /// The DSP's own current limit [A], normally the rig's: a command beyond it is a PC fault.
  double max_current_a = 2.5;
  /// Without a valid command for this long the coils are zeroed [s] (docs/protocol.md).
  double watchdog_s = 0.1;
  /// The firmware's over-current trip level as a multiple of max_current_a: a driver stage's
  /// comparator sits above the largest current it is ever commanded.
  double trip_factor = 1.2;
  FaultInjection faults;
};

struct DspState {
  /// What the coils carry now [mA].
  hardware::protocol::CoilMilliamps coils{};
  bool enabled = false;
  /// Latched fault bits.
  std::uint16_t faults = 0;
  /// Valid commands received (including those a hung DSP no longer took).
  std::int64_t commands = 0;
  bool has_command = false;
  hardware::protocol::Command last_command;
  std::int64_t rejected_frames = 0;
  std::int64_t replies = 0;
  std::int64_t dropped = 0;
  std::int64_t corrupted = 0;
  std::int64_t delayed = 0;
  std::int64_t watchdog_trips = 0;
};

class DspEmulator {
 public:
  /// Opens a pseudo-terminal in raw mode. Throws std::invalid_argument for settings that
  /// cannot work and std::runtime_error when no pseudo-terminal can be had.
  explicit DspEmulator(const DspEmulatorSettings& settings = DspEmulatorSettings{});
  ~DspEmulator();
  DspEmulator(const DspEmulator&) = delete;
  DspEmulator& operator=(const DspEmulator&) = delete;

  /// The terminal a driver opens, e.g. /dev/pts/3.
  const std::string& path() const { return path_; }
  /// Serves for up to timeout_s (less when a signal arrives): answers commands, sends delayed
  /// replies when due, runs the watchdog.
  void serve(double timeout_s);
  const DspState& state() const { return state_; }
  /// Called with each command applied and the seconds since the emulator started.
  void onCommand(std::function<void(const hardware::protocol::Command&, double)> callback) {
    on_command_ = std::move(callback);
  }

 private:
  using Clock = std::chrono::steady_clock;
  struct Pending {
    Clock::time_point due;
    std::array<std::uint8_t, hardware::protocol::kReplyFrameSize> bytes{};
  };
  static constexpr std::size_t kMaxPending = 32;

  // The emulated board, behind the firmware's hardware interface (ferro_dsp_hal).
  static void setCurrent(void* self, unsigned int coil, std::int16_t milliamps);
  static std::int16_t readCurrent(void* self, unsigned int coil);
  static void sendReply(void* self, const unsigned char* octets, unsigned int size);

  /// Hands received bytes to the firmware, or to nobody once it hangs.
  void receive(const std::uint8_t* bytes, std::size_t size);
  /// The firmware's microsecond clock: time since the emulator started, wrapping as a
  /// microcontroller's counter does.
  std::uint32_t firmwareMicros(Clock::time_point now) const;
  void onReply(const unsigned char* octets, unsigned int size);
  void writeReply(const std::uint8_t* bytes, std::size_t size);
  void sendDue(Clock::time_point now);
  /// Copies what the firmware holds into state_.
  void refreshState();
  bool chance(double probability);

  DspEmulatorSettings settings_;
  int master_ = -1;
  /// Held open so that the terminal survives a driver closing it and opening it again.
  int slave_ = -1;
  std::string path_;
  ferro_dsp_device device_{};
  /// What the emulated coils carry [mA].
  hardware::protocol::CoilMilliamps coils_{};
  std::int16_t trip_ma_ = 0;
  bool hung_ = false;
  /// Counts the commands a hung DSP no longer takes.
  ferro_dsp_parser ignored_parser_{};
  std::int64_t ignored_commands_ = 0;
  bool overcurrent_tripped_ = false;
  DspState state_;
  Clock::time_point started_;
  /// When the bytes being handed to the firmware arrived.
  Clock::time_point now_;
  std::array<Pending, kMaxPending> pending_{};
  std::size_t pending_count_ = 0;
  std::mt19937_64 rng_;
  std::uniform_real_distribution<double> unit_{0.0, 1.0};
  std::function<void(const hardware::protocol::Command&, double)> on_command_;
};

}  // namespace ferro::sim
