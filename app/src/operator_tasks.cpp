#include "ferro/app/operator_tasks.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

#include "ferro/app/controllers.hpp"
#include "ferro/app/run_setup.hpp"

namespace ferro::app {
namespace {

using console::BuiltTask;
using console::TaskError;

using console::TaskRequest;

/// A task given now starts this long after the snapshot it was built from: the loop takes it
/// within a cycle or two of the console handing it over.
constexpr double kTaskLeadS = 0.1;
/// The paper's droplet speeds on its circles are 2.1–2.6 mm/s; its ball moved 20 mm in 18 s.
constexpr double kDefaultDropletSpeedMS = 2.5e-3;
constexpr double kDefaultBallSpeedMS = 1.1e-3;
/// A move or a drawn path is done this long after its reference stops: the droplet settles.
constexpr double kSettleS = 0.5;
constexpr double kMmPerM = 1e3;

std::string mmText(const Vec2& p_m) { return fmt::format("({:.1f}, {:.1f}) mm", p_m.x() * kMmPerM, p_m.y() * kMmPerM); }

}  // namespace

std::string OperatorTasks::describe(const Scenario& scenario) {
  return taskKindName(scenario) + " of " + scenario.name;
}

void OperatorTasks::requireReachable(const Vec2& p_m, const std::string& what) const {
  const UsableArea area = scenario_.rig.usableArea();
  if (!area.contains(p_m)) {
    throw TaskError(
        fmt::format("{}: {} is outside the usable dish or the camera's view ({})", what, mmText(p_m), area.text()));
  }
}

BuiltTask OperatorTasks::buildTrack(Scenario task, double start_s, const std::string& description) const {
  task.task = app::TaskKind::kTrack;
  task.has_ball = false;
  BuiltTask built;
  built.controller = makeControllerOn(map_, controller_, task, settings_);
  built.reference = std::make_shared<const control::Reference>(task.path, task.deformation);
  built.path_from_s = start_s;
  built.path_to_s = task.path->duration();
  built.done_at_s = task.path->duration() + kSettleS;
  built.description = description;
  return built;
}

BuiltTask OperatorTasks::buildTransport(Scenario task, const std::string& description) const {
  task.task = app::TaskKind::kTransport;
  task.has_ball = true;
  BuiltTask built;
  built.controller = makeControllerOn(map_, controller_, task, settings_);
  built.ball_path = task.path;
  built.goal_m = task.path->atArcLength(task.path->length()).position;
  built.done_tolerance_m = settings_.transport.approach.done_tolerance_m;
  built.description = description;
  return built;
}

BuiltTask OperatorTasks::build(const TaskRequest& request, const console::LiveSnapshot& now) {
  if (now.estimate.lost) throw TaskError("the droplet is not in view: no task can start from where it is");
  const Vec2 droplet = now.estimate.droplet_position;
  const double start_s = now.t_s + kTaskLeadS;
  // The request's σ is bounded where it was parsed without a rig; the rig's own cap, as a
  // scenario file's deformation.sigma is held to it.
  const double sigma_max = scenario_.rig.deformation.sigma_max;
  if (request.deformation.mode != control::DeformationMode::kNone && !(request.deformation.sigma < sigma_max)) {
    throw TaskError(fmt::format("deformation.sigma: expected less than the rig's deformation.sigma_max {:g}, got {:g}",
                                sigma_max, request.deformation.sigma));
  }
  Scenario task = scenario_;
  task.deformation = request.deformation;
  const double speed = request.speed_m_s > 0.0 ? request.speed_m_s : kDefaultDropletSpeedMS;
  try {
    switch (request.kind) {
      case console::TaskKind::kHold: {
        task.path = control::makeStationary(droplet);
        BuiltTask built = buildTrack(std::move(task), start_s, "hold at " + mmText(droplet));
        built.done_at_s = start_s;
        return built;
      }
      case console::TaskKind::kMove: {
        requireReachable(request.to_m, "to");
        if ((request.to_m - droplet).norm() < 1e-6) throw TaskError("to: the droplet is there already");
        task.path = control::delayPath(control::makeLine(droplet, request.to_m, speed), start_s);
        return buildTrack(std::move(task), start_s, "move to " + mmText(request.to_m));
      }
      case console::TaskKind::kTrack: {
        std::vector<Vec2> points{droplet};
        for (std::size_t i = 0; i < request.points_m.size(); ++i) {
          requireReachable(request.points_m[i], fmt::format("points[{}]", i));
          points.push_back(request.points_m[i]);
        }
        task.path = control::delayPath(control::makePolyline(points, speed, request.closed), start_s);
        return buildTrack(std::move(task), start_s,
                          fmt::format("track a drawn path of {} points", request.points_m.size()));
      }
      case console::TaskKind::kTransport: {
        if (!now.estimate.has_ball) throw TaskError("ball: no ball is tracked");
        if (request.ball != 0) {
          throw TaskError(fmt::format("ball: there is no ball {} (1 is tracked: ball 0)", request.ball));
        }
        requireReachable(request.to_m, "to");
        const Vec2 ball = now.estimate.ball_position;
        if ((request.to_m - ball).norm() < 1e-6) throw TaskError("to: the ball is there already");
        task.path =
            control::makeLine(ball, request.to_m, request.speed_m_s > 0.0 ? request.speed_m_s : kDefaultBallSpeedMS);
        task.initial_ball = ball;
        return buildTransport(std::move(task), "push ball 0 from " + mmText(ball) + " to " + mmText(request.to_m));
      }
      case console::TaskKind::kScenario: {
        nlohmann::json doc = {{"name", "operator-task"},
                              {"rig", scenario_.rig_source},
                              {"duration_s", scenario_.duration_s},
                              {"task", request.scenario_task},
                              {"initial", {{"droplet_mm", {droplet.x() * kMmPerM, droplet.y() * kMmPerM}}}}};
        if (request.scenario_task.value("kind", "") == "transport" && now.estimate.has_ball) {
          doc["initial"]["ball_mm"] = {now.estimate.ball_position.x() * kMmPerM,
                                       now.estimate.ball_position.y() * kMmPerM};
        }
        Scenario parsed;
        try {
          parsed = parseScenario(doc.dump(), "the task posted");
        } catch (const std::exception& e) {
          throw TaskError(e.what());
        }
        task.deformation = parsed.deformation;
        if (parsed.task == app::TaskKind::kTransport) {
          task.path = parsed.path;
          return buildTransport(std::move(task), "a transport in the scenario's form");
        }
        task.path = control::delayPath(parsed.path, start_s);
        return buildTrack(std::move(task), start_s, "a track in the scenario's form");
      }
    }
  } catch (const std::invalid_argument& e) {
    throw TaskError(e.what());
  }
  throw TaskError("unknown task");
}

}  // namespace ferro::app
