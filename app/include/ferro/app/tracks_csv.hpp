#pragma once
// TRACKS.csv (design §8): one row per frame of what the tracker saw, written by `ferro track`
// and, for the frames of a run with the camera in the loop, by `ferro sim` as DIR/tracks.csv.
// Droplet columns are empty when it was lost, ball columns when no ball was seen.

#include <cstdint>
#include <cstdio>
#include <string>

#include "ferro/estimation/observation.hpp"

namespace ferro::app {

class TracksCsv {
 public:
  /// Opens (truncates) the file and writes the header; throws std::runtime_error on failure.
  explicit TracksCsv(const std::string& path);
  ~TracksCsv();
  TracksCsv(const TracksCsv&) = delete;
  TracksCsv& operator=(const TracksCsv&) = delete;

  /// Writes and flushes one row.
  void write(std::int64_t frame, const estimation::Observation& observation);

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
};

}  // namespace ferro::app
