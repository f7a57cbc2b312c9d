#pragma once
// The rig loop's side of the operator's tasks: a controller that runs the run's own controller
// until the console hands over another one, built on the console's thread. The switch happens
// at the start of a step (between cycles, on the loop's thread) by moving pointers; the
// replaced controller goes back to the console to be destroyed there, so the loop neither
// builds nor frees a controller.

#include <memory>
#include <string>

#include "ferro/console/bounded_queue.hpp"
#include "ferro/control/controller.hpp"

namespace ferro::console {

/// A controller for an operator's task, ready to run.
struct PreparedTask {
  /// 1, 2, … in the order the operator gave them.
  int id = 0;
  std::unique_ptr<control::Controller> controller;
};

/// Tasks waiting for the loop, and controllers it is done with.
using TaskInbox = BoundedQueue<PreparedTask, 4>;
using ControllerOutbox = BoundedQueue<std::unique_ptr<control::Controller>, 4>;

class TaskSwitch final : public control::Controller {
 public:
  /// Runs `initial` (the run's own task, id 0) until `inbox` delivers another. Both queues must
  /// outlive the switch.
  TaskSwitch(std::unique_ptr<control::Controller> initial, TaskInbox& inbox, ControllerOutbox& outbox);

  const control::Command& step(const Estimate& estimate, double t_s) override;
  void reset() override { current_->reset(); }
  std::string name() const override { return name_; }
  /// Passed on to the controller in force, and to every later one when it takes over.
  void takeOutCoil(int coil) override;
  const control::Reference* reference() const override { return current_->reference(); }

  /// The task in force (0: the run's own).
  int taskId() const { return task_id_; }

 private:
  /// Takes over the next prepared task, if one is waiting and the replaced controller can be
  /// handed back.
  void switchIfAsked();

  std::unique_ptr<control::Controller> current_;
  /// A replaced controller the outbox had no room for yet.
  std::unique_ptr<control::Controller> returning_;
  TaskInbox& inbox_;
  ControllerOutbox& outbox_;
  std::string name_;
  int task_id_ = 0;
  Currents in_use_ = Currents::Ones();
};

}  // namespace ferro::console
