#include "ferro/app/console_session.hpp"

#include <filesystem>

#include <fmt/format.h>

namespace ferro::app {
namespace {

/// Frames a recording may fall behind by before the loop drops them: 0.64 s at 50 fps.
constexpr std::size_t kRecordingSlots = 32;
constexpr double kMsPerS = 1e3;

console::RunInfo runInfo(const Scenario& scenario, const ControllerSettings& settings, const std::string& controller) {
  console::RunInfo info;
  info.scenario = scenario.name;
  info.controller = controller;
  info.duration_s = scenario.duration_s;
  info.cycle_s = scenario.rig.cycle_s;
  const bool transport = scenario.task == TaskKind::kTransport;
  // A manipulation task's longest solves are its pushes'.
  const bool pushes = scenario.task != TaskKind::kTrack;
  info.budget_ms = controller == "nmpc"
                       ? (pushes ? settings.transport.nmpc.time_budget_s : settings.nmpc.time_budget_s) * kMsPerS
                       : 0.0;
  info.task_kind = taskKindName(scenario);
  info.task_description = OperatorTasks::describe(scenario);
  if (transport) {
    info.ball_path = scenario.path;
  } else {
    info.reference = std::make_shared<const control::Reference>(scenario.reference());
  }
  return info;
}

}  // namespace

ConsoleSession::ConsoleSession(const Scenario& scenario, const ControllerSettings& settings,
                               const std::string& controller_name, const FieldMap& map,
                               std::unique_ptr<control::Controller> controller, const ConsoleOptions& options,
                               const std::string& out_dir, const hardware::CoilDriver& driver,
                               hardware::CycleObserver& recorder, const hardware::StopRequest* signal)
    : factory_(scenario, settings, controller_name, map),
      either_(signal, &operator_stop_),
      live_(console::sizedSnapshot(scenario.rig.camera.width_px, scenario.rig.camera.height_px)),
      recording_(kRecordingSlots, scenario.rig.camera.width_px, scenario.rig.camera.height_px) {
  tasks_ = std::make_unique<console::TaskSwitch>(std::move(controller), inbox_, outbox_);
  publisher_ = std::make_unique<console::LivePublisher>(recorder, live_, driver, *tasks_, recording_);
  console::ConsoleSettings server_settings = options.settings;
  if (server_settings.record_dir.empty())
    server_settings.record_dir = (std::filesystem::path(out_dir) / "recording").string();
  server_ = std::make_unique<console::ConsoleServer>(scenario.rig, server_settings,
                                                     runInfo(scenario, settings, controller_name), live_, inbox_,
                                                     outbox_, operator_stop_, factory_, recording_);
  server_->start();
  url_ = server_->url();
  if (!server_->token().empty()) url_ += "?token=" + server_->token();
  fmt::print("console: {}\n", url_);
  std::fflush(stdout);
}

ConsoleSession::~ConsoleSession() { server_->stop(); }

}  // namespace ferro::app
