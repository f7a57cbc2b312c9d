#include "ferro/hardware/camera_tracker.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include <fmt/format.h>

namespace ferro::hardware {

CameraTracker::CameraTracker(Camera& camera, const Rig& rig, const estimation::TrackerSettings& settings)
    : camera_(camera), tracker_(rig, settings), size_(rig.camera.width_px, rig.camera.height_px) {}

bool CameraTracker::grab(double now_s) {
  if (!camera_.grab(frame_)) return false;
  if (frame_.image.type() != CV_8UC3 || frame_.image.size() != size_) {
    // The camera changed what it delivers during the run: a runtime fault of the device.
    throw std::runtime_error(fmt::format("camera frame {} is {}x{}, expected the rig camera's {}x{} BGR frames",
                                         frame_.index, frame_.image.cols, frame_.image.rows, size_.width,
                                         size_.height));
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
