#include "ferro/tasks/task_outcome.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ferro/tasks/clearance.hpp"

namespace ferro::tasks {
namespace {

double distanceToPolyline(const Vec2& p, const std::vector<Vec2>& points) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < points.size(); ++i)
    best = std::min(best, segmentDistance(p, p, points[i - 1], points[i]));
  return best;
}

}  // namespace

TaskOutcome::TaskOutcome(const Scene& scene, const TaskGoals& goals, double disturbed_m)
    : goals_(goals), disturbed_m_(disturbed_m) {
  for (const SceneObject& object : scene.objects) ids_.push_back(object.id);
}

void TaskOutcome::observe(double t_s, const ObjectPositions& at, const TaskStep* step, int step_number) {
  const int n = goals_.objectCount();
  const unsigned working = step != nullptr ? step->objects : 0u;
  if (!started_) {
    anchor_ = at;
    started_ = true;
  }
  at_ = at;
  for (int i = 0; i < n; ++i) {
    const std::size_t k = static_cast<size_t>(i);
    if ((working >> i) & 1u) {
      anchor_[k] = at[k];
    } else if ((at[k] - anchor_[k]).norm() > disturbed_m_) {
      disturbed_[k] = true;
    }
  }
  const bool complete = goals_.complete(at);
  if (complete && !complete_) complete_since_s_ = t_s;
  complete_ = complete;

  const bool pushing = step != nullptr && (step->kind == StepKind::kPush || step->kind == StepKind::kSweep);
  if (pushing && step_number != last_step_) {
    PushRecord record;
    record.step = step_number;
    record.kind = step->kind;
    record.object = step->object;
    record.start_s = t_s;
    pushes_.push_back(record);
    push_start_ = at[static_cast<size_t>(step->object)];
    push_moved_ = false;
    push_path_ = step->kind == StepKind::kPush ? step->points : std::vector<Vec2>{};
  }
  last_step_ = step_number;
  if (!pushing) return;
  PushRecord& record = pushes_.back();
  record.end_s = t_s;
  const Vec2& p = at[static_cast<size_t>(step->object)];
  push_moved_ = push_moved_ || (p - push_start_).norm() >= kFirstMoveM;
  if (!push_moved_ || push_path_.empty()) return;
  const double d = distanceToPolyline(p, push_path_);
  ++record.samples;
  record.sum_squares_m2 += d * d;
  record.cross_track_max_m = std::max(record.cross_track_max_m, d);
  record.cross_track_rms_m = std::sqrt(record.sum_squares_m2 / record.samples);
}

double TaskOutcome::timeToComplete() const {
  return complete_ ? complete_since_s_ : std::numeric_limits<double>::quiet_NaN();
}

int TaskOutcome::objectsDone() const {
  int done = 0;
  for (int i = 0; i < goals_.objectCount(); ++i) done += goals_.concerns(i) && goals_.inGoal(i, at_) ? 1 : 0;
  return done;
}

int TaskOutcome::disturbed() const {
  return static_cast<int>(std::count(disturbed_.begin(), disturbed_.begin() + goals_.objectCount(), true));
}

std::vector<ObjectResult> TaskOutcome::objects() const {
  std::vector<ObjectResult> results;
  for (int i = 0; i < goals_.objectCount(); ++i) {
    ObjectResult r;
    r.id = ids_[static_cast<size_t>(i)];
    r.concerned = goals_.concerns(i);
    r.in_goal = r.concerned && goals_.inGoal(i, at_);
    r.final_error_m = goals_.error(i, at_);
    r.disturbed = disturbed_[static_cast<size_t>(i)];
    results.push_back(r);
  }
  return results;
}

}  // namespace ferro::tasks
