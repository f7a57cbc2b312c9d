#pragma once
// Where the loop's currents go (design §7): the serial DSP of the real rig or the simulated
// driver in front of the plant. A driver that meets a fault commands zero currents, enters its
// safe state and refuses to send anything else from then on.

#include <cstdint>

#include "ferro/model/types.hpp"

namespace ferro::hardware {

enum class DriverFault {
  kNone,
  /// Replies stopped coming, came late or corrupt too many times in a row, or the device
  /// went away.
  kLinkDead,
  /// The DSP's watchdog zeroed the coils: commands did not arrive in time.
  kWatchdog,
  /// The DSP reports a fault (over-current, temperature, supply, limit).
  kDspFault,
  /// The driver was asked for currents that are not finite.
  kBadCommand,
};
const char* toString(DriverFault fault);

/// Each current limited to [-max_current_a, max_current_a].
Currents clampCurrents(const Currents& currents, double max_current_a);

struct DriverStatus {
  DriverFault fault = DriverFault::kNone;
  /// Why, in a few words (static text).
  const char* detail = "";
  /// The DSP's fault bits in its last reply (docs/protocol.md).
  std::uint16_t dsp_faults = 0;
  /// The currents last commanded, after clamping to the rig limit [A].
  Currents sent = Currents::Zero();
  /// The currents the DSP measured after the last acknowledged command [A].
  Currents measured = Currents::Zero();
  std::int64_t commands = 0;
  std::int64_t replies = 0;
  /// Commands without a valid reply within the timeout.
  std::int64_t missing_replies = 0;
  /// Replies that came after their timeout (to an earlier command).
  std::int64_t late_replies = 0;
  /// Frames rejected on the way in.
  std::int64_t corrupt_replies = 0;
};

class CoilDriver {
 public:
  virtual ~CoilDriver() = default;
  /// Commands `currents`, clamped to the rig limit here again whatever the caller checked.
  /// False when the driver is (now) in its safe state; status() says why.
  virtual bool send(const Currents& currents) = 0;
  /// Commands zero currents with the coils disabled and enters the safe state. Idempotent;
  /// never throws.
  virtual void safeStop() noexcept = 0;
  virtual bool safe() const = 0;
  virtual const DriverStatus& status() const = 0;
};

}  // namespace ferro::hardware
