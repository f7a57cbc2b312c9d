#include "ferro/hardware/coil_protocol.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace ferro::hardware::protocol {
namespace {

constexpr double kMilliampsPerAmp = 1e3;
/// Keeps a limit given in amperes (2.5) from rounding down a milliampere short (2499).
constexpr double kLimitRoundingSlack = 1e-9;

constexpr std::uint16_t kCrcPolynomial = 0x1021;
constexpr std::uint16_t kCrcInitial = 0xFFFF;

// Field offsets within a frame.
constexpr std::size_t kSeqOffset = 2;
constexpr std::size_t kTypeOffset = 4;
constexpr std::size_t kLengthOffset = 5;

void putU16(std::uint8_t* out, std::uint16_t value) {
  out[0] = static_cast<std::uint8_t>(value & 0xFF);
  out[1] = static_cast<std::uint8_t>(value >> 8);
}

std::uint16_t getU16(const std::uint8_t* in) {
  return static_cast<std::uint16_t>(in[0] | (static_cast<std::uint16_t>(in[1]) << 8));
}

void putMilliamps(std::uint8_t* out, const CoilMilliamps& ma) {
  for (int i = 0; i < kNumCoils; ++i) putU16(out + 2 * i, static_cast<std::uint16_t>(ma[static_cast<std::size_t>(i)]));
}

void getMilliamps(const std::uint8_t* in, CoilMilliamps& ma) {
  for (int i = 0; i < kNumCoils; ++i) ma[static_cast<std::size_t>(i)] = static_cast<std::int16_t>(getU16(in + 2 * i));
}

/// Sync, seq, type and length in front of a payload of `length` bytes that the caller has
/// written at out + kHeaderSize; appends the CRC.
std::size_t frame(std::uint16_t seq, std::uint8_t type, std::size_t length, std::uint8_t* out) {
  out[0] = kSync0;
  out[1] = kSync1;
  putU16(out + kSeqOffset, seq);
  out[kTypeOffset] = type;
  out[kLengthOffset] = static_cast<std::uint8_t>(length);
  const std::size_t crc_at = kHeaderSize + length;
  putU16(out + crc_at, crc16(out + kSeqOffset, crc_at - kSeqOffset));
  return crc_at + kCrcSize;
}

std::size_t payloadSize(std::uint8_t type) {
  switch (type) {
    case kTypeCommand:
      return kCommandPayloadSize;
    case kTypeReply:
      return kReplyPayloadSize;
    default:
      return 0;
  }
}

}  // namespace

std::uint16_t crc16(const std::uint8_t* data, std::size_t size) {
  std::uint16_t crc = kCrcInitial;
  for (std::size_t i = 0; i < size; ++i) {
    crc ^= static_cast<std::uint16_t>(data[i]) << 8;
    for (int bit = 0; bit < 8; ++bit) {
      crc = (crc & 0x8000) != 0 ? static_cast<std::uint16_t>((crc << 1) ^ kCrcPolynomial)
                                : static_cast<std::uint16_t>(crc << 1);
    }
  }
  return crc;
}

CoilMilliamps toMilliamps(const Currents& amps, double limit_a) {
  const double limit_ma =
      std::min(std::floor(limit_a * kMilliampsPerAmp + kLimitRoundingSlack), static_cast<double>(INT16_MAX));
  CoilMilliamps ma{};
  for (int i = 0; i < kNumCoils; ++i) {
    const double value = std::round(amps(i) * kMilliampsPerAmp);
    ma[static_cast<std::size_t>(i)] =
        std::isnan(value) ? 0 : static_cast<std::int16_t>(std::clamp(value, -limit_ma, limit_ma));
  }
  return ma;
}

Currents toAmps(const CoilMilliamps& milliamps) {
  Currents amps;
  for (int i = 0; i < kNumCoils; ++i) amps(i) = milliamps[static_cast<std::size_t>(i)] / kMilliampsPerAmp;
  return amps;
}

