#pragma once
// A wait-free handoff of the latest value from one writer thread to one reader thread: the rig
// loop publishes a snapshot every cycle and never waits for the console, which takes the newest
// one when it gets round to it (older ones are overwritten, never queued). Three slots: the
// writer's, the reader's, and the one in between, swapped by one atomic exchange each side.

#include <array>
#include <atomic>

namespace ferro::console {

template <class T>
class TripleBuffer {
 public:
  /// Every slot starts as a copy of `initial`, so that slots holding buffers (an image) are
  /// sized once here and reused.
  explicit TripleBuffer(const T& initial) : slots_{initial, initial, initial} {}
  TripleBuffer(const TripleBuffer&) = delete;
  TripleBuffer& operator=(const TripleBuffer&) = delete;

  /// The writer's slot: fill it, then publish().
  T& back() { return slots_[back_]; }
  /// Makes the back slot the newest value; the writer gets the slot in between to fill next.
  void publish() { back_ = middle_.exchange(back_ | kFresh, std::memory_order_acq_rel) & kIndex; }

  /// The reader takes the newest value if one was published since its last fetch; true then.
  bool fetch() {
    if ((middle_.load(std::memory_order_acquire) & kFresh) == 0) return false;
    front_ = middle_.exchange(front_, std::memory_order_acq_rel) & kIndex;
    return true;
  }
  /// The reader's slot: the value of the last successful fetch().
  const T& front() const { return slots_[front_]; }

 private:
  static constexpr int kIndex = 3;
  static constexpr int kFresh = 4;

  std::array<T, 3> slots_;
  int back_ = 0;
  std::atomic<int> middle_{1};
  int front_ = 2;
};

}  // namespace ferro::console
