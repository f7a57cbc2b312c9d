#pragma once
// A run with the operator console (`--console`): the run's controller goes behind a TaskSwitch,
// its recorder behind a LivePublisher, the signal stop is joined by the operator's STOP, and the
// console serves the page from before the first cycle to after the last.

#include <memory>
#include <optional>
#include <string>

#include "ferro/app/controller_settings.hpp"
#include "ferro/app/operator_tasks.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/console/console_server.hpp"
#include "ferro/console/frame_ring.hpp"
#include "ferro/console/live_publisher.hpp"
#include "ferro/console/task_switch.hpp"
#include "ferro/hardware/coil_driver.hpp"
#include "ferro/hardware/stop_request.hpp"
#include "ferro/model/field_map.hpp"

namespace ferro::app {

struct ConsoleOptions {
  /// Serve the console (`--console [HOST:]PORT`).
  bool enabled = false;
  console::ConsoleSettings settings;
};

class ConsoleSession {
 public:
  /// Takes the run's controller; the others must outlive the session. Starts serving and
  /// prints where. Throws std::runtime_error when the address cannot be bound.
  ConsoleSession(const Scenario& scenario, const ControllerSettings& settings, const std::string& controller_name,
                 const FieldMap& map, std::unique_ptr<control::Controller> controller, const ConsoleOptions& options,
                 const std::string& out_dir, const hardware::CoilDriver& driver, hardware::CycleObserver& recorder,
                 const hardware::StopRequest* signal);
  ~ConsoleSession();

  control::Controller& controller() { return *tasks_; }
  hardware::CycleObserver& observer() { return *publisher_; }
  const hardware::StopRequest* stop() const { return &either_; }
  const std::string& url() const { return url_; }

 private:
  OperatorTasks factory_;
  console::TaskInbox inbox_;
  console::ControllerOutbox outbox_;
  hardware::OperatorStop operator_stop_;
  hardware::EitherStop either_;
  console::LiveHandoff live_;
  console::FrameRing recording_;
  std::unique_ptr<console::TaskSwitch> tasks_;
  std::unique_ptr<console::LivePublisher> publisher_;
  std::unique_ptr<console::ConsoleServer> server_;
  std::string url_;
};

}  // namespace ferro::app
