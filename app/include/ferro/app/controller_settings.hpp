#pragma once
// Controller settings, loaded from YAML in one place (ferro sim --settings FILE). Every key is
// optional: an absent key keeps the documented default of its struct; unknown keys are errors.
// config/controllers.yaml states every default.

#include <string>

#include "ferro/estimation/estimator.hpp"
#include "ferro/mpc/nmpc_settings.hpp"
#include "ferro/mpc/pid_baseline.hpp"
#include "ferro/mpc/transport_settings.hpp"
#include "ferro/tasks/task_settings.hpp"

namespace ferro::app {

struct ControllerSettings {
  /// The file they came from, for messages; empty for the built-in defaults.
  std::string file;
  mpc::PidTuning pid;
  mpc::NmpcSettings nmpc;
  mpc::TransportSettings transport;
  tasks::TaskSettings tasks;
  /// The estimator's online identification of the droplet's mobility and drag, which the
  /// model-based controllers plan with (docs/estimation.md, "Adaptation").
  estimation::AdaptationSettings adaptation;
};

/// Throws ConfigError naming the file and key.
ControllerSettings loadControllerSettings(const std::string& file);
ControllerSettings parseControllerSettings(const std::string& yaml_text, const std::string& label);

}  // namespace ferro::app
