#pragma once
// The operator's tasks as controllers (the console's TaskFactory for `ferro sim` and `ferro
// rig`): each request becomes a scenario task that starts from the tracked state now — the
// droplet's position, the ball where it lies — and is built by the same controller factory as
// the run's own task, planning on the run's field map.

#include <string>

#include "ferro/app/controller_settings.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/console/task_request.hpp"
#include "ferro/model/field_map.hpp"

namespace ferro::app {

class OperatorTasks final : public console::TaskFactory {
 public:
  /// All must outlive the factory.
  OperatorTasks(const Scenario& scenario, const ControllerSettings& settings, const std::string& controller,
                const FieldMap& map)
      : scenario_(scenario), settings_(settings), controller_(controller), map_(map) {}

  console::BuiltTask build(const console::TaskRequest& request, const console::LiveSnapshot& now) override;

  /// What the run's own task is, in the words the console shows.
  static std::string describe(const Scenario& scenario);

 private:
  console::BuiltTask buildTrack(Scenario task, double start_s, const std::string& description) const;
  console::BuiltTask buildTransport(Scenario task, const std::string& description) const;
  /// Refuses a point the droplet cannot reach without touching the rim.
  void requireReachable(const Vec2& p_m, const std::string& what) const;

  const Scenario& scenario_;
  const ControllerSettings& settings_;
  std::string controller_;
  const FieldMap& map_;
};

}  // namespace ferro::app
