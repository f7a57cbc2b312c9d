#include "ferro/console/frame_ring.hpp"

#include <stdexcept>

namespace ferro::console {

FrameRing::FrameRing(std::size_t capacity, int width_px, int height_px) {
  if (capacity == 0) throw std::invalid_argument("FrameRing: capacity must be > 0");
  slots_.reserve(capacity);
  for (std::size_t i = 0; i < capacity; ++i) slots_.push_back(sizedSnapshot(width_px, height_px));
}

LiveSnapshot* FrameRing::slotToFill() {
  if (!enabled()) return nullptr;
  const std::size_t tail = tail_.load(std::memory_order_relaxed);
  if (tail - head_.load(std::memory_order_acquire) == slots_.size()) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return nullptr;
  }
  return &slots_[tail % slots_.size()];
}

void FrameRing::commit() { tail_.store(tail_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }

const LiveSnapshot* FrameRing::oldest() {
  const std::size_t head = head_.load(std::memory_order_relaxed);
  if (head == tail_.load(std::memory_order_acquire)) return nullptr;
  return &slots_[head % slots_.size()];
}

void FrameRing::release() { head_.store(head_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }

}  // namespace ferro::console
