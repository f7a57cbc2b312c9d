#include "ferro/app/frame_snapshots.hpp"

#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>

#include "ferro/app/output_paths.hpp"
#include "ferro/model/input_error.hpp"

namespace ferro::app {

FrameSnapshot parseFrameSnapshot(const std::string& text, bool overlay) {
  const std::size_t colon = text.find(':');
  const std::string shown = text.substr(0, 80);
  FrameSnapshot snapshot;
  snapshot.overlay = overlay;
  std::size_t used = 0;
  bool parsed = false;
  if (colon != std::string::npos && colon > 0) {
    try {
      snapshot.t_s = std::stod(text.substr(0, colon), &used);
      parsed = used == colon;
    } catch (const std::exception&) {
      parsed = false;
    }
  }
  if (!parsed || !std::isfinite(snapshot.t_s) || snapshot.t_s < 0.0 || colon + 1 >= text.size()) {
    throw InputError(
        fmt::format("{}: expected SECONDS:FILE.png with SECONDS >= 0, got '{}'", snapshot.option(), shown));
  }
  snapshot.path = text.substr(colon + 1);
  return snapshot;
}

void checkFrameSnapshots(const std::vector<FrameSnapshot>& snapshots) {
  for (const FrameSnapshot& s : snapshots) {
    if (std::filesystem::path(s.path).extension() != ".png") {
      throw InputError(fmt::format("{}: {} writes PNG images; give the file a .png name", s.path, s.option()));
    }
    requireWritableFile(s.path, s.option());
  }
}

FrameSnapshots::FrameSnapshots(std::vector<FrameSnapshot> snapshots)
    : snapshots_(std::move(snapshots)), written_(snapshots_.size(), false) {}

bool FrameSnapshots::dueAt(std::size_t i, double t_s, bool overlay) const {
  // A frame stamped a hair before the time asked for (the clock's rounding) is that frame.
  constexpr double kTimeTolerance = 1e-9;
  return !written_[i] && snapshots_[i].overlay == overlay && t_s >= snapshots_[i].t_s - kTimeTolerance;
}

bool FrameSnapshots::due(double t_s, bool overlay) const {
  for (std::size_t i = 0; i < snapshots_.size(); ++i) {
    if (dueAt(i, t_s, overlay)) return true;
  }
  return false;
}

void FrameSnapshots::offer(const cv::Mat& frame, double t_s, bool overlay) {
  for (std::size_t i = 0; i < snapshots_.size(); ++i) {
    if (!dueAt(i, t_s, overlay)) continue;
    if (!cv::imwrite(snapshots_[i].path, frame)) {
      throw std::runtime_error(fmt::format("{}: cannot write the snapshot", snapshots_[i].path));
    }
    written_[i] = true;
  }
}

bool FrameSnapshots::wantsOverlay() const {
  for (const FrameSnapshot& s : snapshots_) {
    if (s.overlay) return true;
  }
  return false;
}

}  // namespace ferro::app
