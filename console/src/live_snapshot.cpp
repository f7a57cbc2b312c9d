#include "ferro/console/live_snapshot.hpp"

#include <algorithm>

namespace ferro::console {

LiveSnapshot sizedSnapshot(int width_px, int height_px) {
  LiveSnapshot s;
  s.frame.create(height_px, width_px, CV_8UC3);
  s.frame.setTo(cv::Scalar::all(0));
  return s;
}

void fillSnapshot(const hardware::CycleReport& report, const hardware::DriverStatus& link, int task_id,
                  LiveSnapshot& out) {
  out.cycle = report.cycle;
  out.t_s = report.t_s;
  // copyTo reuses the buffer for frames of the size it was made for.
  out.has_frame = report.frame != nullptr && !report.frame->image.empty();
  if (out.has_frame) report.frame->image.copyTo(out.frame);
  out.seen = report.seen;
  out.estimate = report.estimate;
  out.has_truth = report.truth != nullptr;
  if (out.has_truth) out.truth = *report.truth;
  out.commanded = report.command.currents;
  out.sent = report.sent;
  out.status = report.command.status;
  out.fallback = report.command.fallback;
  out.iterations = report.command.iterations;
  out.solve_ms = report.command.solve_ms;
  out.cycle_ms = report.stages.cycle_ms;
  out.overrun = report.overrun;
  out.has_reference = report.reference != nullptr;
  if (out.has_reference) out.reference = report.reference->sample(report.t_s).path.position;
  const std::size_t plan = std::min(report.command.predicted.size(), out.planned.size());
  std::copy_n(report.command.predicted.begin(), plan, out.planned.begin());
  out.planned_count = static_cast<int>(plan);
  const std::size_t ball_plan = std::min(report.command.predicted_ball.size(), out.planned_ball.size());
  std::copy_n(report.command.predicted_ball.begin(), ball_plan, out.planned_ball.begin());
  out.planned_ball_count = static_cast<int>(ball_plan);
  out.phase = report.command.phase;
  out.coil_dead = report.coil_dead;
  out.link = link;
  out.stop = report.stop;
  out.task_id = task_id;
}

}  // namespace ferro::console
