#pragma once
// A camera behind cv::VideoCapture (design §7): a recorded video, a device number or a
// capture pipeline. Frames are stamped with the source's own timestamps when it has them and
// with index / fps when it does not.

#include <string>

#include <opencv2/videoio.hpp>

#include "ferro/hardware/camera.hpp"

namespace ferro::hardware {

class VideoCamera final : public Camera {
 public:
  /// `source` all digits opens that device; anything else is passed to cv::VideoCapture as it
  /// is. `fps` stamps frames of sources without timestamps. Throws std::invalid_argument when
  /// the source cannot be opened.
  VideoCamera(const std::string& source, double fps);

  bool grab(Frame& frame) override;

 private:
  cv::VideoCapture capture_;
  double fps_;
  std::int64_t frames_ = 0;
};

}  // namespace ferro::hardware
