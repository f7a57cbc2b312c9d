#include "ferro/app/run_recorder.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <fmt/format.h>

#include "ferro/app/output_paths.hpp"
#include "ferro/model/deformation.hpp"

namespace ferro::app {
namespace {

double axisAngle(const Vec2& axis) { return std::atan2(axis.y(), axis.x()); }

/// The log's path, once its directory exists.
std::string logPath(const std::string& out_dir) {
  prepareOutputDir(out_dir, "--out");
  return (std::filesystem::path(out_dir) / "log.csv").string();
}

RunInfo runInfo(const Scenario& scenario, const std::string& controller, long cycles) {
  RunInfo info;
  info.scenario = scenario.name;
  info.controller = controller;
  info.seed = scenario.plant.seed;
  info.duration_s = static_cast<double>(cycles) * scenario.rig.cycle_s;
  info.cycle_s = scenario.rig.cycle_s;
  info.has_angle_reference = scenario.deformation.mode != control::DeformationMode::kNone;
  info.transport = scenario.task == TaskKind::kTransport;
  return info;
}

}  // namespace

void RunRecorder::writeSummary(const nlohmann::json& summary, const hardware::RigLoopResult& result) const {
  // Written whole to a temporary file and renamed over summary.json: a summary that exists is
  // complete, and a failed write never leaves a truncated one behind.
  const std::filesystem::path path = std::filesystem::path(out_dir_) / "summary.json";
  const std::filesystem::path partial = std::filesystem::path(out_dir_) / "summary.json.partial";
  std::string problem;
  {
    std::ofstream out(partial);
    // Text in a summary has been checked when read; replacing what is not UTF-8 still beats
    // throwing away a whole run's result.
    out << summary.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    out.flush();
    if (!out) problem = partial.string() + ": cannot write the summary: " + std::strerror(errno);
  }
  std::error_code error;
  if (problem.empty()) {
    std::filesystem::rename(partial, path, error);
    if (error) problem = path.string() + ": cannot write the summary: " + error.message();
  }
  if (problem.empty()) return;
  std::filesystem::remove(partial, error);
  // When the run itself stopped on a write error, that one came first and is the cause.
  if (result.reason == hardware::StopReason::kError) problem = result.message + "; then " + problem;
  throw std::runtime_error(problem);
}

namespace {

std::vector<std::string> objectIds(const Scenario& scenario) {
  std::vector<std::string> ids;
  for (const SceneObject& object : scenario.scene.objects) ids.push_back(object.id);
  return ids;
}

/// Any speed: the overlay samples a step's way over its whole duration [m/s].
constexpr double kOverlayPathSpeedMS = 1e-3;

}  // namespace

RunRecorder::RunRecorder(const Scenario& scenario, const std::string& controller, long cycles,
                         const RecorderOptions& options)
    : scenario_(scenario),
      reference_(scenario.reference()),
      out_dir_(options.out_dir),
      dry_run_(options.dry_run),
      log_(logPath(options.out_dir), objectIds(scenario)),
      // One more than planned: a run stopped early reports its stop as a last cycle.
      metrics_(runInfo(scenario, controller, cycles), static_cast<int>(cycles) + 1),
      snapshots_(options.snapshots) {
  for (auto* v : {&timings_.cycle_ms, &timings_.rest_ms}) v->reserve(static_cast<std::size_t>(cycles) + 1);
  timings_.solves.reserve(static_cast<std::size_t>(cycles) + 1);
  if (scenario.task == TaskKind::kTransport) ball_.emplace(scenario.path);
  if (scenario.task == TaskKind::kManipulate) {
    goals_.emplace(scenario.scene, scenario.manipulation);
    outcome_.emplace(scenario.scene, *goals_);
  }
  if (!options.camera) return;
  const Rig& rig = scenario.rig;
  const std::string tracks_path = (std::filesystem::path(out_dir_) / "tracks.csv").string();
  tracks_.emplace(tracks_path);
  const cv::Size size(rig.camera.width_px, rig.camera.height_px);
  try {
    if (!options.video_path.empty()) video_.emplace(options.video_path, rig.camera.fps, size);
    if (!options.overlay_path.empty()) overlay_video_.emplace(options.overlay_path, rig.camera.fps, size);
    if (overlay_video_ || snapshots_.wantsOverlay()) {
      overlay_.emplace(rig, reference_, scenario.duration_s, static_cast<int>(cycles));
      if (scenario.task == TaskKind::kManipulate) showTask(*overlay_);
    }
  } catch (...) {
    // A run that cannot start leaves no header-only files that look like one that did.
    std::error_code ignored;
    if (video_) {
      video_.reset();
      std::filesystem::remove(options.video_path, ignored);
    }
    std::filesystem::remove(std::filesystem::path(out_dir_) / "log.csv", ignored);
    std::filesystem::remove(tracks_path, ignored);
    throw;
  }
}

void RunRecorder::onCycle(const hardware::CycleReport& report) {
  const double t = report.t_s;
  // The controller's own reference when it has one: an operator's task replaces the file's.
  const control::Reference& followed = report.reference != nullptr ? *report.reference : reference_;
  const control::ReferenceSample ref = followed.sample(t);
  const estimation::Observation& seen = report.seen;
  if (report.frame != nullptr) {
    if (tracks_) tracks_->write(report.frame->index, seen);
    if (video_) video_->write(report.frame->image);
    snapshots_.offer(report.frame->image, report.frame->t_s, false);
    if (overlay_) {
      if (task_ != nullptr && task_->stepsStarted() != overlay_step_) {
        overlay_step_ = task_->stepsStarted();
        const tasks::TaskStep* step = task_->currentStep();
        if (step == nullptr) {
          overlay_->setPath(nullptr, 0.0, 0.0);
        } else {
          // The step's way, drawn as the path (a route or sweep the droplet's, a push the object's).
          const control::Reference way(control::makePolyline(step->points, kOverlayPathSpeedMS, false),
                                       control::DeformationSpec());
          overlay_->setPath(&way, 0.0, way.path().duration());
        }
      }
      // Drawn only for a frame that is written; the others only extend the trail.
      if (overlay_video_ || snapshots_.due(report.frame->t_s, true)) {
        overlay_->draw(report.frame->image, seen, ref,
                       {report.command.predicted.data(), report.command.predicted.size()},
                       {report.command.predicted_ball.data(), report.command.predicted_ball.size()}, t, annotated_);
        if (overlay_video_) overlay_video_->write(annotated_);
        snapshots_.offer(annotated_, report.frame->t_s, true);
      } else {
        overlay_->follow(seen);
      }
    }
  }

  CycleRecord& r = record_;
  // When the droplet was where it was: now on the simulated rig, when the frame was taken on
  // the real one.
  double truth_t = t;
  if (report.truth != nullptr) {
    const PlantState& s = *report.truth;
    r.has_droplet = true;
    r.droplet = s.droplet_position;
    r.droplet_angle_rad = axisAngle(s.droplet_axis);
    r.droplet_sigma = s.droplet_sigma;
    r.has_ball = s.has_ball;
    r.ball = s.ball_position;
    for (int i = 0; i < s.object_count; ++i) {
      const std::size_t k = static_cast<std::size_t>(i);
      r.has_object[k] = true;
      r.objects[k] = s.objects[k].position;
    }
  } else {
    truth_t = seen.t_s;
    r.has_droplet = !seen.lost;
    r.droplet = seen.droplet_position;
    r.droplet_angle_rad = axisAngle(seen.droplet_axis);
    r.droplet_sigma = seen.droplet_sigma;
    r.has_ball = seen.ball_found;
    r.ball = seen.ball_position;
    for (int i = 0; i < seen.object_count; ++i) {
      const std::size_t k = static_cast<std::size_t>(i);
      r.has_object[k] = seen.objects[k].found;
      r.objects[k] = seen.objects[k].position;
    }
  }
  for (int i = 0; i < report.estimate.object_count; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    r.has_object_estimate[k] = report.estimate.objects[k].tracked;
    r.object_estimates[k] = report.estimate.objects[k].position;
  }
  r.t_s = t;
  r.estimate = report.estimate.droplet_position;
  r.mobility_gain = report.estimate.mobility_gain;
  r.drag_gain = report.estimate.drag_gain;
  r.coil_gains = report.estimate.coil_gains;
  r.reference = ref.path.position;
  r.currents = report.sent;
  r.commanded = report.command.currents;
  r.power_w = scenario_.rig.coils.resistance_ohm * report.sent.squaredNorm();
  r.solve_ms = report.command.solve_ms;
  r.status = control::toString(report.command.status);
  r.iterations = report.command.iterations;
  r.trial_points = report.command.trial_points;
  r.regularized = report.command.regularized;
  r.virtual_ms = report.command.virtual_ms;
  r.has_ref_angle = ref.has_deformation;
  r.ref_angle_deg = axisAngle(ref.axis) * 180.0 / M_PI;
  r.grab_ms = report.stages.grab_ms;
  r.track_ms = report.stages.track_ms;
  r.estimate_ms = report.stages.estimate_ms;
  r.send_ms = report.stages.send_ms;
  r.cycle_ms = report.stages.cycle_ms;
  r.overrun = report.overrun;
  r.lost = seen.lost;
  r.stop = hardware::toString(report.stop);
  log_.write(r);

  metrics_.addCycle(report.sent, r.power_w, report.command.solve_ms, report.stages.cycle_ms, report.command.fallback,
                    report.overrun, report.used.lost);
  metrics_.addStages(report.stages);
  timings_.cycle_ms.push_back(r.cycle_ms);
  if (report.command.status != control::SolveStatus::kSafeStop &&
      report.command.status != control::SolveStatus::kBraking) {
    timings_.solves.push_back({r.solve_ms, r.iterations, r.trial_points, r.regularized, r.virtual_ms});
    timings_.rest_ms.push_back(r.cycle_ms - r.solve_ms);
  }
  // A transport or manipulation task has no reference for the droplet: the objects' errors count.
  if (!ball_ && !outcome_ && r.has_droplet && truth_t >= scenario_.settle_s) {
    const control::ReferenceSample at_truth = report.truth != nullptr ? ref : followed.sample(truth_t);
    metrics_.addDropletError(r.droplet - at_truth.path.position);
    if (at_truth.has_deformation) {
      const double angle_error = axialAngleDifference(r.droplet_angle_rad, axisAngle(at_truth.axis));
      metrics_.addAngleError(angle_error);
      const bool sigma_outside =
          at_truth.sigma_tolerance > 0.0 && std::abs(r.droplet_sigma - at_truth.sigma) > at_truth.sigma_tolerance;
      metrics_.addToleranceCheck(std::abs(angle_error) > at_truth.tolerance_rad || sigma_outside);
    }
  }
  if (ball_ && r.has_ball && ball_->observe(truth_t, r.ball)) metrics_.addBallError(ball_->crossTrack());
  if (outcome_) {
    tasks::ObjectPositions at{};
    std::copy(r.objects.begin(), r.objects.end(), at.begin());
    outcome_->observe(truth_t, at, task_ != nullptr ? task_->currentStep() : nullptr,
                      task_ != nullptr ? task_->stepsStarted() : 0);
  }
}

void RunRecorder::showTask(console::Overlay& overlay) const {
  overlay.setScene(scenario_.scene);
  std::vector<console::Overlay::Circle> goals;
  const tasks::ManipulationTask& task = scenario_.manipulation;
  for (const tasks::SortGoal& goal : task.goals) goals.push_back({goal.region.center, goal.region.radius_m});
  for (const tasks::ArrangeTarget& target : task.targets) {
    goals.push_back({target.to, scenario_.scene.objects[static_cast<size_t>(target.object)].diameter_m / 2.0});
  }
  overlay.setGoals(std::move(goals));
}

void RunRecorder::addTaskOutcome(nlohmann::json& summary) const {
  const tasks::TaskOutcome& outcome = *outcome_;
  const auto orNull = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  summary["task"] = tasks::toString(scenario_.manipulation.kind);
  summary["completed"] = outcome.completed();
  summary["time_to_complete_s"] = orNull(outcome.timeToComplete());
  summary["objects_total"] = outcome.objectsTotal();
  summary["objects_done"] = outcome.objectsDone();
  summary["disturbed"] = outcome.disturbed();
  nlohmann::json objects = nlohmann::json::array();
  for (const tasks::ObjectResult& o : outcome.objects()) {
    objects.push_back({{"id", o.id},
                       {"concerned", o.concerned},
                       {"in_goal", o.in_goal},
                       {"final_error_mm", o.final_error_m * 1e3},
                       {"disturbed", o.disturbed}});
  }
  summary["objects"] = objects;
  nlohmann::json pushes = nlohmann::json::array();
  for (const tasks::PushRecord& p : outcome.pushes()) {
    const bool measured = p.samples > 0;
    pushes.push_back({{"step", p.step},
                      {"kind", tasks::toString(p.kind)},
                      {"object", scenario_.scene.objects[static_cast<size_t>(p.object)].id},
                      {"start_s", p.start_s},
                      {"end_s", p.end_s},
                      {"cross_track_rms_mm", measured ? nlohmann::json(p.cross_track_rms_m * 1e3) : nlohmann::json()},
                      {"cross_track_max_mm", measured ? nlohmann::json(p.cross_track_max_m * 1e3) : nlohmann::json()}});
  }
  summary["pushes"] = pushes;
  nlohmann::json ends = nlohmann::json::array();
  if (task_ != nullptr) {
    for (const tasks::TaskController::EndedStep& e : task_->endedSteps()) {
      ends.push_back(
          {{"step", e.number},
           {"kind", tasks::toString(e.kind)},
           {"object", e.object >= 0 ? nlohmann::json(scenario_.scene.objects[static_cast<size_t>(e.object)].id)
                                    : nlohmann::json()},
           {"end_s", e.end_s},
           {"how", tasks::toString(e.how)}});
    }
  }
  summary["step_ends"] = ends;
  summary["steps"] = task_ != nullptr ? task_->stepsStarted() : 0;
  summary["task_status"] = task_ != nullptr ? tasks::toString(task_->status()) : "unwatched";
  summary["task_failure"] = task_ != nullptr ? task_->failure() : "";
}

nlohmann::json RunRecorder::finish(const hardware::RigLoopResult& result, const nlohmann::json& budget,
                                   const nlohmann::json& provenance) {
  if (ball_) metrics_.setBallOutcome(ball_->progress(), ball_->completed(), ball_->timeToComplete(), ball_->speed());
  nlohmann::json summary = metrics_.summary();
  const double first_push = ball_ ? ball_->firstPushTime() : std::nan("");
  summary["ball_first_push_s"] = std::isfinite(first_push) ? nlohmann::json(first_push) : nlohmann::json(nullptr);
  summary["stop"] = hardware::toString(result.reason);
  summary["stop_message"] = result.message;
  if (ball_ && result.reason == hardware::StopReason::kCompleted && !ball_->completed()) {
    summary["stop"] = kIncompleteStop;
    summary["stop_message"] = fmt::format("{}; the ball reached {:.0f} % of its path and was not delivered",
                                          result.message, 100.0 * ball_->progress());
  }
  if (outcome_) {
    addTaskOutcome(summary);
    if (result.reason == hardware::StopReason::kCompleted && !outcome_->completed()) {
      summary["stop"] = kIncompleteStop;
      summary["stop_message"] = fmt::format(
          "{}; {} of {} objects in their goals{}", result.message, outcome_->objectsDone(), outcome_->objectsTotal(),
          task_ != nullptr && !task_->failure().empty() ? ": " + task_->failure() : std::string());
    }
  }
  summary["skipped_cycles"] = result.skipped_cycles;
  summary["late_frames"] = result.late_frames;
  summary["dropped_frames"] = result.dropped_frames;
  // Coils numbered from 1, as in the scenario files and the paper.
  nlohmann::json dead = nlohmann::json::array();
  for (int c = 0; c < kNumCoils; ++c) {
    const double at = result.coil_dead_at_s[static_cast<size_t>(c)];
    if (at >= 0.0) dead.push_back({{"coil", c + 1}, {"found_at_s", at}});
  }
  summary["dead_coils"] = dead;
  const hardware::DriverStatus& link = result.driver;
  summary["link"] = {{"commands", link.commands},
                     {"replies", link.replies},
                     {"missing_replies", link.missing_replies},
                     {"late_replies", link.late_replies},
                     {"corrupt_replies", link.corrupt_replies},
                     {"fault", hardware::toString(link.fault)}};
  summary["dry_run"] = dry_run_;
  summary["budget"] = budget;
  summary["provenance"] = provenance;
  writeSummary(summary, result);
  return summary;
}

}  // namespace ferro::app
