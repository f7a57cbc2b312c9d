#pragma once
// The real rig's coil driver (design §7): the DSP behind a serial port, spoken to in the
// protocol of docs/protocol.md. Each send() writes one command and waits for its reply.
//
// A reply that is missing, late (acknowledging an earlier command) or corrupt is tolerated
// once: the DSP still holds the last currents it was given. max_bad_replies commands in a row
// without a reply mean the link is dead; a command whose reply came after its wait but before
// the next command was answered (slowly), and max_late_replies of those in a row mean the link
// is dead too; a reply with fault bits means the DSP has zeroed the coils. Either way the
// driver commands zero currents with the coils disabled and stays in its safe state.

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "ferro/hardware/coil_driver.hpp"
#include "ferro/hardware/coil_protocol.hpp"
#include "ferro/hardware/serial_port.hpp"

namespace ferro::hardware {

struct SerialCoilDriverSettings {
  /// 115200 is what every USB-serial adapter and DSP UART offers; a command and its reply
  /// then take 3.6 ms on the wire (docs/protocol.md). 460800 or more shortens the send stage.
  int baud = 115200;
  /// Longest wait for the reply to a command [s]: the wire time at 115200 baud plus the DSP's
  /// turnaround, and short enough that a missing reply still leaves the 20 ms cycle room.
  double reply_timeout_s = 0.006;
  /// Longest wait for a write to go out [s].
  double write_timeout_s = 0.005;
  /// Commands in a row without a reply (none in its wait, none before the next command; or a
  /// corrupt one) after which the link counts as dead. 2 lets a single glitch pass and still
  /// reaches the safe state within two cycles.
  int max_bad_replies = 2;
  /// Commands in a row whose reply came after its wait but before the next command, after
  /// which the link counts as dead (persistently late). Such a reply shows the DSP took the
  /// command; on two cores a browser starting beside the loop delays the kernel's tty work (the
  /// reply's way in) by several ms now and then (docs/console.md). 5 is 100 ms at 50 Hz, the
  /// span the PC-side watchdog lets pass between commands.
  int max_late_replies = 5;
  /// When opening: commands without a reply before giving up, each waited for reply_timeout_s
  /// times this factor (the DSP may still be flushing a previous session).
  int handshake_attempts = 3;
  double handshake_timeout_factor = 10.0;
};

class SerialCoilDriver final : public CoilDriver {
 public:
  /// Opens the port and greets the DSP with a disabled zero command, which also clears
  /// faults latched from an earlier session. Throws std::invalid_argument for settings that
  /// cannot work, InputError for a port that cannot be opened, and std::runtime_error when the
  /// DSP does not answer or reports a fault it does not clear.
  SerialCoilDriver(const std::string& port, double max_current_a,
                   const SerialCoilDriverSettings& settings = SerialCoilDriverSettings{});
  /// Commands zero currents unless already in the safe state.
  ~SerialCoilDriver() override;

  bool send(const Currents& currents) override;
  void safeStop() noexcept override;
  bool safe() const override { return safe_; }
  const DriverStatus& status() const override { return status_; }

 private:
  enum class Outcome { kAcknowledged, kMissing, kLate, kCorrupt, kGone };
  /// Writes a command and waits up to `timeout_s` for its reply.
  Outcome exchange(const protocol::CoilMilliamps& ma, bool enable, double timeout_s);
  /// Reads what has arrived since the last exchange: replies to earlier commands are late.
  /// Notes in drained_reply_to_ the newest command they acknowledge.
  bool drainStale();
  /// Folds frames parsed so far into the status; true when the reply to `awaited` was among
  /// them (replies to other commands are late).
  bool takeFrames(std::optional<std::uint16_t> awaited, bool& saw_late);
  void fail(DriverFault fault, const char* detail) noexcept;
  /// The safe state for a reply's fault bits: the watchdog's, or another DSP fault.
  void failOnFaults(std::uint16_t faults) noexcept;

  SerialCoilDriverSettings settings_;
  double max_current_a_;
  SerialPort port_;
  protocol::Parser parser_;
  protocol::Command command_;
  protocol::Reply reply_;
  std::array<std::uint8_t, protocol::kMaxFrameSize> out_{};
  std::array<std::uint8_t, 256> in_{};
  std::uint16_t seq_ = 0;
  int bad_in_a_row_ = 0;
  int late_in_a_row_ = 0;
  /// The command acknowledged by the newest reply drainStale() read, if it read any, and the
  /// fault bits of the replies it read.
  std::optional<std::uint16_t> drained_reply_to_;
  std::uint16_t drained_faults_ = 0;
  std::uint64_t rejected_seen_ = 0;
  bool safe_ = false;
  DriverStatus status_;
};

}  // namespace ferro::hardware
