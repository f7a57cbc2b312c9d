#include "ferro/console/task_switch.hpp"

#include <stdexcept>
#include <utility>

namespace ferro::console {

TaskSwitch::TaskSwitch(std::unique_ptr<control::Controller> initial, TaskInbox& inbox, ControllerOutbox& outbox)
    : current_(std::move(initial)), inbox_(inbox), outbox_(outbox) {
  if (!current_) throw std::invalid_argument("TaskSwitch: no initial controller");
  name_ = current_->name();
}

void TaskSwitch::takeOutCoil(int coil) {
  in_use_[coil] = 0.0;
  current_->takeOutCoil(coil);
}

void TaskSwitch::switchIfAsked() {
  if (returning_ && !outbox_.tryPush(std::move(returning_))) return;
  PreparedTask next;
  if (!inbox_.tryPop(next)) return;
  for (int c = 0; c < kNumCoils; ++c) {
    if (in_use_[c] == 0.0) next.controller->takeOutCoil(c);
  }
  returning_ = std::move(current_);
  current_ = std::move(next.controller);
  task_id_ = next.id;
  if (!outbox_.tryPush(std::move(returning_))) return;  // handed back at a later step
}

const control::Command& TaskSwitch::step(const Estimate& estimate, double t_s) {
  switchIfAsked();
  return current_->step(estimate, t_s);
}

}  // namespace ferro::console
