#include "ferro/app/track_video.hpp"

#include <optional>
#include <stdexcept>

#include <fmt/format.h>

#include "ferro/app/input_bounds.hpp"
#include "ferro/app/tracks_csv.hpp"
#include "ferro/estimation/tracker.hpp"
#include "ferro/hardware/video_camera.hpp"
#include "ferro/model/input_error.hpp"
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
      throw InputError(fmt::format("{}: frame {} is {}x{}, expected the rig camera's {}x{} BGR frames", options.video,
                                   frame.index, frame.image.cols, frame.image.rows, rig.camera.width_px,
                                   rig.camera.height_px));
    }
    if (!tracks) tracks.emplace(options.out);
    const estimation::Observation& seen = tracker.track(frame.image, frame.t_s);
    tracks->write(frame.index, seen);
    lost += seen.lost ? 1 : 0;
    ++frames;
  }
  if (frames == 0) throw InputError(options.video + ": the video has no frames");
  const std::int64_t announced = camera.announcedFrameCount();
  const double missing = static_cast<double>(announced - frames);
  if (announced > 0 && missing > bounds::kMaxLostFrameFraction * static_cast<double>(announced)) {
    throw InputError(
        fmt::format("{}: decoded {} of the {} frames its container announces (at most {:.0f} % may be "
                    "lost): the file is cut short or damaged; {} holds the frames decoded",
                    options.video, frames, announced, bounds::kMaxLostFrameFraction * 100, options.out));
  }
  if (static_cast<double>(lost) > bounds::kMaxTrackerLostFraction * static_cast<double>(frames)) {
    throw std::runtime_error(
        fmt::format("{}: the tracker lost the droplet in {} of {} frames (at most {:.0f} % may be "
                    "lost): damaged frames, or not this rig's view; {} has every frame, lost ones marked",
                    options.video, lost, frames, bounds::kMaxTrackerLostFraction * 100, options.out));
  }
  return TrackOutcome{frames, announced, lost};
}

}  // namespace ferro::app
