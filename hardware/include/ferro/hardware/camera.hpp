#pragma once
// A source of camera frames (design §7): the simulated camera or a real one behind
// cv::VideoCapture. Each frame carries the time it was taken and how many frames were lost
// before it.

#include <cstdint>

#include <opencv2/core.hpp>

namespace ferro::hardware {

struct Frame {
  /// 8-bit BGR.
  cv::Mat image;
  /// When the frame was taken [s].
  double t_s = 0.0;
  /// 0 for the first frame of the source.
  std::int64_t index = -1;
  /// Frames the source lost just before this one (a gap in its timestamps).
  std::int64_t dropped_before = 0;
};

class Camera {
 public:
  virtual ~Camera() = default;
  /// Fills `frame` with the next image; false when there is none (end of a video, a device that
  /// stopped). Reuses frame.image's buffer when it has the right size.
  virtual bool grab(Frame& frame) = 0;
};

}  // namespace ferro::hardware
