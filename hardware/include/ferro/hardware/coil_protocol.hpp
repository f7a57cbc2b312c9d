#pragma once
// The serial protocol between the PC and the coil driver's DSP (docs/protocol.md): framing,
// the command and the reply, and a stream parser that finds valid frames among noise.
//
// A frame on the wire:
//   sync 0xA5 0x5A | seq u16 | type u8 | length u8 | payload | CRC-16/CCITT-FALSE u16
// Multi-byte fields are little-endian; the CRC covers seq through the payload. Each type has
// one payload length, so a frame whose length byte does not match its type is rejected before
// its CRC is even looked at.

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "ferro/model/types.hpp"

namespace ferro::hardware::protocol {

inline constexpr std::uint8_t kSync0 = 0xA5;
inline constexpr std::uint8_t kSync1 = 0x5A;
/// PC -> DSP: the currents to drive.
inline constexpr std::uint8_t kTypeCommand = 0x43;
/// DSP -> PC: the answer to one command.
inline constexpr std::uint8_t kTypeReply = 0x52;

inline constexpr std::size_t kHeaderSize = 6;
inline constexpr std::size_t kCrcSize = 2;
/// Five currents of 2 bytes and the flags.
inline constexpr std::size_t kCommandPayloadSize = 2 * kNumCoils + 1;
/// The acknowledged seq, five currents and the fault bits, 2 bytes each.
inline constexpr std::size_t kReplyPayloadSize = 2 + 2 * kNumCoils + 2;
inline constexpr std::size_t kCommandFrameSize = kHeaderSize + kCommandPayloadSize + kCrcSize;
inline constexpr std::size_t kReplyFrameSize = kHeaderSize + kReplyPayloadSize + kCrcSize;
inline constexpr std::size_t kMaxFrameSize = kReplyFrameSize;

/// Command flag: the coils may carry current. Without it the DSP drives zero whatever the
/// currents say, disarms its watchdog and clears latched faults.
inline constexpr std::uint8_t kFlagEnable = 0x01;

// Reply fault bits. Every one means the DSP has zeroed the coils and keeps them at zero until
// a command without kFlagEnable acknowledges the fault.
/// No valid command arrived within the watchdog timeout.
inline constexpr std::uint16_t kFaultWatchdog = 0x0001;
/// A measured current exceeded the DSP's trip level.
inline constexpr std::uint16_t kFaultOverCurrent = 0x0002;
inline constexpr std::uint16_t kFaultOverTemperature = 0x0004;
/// The coil supply is out of range.
inline constexpr std::uint16_t kFaultSupply = 0x0008;
/// A command asked for more than the DSP's own current limit (the PC should never do this).
inline constexpr std::uint16_t kFaultCommandLimit = 0x0010;
inline constexpr std::uint16_t kKnownFaults =
    kFaultWatchdog | kFaultOverCurrent | kFaultOverTemperature | kFaultSupply | kFaultCommandLimit;

using CoilMilliamps = std::array<std::int16_t, kNumCoils>;

struct Command {
  std::uint16_t seq = 0;
  /// Coil 1 first.
  CoilMilliamps current_ma{};
  bool enable = false;
};

struct Reply {
  /// The DSP's own count of replies.
  std::uint16_t seq = 0;
  /// The seq of the command this answers.
  std::uint16_t ack_seq = 0;
  /// The coil currents the DSP measured after applying that command.
  CoilMilliamps measured_ma{};
  std::uint16_t faults = 0;
};

/// Currents on the wire: rounded to the milliampere, and never beyond limit_a (rounded down
/// to the milliampere) whatever the input; NaN becomes 0.
CoilMilliamps toMilliamps(const Currents& amps, double limit_a);
Currents toAmps(const CoilMilliamps& milliamps);

/// CRC-16/CCITT-FALSE: polynomial 0x1021, initial 0xFFFF, no reflection, no final xor
/// (check value 0x29B1 for "123456789"). Detects every error burst of up to 16 bits, so every
/// single corrupted byte.
std::uint16_t crc16(const std::uint8_t* data, std::size_t size);

/// The names of the fault bits set, e.g. "watchdog, over-current"; "none" for 0.
std::string describeFaults(std::uint16_t faults);

/// Writes the frame into `out` (at least kCommandFrameSize / kReplyFrameSize bytes); returns
/// its size.
std::size_t encode(const Command& command, std::uint8_t* out);
std::size_t encode(const Reply& reply, std::uint8_t* out);

/// Finds frames in a byte stream: skips noise up to a sync pattern, rejects frames with an
/// unknown type, a wrong length, a bad CRC or an invalid payload (unknown flag or fault bits),
/// and resynchronises one byte after the start of a rejected frame, so that a valid frame
/// hidden behind a corrupted one is still found. Fixed-size buffer, no allocation.
class Parser {
 public:
  enum class Kind { kNone, kCommand, kReply };

  /// Appends bytes received. When more arrive than the buffer holds without forming a frame,
  /// the oldest are dropped (and counted).
  void feed(const std::uint8_t* data, std::size_t size);
  /// Takes the next valid frame out of the buffer, filling `command` or `reply`; kNone when no
  /// complete valid frame is buffered.
  Kind next(Command& command, Reply& reply);

  /// Frames that started with the sync pattern but were rejected.
  std::uint64_t rejectedFrames() const { return rejected_; }
  /// Bytes skipped outside frames (noise, or the rest of rejected frames).
  std::uint64_t skippedBytes() const { return skipped_; }
  void clear() { size_ = 0; }

 private:
  void drop(std::size_t count);

  static constexpr std::size_t kCapacity = 8 * kMaxFrameSize;
  std::array<std::uint8_t, kCapacity> buffer_{};
  std::size_t size_ = 0;
  std::uint64_t rejected_ = 0;
  std::uint64_t skipped_ = 0;
};

}  // namespace ferro::hardware::protocol
