#pragma once
// What a run leaves behind (design §8), for `ferro sim` and `ferro rig` alike: the rig loop's
// observer that writes DIR/log.csv every cycle, DIR/tracks.csv and the videos when frames
// come, and collects the metrics for DIR/summary.json, written when the loop has ended.
//
// Errors are measured on the plant's true state on the simulated rig; on the real rig there is
// none, and the camera's view stands in for it (compared with the reference at the frame's
// time).

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "ferro/app/ball_outcome.hpp"
#include "ferro/app/frame_snapshots.hpp"
#include "ferro/console/overlay.hpp"
#include "ferro/app/run_log.hpp"
#include "ferro/app/run_metrics.hpp"
#include "ferro/app/run_timings.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/app/tracks_csv.hpp"
#include "ferro/hardware/rig_loop.hpp"
#include "ferro/hardware/video_recorder.hpp"
#include "ferro/control/reference.hpp"
#include "ferro/tasks/task_controller.hpp"
#include "ferro/tasks/task_goals.hpp"
#include "ferro/tasks/task_outcome.hpp"

namespace ferro::app {

/// summary.json's `stop` of a task that ran its whole time without being done.
inline constexpr const char* kIncompleteStop = "incomplete";

struct RecorderOptions {
  /// Created when missing.
  std::string out_dir;
  /// Frames come: write tracks.csv.
  bool camera = true;
  /// Raw frames and the annotated overlay (.avi or .mkv); empty for none.
  std::string video_path;
  std::string overlay_path;
  /// The driver was sent zero currents (`ferro rig --dry-run`): summary.json's `dry_run`.
  bool dry_run = false;
  /// Single frames as PNG images.
  std::vector<FrameSnapshot> snapshots;
};

class RunRecorder final : public hardware::CycleObserver {
 public:
  /// Creates the directory and the files; `scenario` must outlive the recorder. Throws
  /// InputError for an output folder that cannot be written, std::runtime_error
  /// when a file cannot be created (then none is left behind).
  RunRecorder(const Scenario& scenario, const std::string& controller, long cycles, const RecorderOptions& options);

  void onCycle(const hardware::CycleReport& report) override;
  /// Writes summary.json: the metrics, how the loop ended (`stop`, `stop_message`,
  /// `skipped_cycles`, `late_frames`, `dropped_frames`, `dead_coils`, `link`), `dry_run`, and the `budget`
  /// and `provenance` given, atomically: it exists complete or not at all. A transport whose
  /// ball did not reach the end of its path by the run's end has not completed: its stop is
  /// `incomplete`. Returns the summary; throws std::runtime_error naming the first write that
  /// failed (the log's, when that is what stopped the run).
  nlohmann::json finish(const hardware::RigLoopResult& result, const nlohmann::json& budget,
                        const nlohmann::json& provenance);

  /// The task layer's controller whose steps tell which objects are being worked on (a
  /// manipulation task's outcome counts the others as disturbed when they move); it must
  /// outlive the recorder's cycles. Without one, every object counts as not worked on.
  void watchTask(const tasks::TaskController* task) { task_ = task; }

  /// Every cycle's timing so far (the bench's samples).
  const RunTimings& timings() const { return timings_; }

 private:
  void writeSummary(const nlohmann::json& summary, const hardware::RigLoopResult& result) const;
  /// A manipulation task's goals and objects on the overlay.
  void showTask(console::Overlay& overlay) const;
  /// A manipulation task's metrics (docs/tasks.md) into summary.json.
  void addTaskOutcome(nlohmann::json& summary) const;

  const Scenario& scenario_;
  control::Reference reference_;
  std::string out_dir_;
  bool dry_run_;
  RunLog log_;
  RunMetrics metrics_;
  RunTimings timings_;
  std::optional<TracksCsv> tracks_;
  std::optional<hardware::VideoRecorder> video_;
  std::optional<hardware::VideoRecorder> overlay_video_;
  std::optional<console::Overlay> overlay_;
  FrameSnapshots snapshots_;
  /// Transport tasks only.
  std::optional<BallOutcome> ball_;
  /// Manipulation tasks only: the task's goals, judged as the task layer judges them.
  std::optional<tasks::TaskGoals> goals_;
  std::optional<tasks::TaskOutcome> outcome_;
  const tasks::TaskController* task_ = nullptr;
  /// The step whose way the overlay shows.
  int overlay_step_ = -1;
  cv::Mat annotated_;
  CycleRecord record_;
};

}  // namespace ferro::app
