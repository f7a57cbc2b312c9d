#include "ferro/hardware/video_recorder.hpp"

#include <filesystem>

#include "ferro/model/input_error.hpp"

namespace ferro::hardware {

void VideoRecorder::checkPath(const std::string& path) {
  const std::string extension = std::filesystem::path(path).extension().string();
  if (extension != ".avi" && extension != ".mkv") {
    throw InputError(path + ": expected a video file ending in .avi or .mkv (written losslessly as FFV1)");
  }
}

VideoRecorder::VideoRecorder(const std::string& path, double fps, cv::Size size) {
  checkPath(path);
  if (!writer_.open(path, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('F', 'F', 'V', '1'), fps, size, true)) {
    throw InputError(path + ": cannot write this video file");
  }
}

void VideoRecorder::write(const cv::Mat& frame) { writer_.write(frame); }

}  // namespace ferro::hardware
