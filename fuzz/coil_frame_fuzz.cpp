// Fuzz target: the serial frame parser of the coil driver's protocol
// (hardware/src/coil_protocol.cpp), fed the bytes in chunks as a serial port delivers them.
// Every frame it accepts must encode back to a frame it accepts again, unchanged.

#include <algorithm>
#include <cstdlib>
#include <type_traits>

#include "ferro/hardware/coil_protocol.hpp"
#include "fuzz_input.hpp"

namespace protocol = ferro::hardware::protocol;

namespace {

template <typename Frame>
void requireRoundTrip(const Frame& frame, protocol::Parser::Kind kind, bool (*same)(const Frame&, const Frame&)) {
  std::uint8_t bytes[protocol::kMaxFrameSize];
  const std::size_t n = protocol::encode(frame, bytes);
  protocol::Parser again;
  again.feed(bytes, n);
  protocol::Command command;
  protocol::Reply reply;
  if (again.next(command, reply) != kind) std::abort();
  if constexpr (std::is_same_v<Frame, protocol::Command>) {
    if (!same(frame, command)) std::abort();
  } else {
    if (!same(frame, reply)) std::abort();
  }
}

bool sameCommand(const protocol::Command& a, const protocol::Command& b) {
  return a.seq == b.seq && a.current_ma == b.current_ma && a.enable == b.enable;
}
bool sameReply(const protocol::Reply& a, const protocol::Reply& b) {
  return a.seq == b.seq && a.ack_seq == b.ack_seq && a.measured_ma == b.measured_ma && a.faults == b.faults;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  // The first byte sets the chunk size, as reads of a serial port come in pieces.
  const std::size_t chunk = 1 + data[0] % 64;
  protocol::Parser parser;
  protocol::Command command;
  protocol::Reply reply;
  for (std::size_t at = 1; at < size; at += chunk) {
    parser.feed(data + at, std::min(chunk, size - at));
    for (;;) {
      const protocol::Parser::Kind kind = parser.next(command, reply);
      if (kind == protocol::Parser::Kind::kNone) break;
      if (kind == protocol::Parser::Kind::kCommand) requireRoundTrip(command, kind, sameCommand);
      if (kind == protocol::Parser::Kind::kReply) requireRoundTrip(reply, kind, sameReply);
    }
  }
  return 0;
}
