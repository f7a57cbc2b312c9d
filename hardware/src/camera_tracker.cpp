#include "ferro/hardware/camera_tracker.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace ferro::hardware {

CameraTracker::CameraTracker(Camera& camera, const Rig& rig, const estimation::TrackerSettings& settings)
    : camera_(camera), tracker_(rig, settings), size_(rig.camera.width_px, rig.camera.height_px) {}

bool CameraTracker::grab(double now_s) {
  if (!camera_.grab(frame_)) return false;
  if (frame_.image.type() != CV_8UC3 || frame_.image.size() != size_) {
    throw std::invalid_argument("camera frame " + std::to_string(frame_.index) + " is " +
                                std::to_string(frame_.image.cols) + "x" + std::to_string(frame_.image.rows) +
                                ", expected the rig camera's " + std::to_string(size_.width) + "x" +
                                std::to_string(size_.height) + " BGR frames");
  }
  if (!anchored_) {
    offset_s_ = now_s - frame_.t_s;
    anchored_ = true;
  }
  frame_t_s_ = std::min(frame_.t_s + offset_s_, now_s);
  dropped_ += frame_.dropped_before;
  return true;
}

const estimation::Observation& CameraTracker::track() { return tracker_.track(frame_.image, frame_t_s_); }

}  // namespace ferro::hardware
