#include "ferro/app/controllers.hpp"

#include <cmath>
#include <stdexcept>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "ferro/model/config_error.hpp"
#include "ferro/model/controller_field_map.hpp"
#include "ferro/mpc/nmpc.hpp"
#include "ferro/mpc/pid_baseline.hpp"
#include "ferro/mpc/pid_transport.hpp"
#include "ferro/mpc/transport_nmpc.hpp"

namespace ferro::app {
namespace {

/// Step lengths are read in whole milliseconds or so; this only absorbs the rounding of ms to s.
constexpr double kStepToleranceS = 1e-9;

/// The horizon's first interval is the command that gets applied: it must be the rig's cycle.
/// Checked here, where the settings meet the scenario's rig, so that the message names both.
std::string settingsSource(const ControllerSettings& settings) {
  return settings.file.empty() ? "the built-in controller settings" : settings.file;
}

void checkHorizonFitsRig(const ControllerSettings& settings, const Scenario& scenario) {
  const double first_s = settings.nmpc.steps_s.front();
  if (std::abs(first_s - scenario.rig.cycle_s) <= kStepToleranceS) return;
  throw ConfigError(settingsSource(settings), "nmpc.steps_ms",
                    fmt::format("the first step is {:g} ms, but the rig of {} (rig '{}', control.cycle_ms) runs a {:g} "
                                "ms cycle; expected the first step to equal the cycle (it is the command applied)",
                                first_s * 1e3, scenario.file, scenario.rig.name, scenario.rig.cycle_s * 1e3));
}

/// Both transport controllers push with the aspect ratio push_sigma, which the rig's droplet
/// must be able to take (deformation.sigma_max).
void checkPushFitsRig(const ControllerSettings& settings, const Scenario& scenario) {
  const double sigma_max = scenario.rig.deformation.sigma_max;
  if (settings.transport.approach.push_sigma < sigma_max) return;
  throw ConfigError(settingsSource(settings), "transport.approach.push_sigma",
                    fmt::format("expected less than {:g}, the largest aspect ratio of the droplet of rig '{}' ({}, "
                                "deformation.sigma_max), got {:g}",
                                sigma_max, scenario.rig.name, scenario.file, settings.transport.approach.push_sigma));
}

/// The task layer's controller: pushes by the transport controller, routes and sweeps by the
/// tracking one, both of the family `name`. The push controller is built for a push of object 0
/// along a line from where it starts; the task controller starts every push it runs anew
/// (PushController::startPush) before stepping it.
std::unique_ptr<control::Controller> makeTaskController(const FieldMap& map, const std::string& name,
                                                        const Scenario& scenario, const ControllerSettings& settings) {
  const Vec2 start = scenario.initial_objects.front();
  const std::shared_ptr<const control::Path> first_push =
      control::makeLine(start, start + Vec2::UnitX() * settings.transport.approach.done_tolerance_m * 10.0,
                        scenario.manipulation.speed_m_s);
  const control::Reference hold(control::makeStationary(scenario.initial_droplet), control::DeformationSpec());
  std::unique_ptr<mpc::PushController> push;
  std::unique_ptr<control::Controller> mover;
  if (name == "nmpc") {
    push = std::make_unique<mpc::TransportNmpc>(scenario.rig, map, scenario.scene, first_push, settings.nmpc,
                                                settings.transport);
    mover = std::make_unique<mpc::Nmpc>(scenario.rig, map, hold, settings.nmpc);
  } else {
    const mpc::PidSettings pid = mpc::paperPidSettings(scenario.rig, settings.pid);
    push = std::make_unique<mpc::PidTransport>(scenario.rig, map, scenario.scene, first_push, pid, settings.transport);
    mover = std::make_unique<mpc::PidBaseline>(scenario.rig, map, hold, pid);
  }
  if (!(settings.tasks.sweep_sigma < scenario.rig.deformation.sigma_max)) {
    throw ConfigError(
        settingsSource(settings), "tasks.sweep_sigma",
        fmt::format("expected less than {:g}, the largest aspect ratio of the droplet of rig '{}' ({}, "
                    "deformation.sigma_max), got {:g}",
                    scenario.rig.deformation.sigma_max, scenario.rig.name, scenario.file, settings.tasks.sweep_sigma));
  }
  return std::make_unique<tasks::TaskController>(scenario.rig, scenario.scene, scenario.manipulation, settings.tasks,
                                                 std::move(push), std::move(mover));
}

}  // namespace

const std::vector<std::string>& controllerNames() {
  static const std::vector<std::string> names{"nmpc", "pid"};
  return names;
}

std::unique_ptr<control::Controller> makeControllerOn(const FieldMap& map, const std::string& name,
                                                      const Scenario& scenario, const ControllerSettings& settings) {
  if (scenario.task != TaskKind::kTrack) checkPushFitsRig(settings, scenario);
  if (scenario.task == TaskKind::kManipulate && (name == "nmpc" || name == "pid")) {
    if (name == "nmpc") checkHorizonFitsRig(settings, scenario);
    return makeTaskController(map, name, scenario, settings);
  }
  if (name == "nmpc") {
    checkHorizonFitsRig(settings, scenario);
    if (scenario.task == TaskKind::kTransport) {
      return std::make_unique<mpc::TransportNmpc>(scenario.rig, map, scenario.scene, scenario.path, settings.nmpc,
                                                  settings.transport);
    }
    return std::make_unique<mpc::Nmpc>(scenario.rig, map, scenario.reference(), settings.nmpc);
  }
  if (name == "pid") {
    // The paper's method has no notion of a dead coil, and taking one out of its map does not
    // help it: (11) becomes square on four coils, the field demand pins their currents, and the
    // force is what saturation cuts (docs/rig-loop.md). It keeps planning over all five
    // (Controller::takeOutCoil's default).
    if (scenario.task == TaskKind::kTransport) {
      return std::make_unique<mpc::PidTransport>(scenario.rig, map, scenario.scene, scenario.path,
                                                 mpc::paperPidSettings(scenario.rig, settings.pid), settings.transport);
    }
    return std::make_unique<mpc::PidBaseline>(scenario.rig, map, scenario.reference(),
                                              mpc::paperPidSettings(scenario.rig, settings.pid));
  }
  throw InputError(fmt::format("unknown controller '{}' (known: {})", name, fmt::join(controllerNames(), ", ")));
}

ControllerBundle makeController(const std::string& name, const Scenario& scenario, const ControllerSettings& settings) {
  ControllerBundle bundle;
  bundle.map = makeControllerFieldMap(scenario.rig);
  bundle.controller = makeControllerOn(*bundle.map, name, scenario, settings);
  bundle.task = dynamic_cast<const tasks::TaskController*>(bundle.controller.get());
  return bundle;
}

}  // namespace ferro::app
