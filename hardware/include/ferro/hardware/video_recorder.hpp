#pragma once
// Writes camera frames to a video losslessly (FFV1 in .avi or .mkv, through OpenCV's FFmpeg
// backend), so that a recorded run can be tracked again with exactly the same result.

#include <string>

#include <opencv2/videoio.hpp>

namespace ferro::hardware {

class VideoRecorder {
 public:
  /// kLossless: FFV1, every pixel kept (a recording to track again); kShareable: Motion JPEG,
  /// about a twentieth of the size, for people to watch.
  enum class Codec { kLossless, kShareable };

  /// Throws InputError for a path that does not end in .avi or .mkv, or that
  /// cannot be written.
  VideoRecorder(const std::string& path, double fps, cv::Size size, Codec codec = Codec::kLossless);

  /// Throws InputError for a path that does not end in .avi or .mkv.
  static void checkPath(const std::string& path);
  /// Appends an 8-bit BGR frame of the size given at construction.
  void write(const cv::Mat& frame);

 private:
  cv::VideoWriter writer_;
};

}  // namespace ferro::hardware
