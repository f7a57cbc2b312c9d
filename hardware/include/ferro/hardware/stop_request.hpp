#pragma once
// What may ask the rig loop to stop between cycles: a signal (StopSignal), the operator at the
// console (OperatorStop), or either (EitherStop). The loop asks requested() before every cycle
// and every send, on its own thread, so an implementation answers without blocking.

#include <atomic>

namespace ferro::hardware {

enum class StopReason;

class StopRequest {
 public:
  virtual ~StopRequest() = default;
  virtual bool requested() const = 0;
  /// The stop to report once requested(): kSignal or kOperator.
  virtual StopReason reason() const = 0;
  /// Who asked, for the run's message ("SIGINT", "the operator").
  virtual const char* who() const = 0;
};

/// Set from any thread (the console's), read by the loop.
class OperatorStop final : public StopRequest {
 public:
  void request() { requested_.store(true, std::memory_order_release); }
  bool requested() const override { return requested_.load(std::memory_order_acquire); }
  StopReason reason() const override;
  const char* who() const override { return "the operator"; }

 private:
  std::atomic<bool> requested_{false};
};

/// Stops when either asks; reports the first of the two that did. Either may be null.
class EitherStop final : public StopRequest {
 public:
  EitherStop(const StopRequest* first, const StopRequest* second) : first_(first), second_(second) {}
  bool requested() const override { return asked() != nullptr; }
  StopReason reason() const override;
  const char* who() const override;

 private:
  const StopRequest* asked() const;

  const StopRequest* first_;
  const StopRequest* second_;
};

}  // namespace ferro::hardware
