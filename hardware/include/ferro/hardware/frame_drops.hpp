#pragma once
// Dropped-frame detection from frame timestamps: a camera running at a known rate that shows
// a gap of n periods between two frames has lost n - 1 frames in between.

#include <cstdint>

namespace ferro::hardware {

struct FrameDropSettings {
  /// A gap longer than this many frame periods counts as lost frames. Between 1 and 2, so that
  /// timestamp jitter of up to half a period is no drop and one missing frame always is.
  double gap_periods = 1.5;
};

class FrameDropDetector {
 public:
  /// Throws std::invalid_argument for fps <= 0 or gap_periods outside (1, 2].
  explicit FrameDropDetector(double fps, const FrameDropSettings& settings = FrameDropSettings{});

  /// The frames lost just before the frame stamped t_s (0 for the first).
  std::int64_t observe(double t_s);
  std::int64_t dropped() const { return dropped_; }

 private:
  double period_s_;
  double gap_periods_;
  bool has_previous_ = false;
  double previous_t_s_ = 0.0;
  std::int64_t dropped_ = 0;
};

}  // namespace ferro::hardware
