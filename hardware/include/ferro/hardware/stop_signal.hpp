#pragma once
// SIGINT, SIGTERM and SIGHUP as a request to stop: while a StopSignal exists they set a flag
// instead of killing the process, and interrupt blocking waits (no SA_RESTART) so that the
// loop sees the request within a cycle. The previous handlers come back on destruction.

#include <csignal>

#include "ferro/hardware/stop_request.hpp"

namespace ferro::hardware {

class StopSignal final : public StopRequest {
 public:
  /// Throws std::logic_error when another StopSignal exists.
  StopSignal();
  ~StopSignal();
  StopSignal(const StopSignal&) = delete;
  StopSignal& operator=(const StopSignal&) = delete;

  bool requested() const override;
  StopReason reason() const override;
  const char* who() const override { return signalName(); }
  /// The signal that asked, 0 before one did.
  int signal() const;
  /// Its name, e.g. "SIGINT".
  const char* signalName() const;

 private:
  static constexpr int kSignalCount = 3;
  struct sigaction previous_[kSignalCount];
};

}  // namespace ferro::hardware
