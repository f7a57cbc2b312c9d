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

/// Tracks every frame and writes TRACKS.csv; returns the number of frames. Throws ConfigError
/// for a bad rig and std::invalid_argument for a video that cannot be opened or whose frames
/// are not the rig camera's size; in both cases before anything is written.
std::int64_t trackVideo(const TrackOptions& options);

}  // namespace ferro::app
