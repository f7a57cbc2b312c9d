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
  bundle.map = makeControllerFieldMap(scenario.rig);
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
    if (scenario.task == TaskKind::kTransport) {
      bundle.controller = std::make_unique<mpc::PidTransport>(scenario.rig, *bundle.map, scenario.path,
                                                              mpc::paperPidSettings(scenario.rig, settings.pid),
                                                              settings.transport);
      return bundle;
    }
    bundle.controller = std::make_unique<mpc::PidBaseline>(scenario.rig, *bundle.map, scenario.reference(),
                                                           mpc::paperPidSettings(scenario.rig, settings.pid));
    return bundle;
  }
  std::string known;
  for (const auto& n : controllerNames()) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown controller '" + name + "' (known: " + known + ")");
}

}  // namespace ferro::app
