#include "ferro/hardware/frame_drops.hpp"

#include <cmath>
#include <stdexcept>

namespace ferro::hardware {

FrameDropDetector::FrameDropDetector(double fps, const FrameDropSettings& settings)
    : period_s_(1.0 / fps), gap_periods_(settings.gap_periods) {
  if (!(fps > 0.0) || !std::isfinite(fps)) throw std::invalid_argument("FrameDropDetector: fps must be positive");
  if (!(settings.gap_periods > 1.0 && settings.gap_periods <= 2.0)) {
    throw std::invalid_argument("FrameDropSettings: gap_periods must lie in (1, 2]");
  }
}

std::int64_t FrameDropDetector::observe(double t_s) {
  std::int64_t lost = 0;
  if (has_previous_) {
    const double periods = (t_s - previous_t_s_) / period_s_;
    if (periods > gap_periods_) lost = static_cast<std::int64_t>(std::llround(periods)) - 1;
  }
  has_previous_ = true;
  previous_t_s_ = t_s;
  dropped_ += lost;
  return lost;
}

}  // namespace ferro::hardware
