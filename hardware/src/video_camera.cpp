#include "ferro/hardware/video_camera.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>

namespace ferro::hardware {

VideoCamera::VideoCamera(const std::string& source, double fps) : fps_(fps) {
  const bool device = !source.empty() && std::all_of(source.begin(), source.end(), [](unsigned char c) {
    return std::isdigit(c) != 0;
  });
  const bool opened = device ? capture_.open(std::stoi(source)) : capture_.open(source);
  if (!opened || !capture_.isOpened()) {
    throw std::invalid_argument(source + ": cannot open this video source");
  }
}

bool VideoCamera::grab(Frame& frame) {
  if (!capture_.read(frame.image) || frame.image.empty()) return false;
  frame.index = frames_++;
  // Sources without timestamps report 0 or less for every frame after the first.
  const double ms = capture_.get(cv::CAP_PROP_POS_MSEC);
  frame.t_s = std::isfinite(ms) && (ms > 0.0 || frame.index == 0) ? ms * 1e-3 : static_cast<double>(frame.index) / fps_;
  return true;
}

}  // namespace ferro::hardware
