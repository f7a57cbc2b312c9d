#include "ferro/app/track_video.hpp"

#include <optional>
#include <stdexcept>

#include "ferro/app/input_bounds.hpp"
#include "ferro/app/tracks_csv.hpp"
#include "ferro/estimation/tracker.hpp"
#include "ferro/hardware/video_camera.hpp"
#include "ferro/model/rig.hpp"

namespace ferro::app {

TrackOutcome trackVideo(const TrackOptions& options) {
  const Rig rig = loadRig(options.rig);
  hardware::VideoCameraSettings camera_settings;
  camera_settings.device_size = cv::Size(rig.camera.width_px, rig.camera.height_px);
  camera_settings.device_fps = rig.camera.fps;
  hardware::VideoCamera camera(options.video, rig.camera.fps, camera_settings);
  estimation::Tracker tracker(rig);
  hardware::Frame frame;
  std::optional<TracksCsv> tracks;
  std::int64_t frames = 0;
  std::int64_t lost = 0;
  while (camera.grab(frame)) {
    if (frame.image.type() != CV_8UC3 || frame.image.cols != rig.camera.width_px ||
        frame.image.rows != rig.camera.height_px) {
      throw std::invalid_argument(options.video + ": frame " + std::to_string(frame.index) + " is " +
                                  std::to_string(frame.image.cols) + "x" + std::to_string(frame.image.rows) +
                                  ", expected the rig camera's " + std::to_string(rig.camera.width_px) + "x" +
                                  std::to_string(rig.camera.height_px) + " BGR frames");
    }
    if (!tracks) tracks.emplace(options.out);
    const estimation::Observation& seen = tracker.track(frame.image, frame.t_s);
    tracks->write(frame.index, seen);
    lost += seen.lost ? 1 : 0;
    ++frames;
  }
  if (frames == 0) throw std::invalid_argument(options.video + ": the video has no frames");
  const std::int64_t announced = camera.announcedFrameCount();
  const double missing = static_cast<double>(announced - frames);
  if (announced > 0 && missing > bounds::kMaxLostFrameFraction * static_cast<double>(announced)) {
    throw std::invalid_argument(options.video + ": decoded " + std::to_string(frames) + " of the " +
                                std::to_string(announced) + " frames its container announces (at most " +
                                std::to_string(static_cast<int>(bounds::kMaxLostFrameFraction * 100)) +
                                " % may be lost): the file is cut short or damaged; " + options.out +
                                " holds the frames decoded");
  }
  if (static_cast<double>(lost) > bounds::kMaxTrackerLostFraction * static_cast<double>(frames)) {
    throw std::runtime_error(options.video + ": the tracker lost the droplet in " + std::to_string(lost) + " of " +
                             std::to_string(frames) + " frames (at most " +
                             std::to_string(static_cast<int>(bounds::kMaxTrackerLostFraction * 100)) +
                             " % may be lost): damaged frames, or not this rig's view; " + options.out +
                             " has every frame, lost ones marked");
  }
  return TrackOutcome{frames, announced, lost};
}

}  // namespace ferro::app
