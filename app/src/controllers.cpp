#include "ferro/app/controllers.hpp"

#include <stdexcept>

#include "ferro/model/controller_field_map.hpp"
#include "ferro/mpc/nmpc.hpp"
#include "ferro/mpc/pid_baseline.hpp"
#include "ferro/mpc/pid_transport.hpp"
#include "ferro/mpc/transport_nmpc.hpp"

namespace ferro::app {

const std::vector<std::string>& controllerNames() {
  static const std::vector<std::string> names{"nmpc", "pid"};
  return names;
}

ControllerBundle makeController(const std::string& name, const Scenario& scenario,
                                const ControllerSettings& settings) {
  ControllerBundle bundle;
  bundle.rig_map = makeControllerFieldMap(scenario.rig);
  bundle.map = std::make_unique<MaskedFieldMap>(*bundle.rig_map);
  if (name == "nmpc") {
    if (scenario.task == TaskKind::kTransport) {
      bundle.controller = std::make_unique<mpc::TransportNmpc>(scenario.rig, *bundle.map, scenario.path, settings.nmpc,
                                                               settings.transport);
      return bundle;
    }
    bundle.controller = std::make_unique<mpc::Nmpc>(scenario.rig, *bundle.map, scenario.reference(), settings.nmpc);
    return bundle;
  }
  if (name == "pid") {
    // The paper's method has no notion of a dead coil, and taking one out of its map does not
    // help it: (11) becomes square on four coils, the field demand pins their currents, and the
    // force is what saturation cuts (docs/rig-loop.md). It keeps planning over all five.
    if (scenario.task == TaskKind::kTransport) {
      bundle.controller = std::make_unique<mpc::PidTransport>(scenario.rig, *bundle.rig_map, scenario.path,
                                                              mpc::paperPidSettings(scenario.rig, settings.pid),
                                                              settings.transport);
      return bundle;
    }
    bundle.controller = std::make_unique<mpc::PidBaseline>(scenario.rig, *bundle.rig_map, scenario.reference(),
                                                           mpc::paperPidSettings(scenario.rig, settings.pid));
    return bundle;
  }
  std::string known;
  for (const auto& n : controllerNames()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown controller '" + name + "' (known: " + known + ")");
}

}  // namespace ferro::app
