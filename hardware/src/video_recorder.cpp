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

VideoRecorder::VideoRecorder(const std::string& path, double fps, cv::Size size, Codec codec) {
  checkPath(path);
  const int fourcc = codec == Codec::kLossless ? cv::VideoWriter::fourcc('F', 'F', 'V', '1')
                                               : cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
  if (!writer_.open(path, cv::CAP_FFMPEG, fourcc, fps, size, true)) {
    throw InputError(path + ": cannot write this video file");
  }
}

void VideoRecorder::write(const cv::Mat& frame) { writer_.write(frame); }

}  // namespace ferro::hardware
