#include "ferro/app/track_video.hpp"

#include <optional>
#include <stdexcept>

#include "ferro/app/input_bounds.hpp"
#include "ferro/app/tracks_csv.hpp"
#include "ferro/estimation/tracker.hpp"
#include "ferro/hardware/video_camera.hpp"
#include "ferro/model/rig.hpp"

namespace ferro::app {

std::int64_t trackVideo(const TrackOptions& options) {
  const Rig rig = loadRig(options.rig);
  hardware::VideoCamera camera(options.video, rig.camera.fps);
  estimation::Tracker tracker(rig);
  hardware::Frame frame;
  std::optional<TracksCsv> tracks;
  std::int64_t frames = 0;
  while (camera.grab(frame)) {
    if (frame.image.type() != CV_8UC3 || frame.image.cols != rig.camera.width_px ||
        frame.image.rows != rig.camera.height_px) {
      throw std::invalid_argument(options.video + ": frame " + std::to_string(frame.index) + " is " +
                                  std::to_string(frame.image.cols) + "x" + std::to_string(frame.image.rows) +
                                  ", expected the rig camera's " + std::to_string(rig.camera.width_px) + "x" +
                                  std::to_string(rig.camera.height_px) + " BGR frames");
    }
    if (!tracks) tracks.emplace(options.out);
    tracks->write(frame.index, tracker.track(frame.image, frame.t_s));
    ++frames;
  }
  if (frames == 0) throw std::invalid_argument(options.video + ": the video has no frames");
  const std::int64_t announced = camera.announcedFrameCount();
  const double lost = static_cast<double>(announced - frames);
  if (announced > 0 && lost > bounds::kMaxLostFrameFraction * static_cast<double>(announced)) {
    throw std::invalid_argument(options.video + ": decoded " + std::to_string(frames) + " of the " +
                                std::to_string(announced) + " frames its container announces (at most " +
                                std::to_string(static_cast<int>(bounds::kMaxLostFrameFraction * 100)) +
                                " % may be lost): the file is cut short or damaged; " + options.out +
                                " holds the frames decoded");
  }
  return frames;
}

}  // namespace ferro::app