std::string describeFaults(std::uint16_t faults) {
  static constexpr struct {
    std::uint16_t bit;
    const char* name;
  } kNames[] = {{kFaultWatchdog, "watchdog"},
                {kFaultOverCurrent, "over-current"},
                {kFaultOverTemperature, "over-temperature"},
                {kFaultSupply, "supply out of range"},
                {kFaultCommandLimit, "command beyond the DSP's limit"}};
  std::string text;
  for (const auto& entry : kNames) {
    if ((faults & entry.bit) != 0) text += (text.empty() ? "" : ", ") + std::string(entry.name);
  }
  return text.empty() ? "none" : text;
}

std::size_t encode(const Command& command, std::uint8_t* out) {
  std::uint8_t* payload = out + kHeaderSize;
  putMilliamps(payload, command.current_ma);
  payload[2 * kNumCoils] = command.enable ? kFlagEnable : 0;
  return frame(command.seq, kTypeCommand, kCommandPayloadSize, out);
}

std::size_t encode(const Reply& reply, std::uint8_t* out) {
  std::uint8_t* payload = out + kHeaderSize;
  putU16(payload, reply.ack_seq);
  putMilliamps(payload + 2, reply.measured_ma);
  putU16(payload + 2 + 2 * kNumCoils, reply.faults);
  return frame(reply.seq, kTypeReply, kReplyPayloadSize, out);
}

void Parser::feed(const std::uint8_t* data, std::size_t size) {
  if (size >= kCapacity) {
    skipped_ += size_ + (size - kCapacity);
    data += size - kCapacity;
    size = kCapacity;
    size_ = 0;
  } else if (size_ + size > kCapacity) {
    drop(size_ + size - kCapacity);
  }
  std::memcpy(buffer_.data() + size_, data, size);
  size_ += size;
}

void Parser::drop(std::size_t count) {
  count = std::min(count, size_);
  std::memmove(buffer_.data(), buffer_.data() + count, size_ - count);
  size_ -= count;
  skipped_ += count;
}

Parser::Kind Parser::next(Command& command, Reply& reply) {
  for (;;) {
    // A lone first sync byte at the very end may still become a frame.
    std::size_t start = 0;
    while (start < size_ && !(buffer_[start] == kSync0 && (start + 1 == size_ || buffer_[start + 1] == kSync1))) {
      ++start;
    }
    drop(start);
    if (size_ < kHeaderSize) return Kind::kNone;

    const std::uint8_t type = buffer_[kTypeOffset];
    const std::size_t length = buffer_[kLengthOffset];
    const std::size_t expected = payloadSize(type);
    if (expected == 0 || length != expected) {
      ++rejected_;
      drop(1);
      continue;
    }
    const std::size_t total = kHeaderSize + length + kCrcSize;
    if (size_ < total) return Kind::kNone;

    const std::uint8_t* f = buffer_.data();
    const std::uint8_t* payload = f + kHeaderSize;
    bool valid = getU16(f + kHeaderSize + length) == crc16(f + kSeqOffset, kHeaderSize + length - kSeqOffset);
    Kind kind = Kind::kNone;
    if (valid && type == kTypeCommand) {
      const std::uint8_t flags = payload[2 * kNumCoils];
      valid = (flags & ~kFlagEnable) == 0;
      if (valid) {
        command.seq = getU16(f + kSeqOffset);
        getMilliamps(payload, command.current_ma);
        command.enable = (flags & kFlagEnable) != 0;
        kind = Kind::kCommand;
      }
    } else if (valid) {
      const std::uint16_t faults = getU16(payload + 2 + 2 * kNumCoils);
      valid = (faults & ~kKnownFaults) == 0;
      if (valid) {
        reply.seq = getU16(f + kSeqOffset);
        reply.ack_seq = getU16(payload);
        getMilliamps(payload + 2, reply.measured_ma);
        reply.faults = faults;
        kind = Kind::kReply;
      }
    }
    if (!valid) {
      ++rejected_;
      drop(1);
      continue;
    }
    // Consumed as a frame, not skipped.
    std::memmove(buffer_.data(), buffer_.data() + total, size_ - total);
    size_ -= total;
    return kind;
  }
}

}  // namespace ferro::hardware::protocol
