#pragma once
// Builds the controller a run asks for, with the field map it plans on (the rig's nominal map;
// the plant keeps its own truth).

#include <memory>
#include <string>
#include <vector>

#include "ferro/app/controller_settings.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/model/field_map.hpp"
#include "ferro/control/controller.hpp"
#include "ferro/tasks/task_controller.hpp"

namespace ferro::app {

/// Names accepted by --controller.
const std::vector<std::string>& controllerNames();

struct ControllerBundle {
  /// The rig's map, which the estimator and the controller plan on (each takes the coils the
  /// loop finds dead out of its own view of it).
  std::unique_ptr<FieldMap> map;
  std::unique_ptr<control::Controller> controller;
  /// The controller as the task layer's, for a manipulation task (the run's record reads which
  /// objects its steps work on); null for other tasks.
  const tasks::TaskController* task = nullptr;
};

/// The controller for the scenario's task, planning on `map` (which must outlive it). Throws
/// InputError for an unknown name (and ConfigError for settings that do not fit the scenario's
/// rig).
std::unique_ptr<control::Controller> makeControllerOn(const FieldMap& map, const std::string& name,
                                                      const Scenario& scenario, const ControllerSettings& settings);

/// Throws InputError for an unknown name (and ConfigError for settings that do not fit the
/// scenario's rig).
ControllerBundle makeController(const std::string& name, const Scenario& scenario, const ControllerSettings& settings);

}  // namespace ferro::app
