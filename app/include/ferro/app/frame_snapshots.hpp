#pragma once
// `ferro sim --snapshot T:FILE.png`: the simulated camera's frame at time T, as a PNG (the
// rendered frames in docs/ were made this way); `--overlay-snapshot T:FILE.png` the same frame
// annotated as --overlay draws it (the sort's frame sequence in docs/tasks.md).

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace ferro::app {

struct FrameSnapshot {
  /// The first frame taken at or after this time is written [s].
  double t_s = 0.0;
  std::string path;
  /// The annotated frame (tracked pose, reference, plans, goals), not the camera's own.
  bool overlay = false;
  /// The command-line option that asks for it.
  const char* option() const { return overlay ? "--overlay-snapshot" : "--snapshot"; }
};

/// "T:FILE.png" with T a finite number of seconds >= 0. Throws InputError naming the option and
/// what was expected.
FrameSnapshot parseFrameSnapshot(const std::string& text, bool overlay = false);

/// Throws InputError for a path that is not a .png file that can be written.
void checkFrameSnapshots(const std::vector<FrameSnapshot>& snapshots);

/// Writes each snapshot's frame once, when it comes.
class FrameSnapshots {
 public:
  explicit FrameSnapshots(std::vector<FrameSnapshot> snapshots);

  /// `frame` is the camera's (overlay false) or the annotated one (overlay true), for the
  /// snapshots of that kind. Throws std::runtime_error naming the file when it cannot be written.
  void offer(const cv::Mat& frame, double t_s, bool overlay);
  bool empty() const { return snapshots_.empty(); }
  /// Some snapshot is of the annotated frame.
  bool wantsOverlay() const;
  /// A snapshot of that kind not yet written is due at t_s: offer() would write it.
  bool due(double t_s, bool overlay) const;

 private:
  bool dueAt(std::size_t i, double t_s, bool overlay) const;

  std::vector<FrameSnapshot> snapshots_;
  std::vector<bool> written_;
};

}  // namespace ferro::app
