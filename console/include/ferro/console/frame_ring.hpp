#pragma once
// The frames of a recording, from the loop to the console's writer: a single-producer,
// single-consumer ring of snapshots sized once. Unlike the live handoff it keeps every frame
// while there is room; when the writer falls behind (a simulation faster than real time), the
// loop drops the frame and counts it rather than wait.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "ferro/console/live_snapshot.hpp"

namespace ferro::console {

class FrameRing {
 public:
  /// `capacity` slots whose images fit width × height.
  FrameRing(std::size_t capacity, int width_px, int height_px);

  void setEnabled(bool on) { enabled_.store(on, std::memory_order_release); }
  bool enabled() const { return enabled_.load(std::memory_order_acquire); }

  /// The loop's side: a slot to fill, or null when not recording or full (then counted as
  /// dropped). commit() publishes the slot filled.
  LiveSnapshot* slotToFill();
  void commit();

  /// The writer's side: the oldest filled slot, or null; release() frees it.
  const LiveSnapshot* oldest();
  void release();

  std::int64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }

 private:
  std::vector<LiveSnapshot> slots_;
  std::atomic<std::size_t> head_{0};
  std::atomic<std::size_t> tail_{0};
  std::atomic<bool> enabled_{false};
  std::atomic<std::int64_t> dropped_{0};
};

}  // namespace ferro::console
