#pragma once
// Builds the controller a run asks for, with the field map it plans on (the rig's nominal map;
// the plant keeps its own truth), seen through a mask the rig loop takes dead coils out with.

#include <memory>
#include <string>
#include <vector>

#include "ferro/app/controller_settings.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/model/field_map.hpp"
#include "ferro/model/masked_field_map.hpp"
#include "ferro/mpc/controller.hpp"

namespace ferro::app {

/// Names accepted by --controller.
const std::vector<std::string>& controllerNames();

struct ControllerBundle {
  /// The rig's map, and what the estimator and the NMPC plan on: that map without the coils
  /// the loop found dead. The PID baseline plans on the rig's map.
  std::unique_ptr<FieldMap> rig_map;
  std::unique_ptr<MaskedFieldMap> map;
  std::unique_ptr<mpc::Controller> controller;
};

/// Throws InputError for an unknown name (and ConfigError for settings that do not fit the
/// scenario's rig).
ControllerBundle makeController(const std::string& name, const Scenario& scenario,
                                const ControllerSettings& settings);

}  // namespace ferro::app
