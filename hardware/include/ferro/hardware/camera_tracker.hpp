#pragma once
// A Camera and the Tracker as the loop's ObservationSource. Frame times are the camera's own
// (a device's clock, a video's timeline) and are carried onto the loop's clock by the offset
// seen at the first frame; a frame is never stamped later than the moment it was grabbed.

#include "ferro/estimation/tracker.hpp"
#include "ferro/hardware/camera.hpp"
#include "ferro/hardware/observation_source.hpp"
#include "ferro/model/rig.hpp"

namespace ferro::hardware {

class CameraTracker final : public ObservationSource {
 public:
  /// `camera` must outlive this. Throws std::invalid_argument for tracker settings that
  /// cannot work.
  CameraTracker(Camera& camera, const Rig& rig,
                const estimation::TrackerSettings& settings = estimation::TrackerSettings{},
                const Scene& scene = Scene{});

  /// Throws std::invalid_argument for a frame that is not the rig camera's size and type.
  bool grab(double now_s) override;
  const estimation::Observation& track() override;
  const Frame* frame() const override { return &frame_; }
  std::int64_t droppedFrames() const override { return dropped_; }
  estimation::Tracker& tracker() { return tracker_; }

 private:
  Camera& camera_;
  estimation::Tracker tracker_;
  cv::Size size_;
  Frame frame_;
  bool anchored_ = false;
  /// Loop clock minus camera clock, from the first frame.
  double offset_s_ = 0.0;
  double frame_t_s_ = 0.0;
  std::int64_t dropped_ = 0;
};

}  // namespace ferro::hardware
