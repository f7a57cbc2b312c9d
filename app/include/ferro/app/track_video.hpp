#pragma once
// `ferro track VIDEO --out TRACKS.csv [--rig RIG]`: the tracker over a recorded video.

#include <cstdint>
#include <string>

namespace ferro::app {

struct TrackOptions {
  /// Anything cv::VideoCapture opens: a file, a device number, a pipeline.
  std::string video;
  std::string out;
  /// Built-in rig name or rig file: the camera model and the expected blob sizes.
  std::string rig = "paper";
};

struct TrackOutcome {
  std::int64_t frames = 0;
  /// The container's frame count; 0 when it does not say.
  std::int64_t announced = 0;
  /// Frames in which the tracker did not find the droplet.
  std::int64_t lost = 0;
};

/// Tracks every frame and writes TRACKS.csv. Throws ConfigError for a bad rig and
/// InputError for a video that cannot be opened or whose frames are not the rig
/// camera's size (before anything is written), or that decodes to fewer frames than its
/// container announces (bounds::kMaxLostFrameFraction); std::runtime_error when the tracker
/// lost the droplet in more than bounds::kMaxTrackerLostFraction of the frames. TRACKS.csv
/// then holds what was tracked.
TrackOutcome trackVideo(const TrackOptions& options);

}  // namespace ferro::app
