#pragma once
// `ferro sim --snapshot T:FILE.png`: the simulated camera's frame at time T, as a PNG (the
// rendered frames in docs/ were made this way).

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace ferro::app {

struct FrameSnapshot {
  /// The first frame taken at or after this time is written [s].
  double t_s = 0.0;
  std::string path;
};

/// "T:FILE.png" with T a finite number of seconds >= 0. Throws InputError naming the option and
/// what was expected.
FrameSnapshot parseFrameSnapshot(const std::string& text);

/// Throws InputError for a path that is not a .png file that can be written.
void checkFrameSnapshots(const std::vector<FrameSnapshot>& snapshots);

/// Writes each snapshot's frame once, when it comes.
class FrameSnapshots {
 public:
  explicit FrameSnapshots(std::vector<FrameSnapshot> snapshots);

  /// Throws std::runtime_error naming the file when it cannot be written.
  void offer(const cv::Mat& frame, double t_s);
  bool empty() const { return snapshots_.empty(); }

 private:
  std::vector<FrameSnapshot> snapshots_;
  std::vector<bool> written_;
};

}  // namespace ferro::app
