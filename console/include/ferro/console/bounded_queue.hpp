#pragma once
// A fixed-capacity queue from the console's threads to the rig loop: pushes fail when it is
// full (the console answers "busy"), and the loop only ever tries the lock, so a console thread
// holding it delays nothing: the commands wait for the next cycle.

#include <array>
#include <cstddef>
#include <mutex>
#include <utility>

namespace ferro::console {

template <class T, std::size_t Capacity>
class BoundedQueue {
 public:
  /// False when the queue is full; the value is then left untouched.
  bool push(T&& value) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (size_ == Capacity) return false;
    slots_[(head_ + size_) % Capacity] = std::move(value);
    ++size_;
    return true;
  }

  /// As push, but gives up at once when another thread holds the lock (the loop's side).
  bool tryPush(T&& value) {
    const std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
    if (!lock.owns_lock() || size_ == Capacity) return false;
    slots_[(head_ + size_) % Capacity] = std::move(value);
    ++size_;
    return true;
  }

  /// Takes the oldest value into `out` if the lock is free and the queue is not empty; never
  /// waits.
  bool tryPop(T& out) {
    const std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
    if (!lock.owns_lock() || size_ == 0) return false;
    out = std::move(slots_[head_]);
    head_ = (head_ + 1) % Capacity;
    --size_;
    return true;
  }

  /// The console's side: waits for the lock.
  bool pop(T& out) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (size_ == 0) return false;
    out = std::move(slots_[head_]);
    head_ = (head_ + 1) % Capacity;
    --size_;
    return true;
  }

  std::size_t size() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return size_;
  }
  static constexpr std::size_t capacity() { return Capacity; }

 private:
  mutable std::mutex mutex_;
  std::array<T, Capacity> slots_{};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace ferro::console
