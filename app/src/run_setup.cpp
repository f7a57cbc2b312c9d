#include "ferro/app/run_setup.hpp"

#include <cmath>

#include <fmt/format.h>

#include "ferro/app/provenance.hpp"
#include "ferro/model/input_error.hpp"
#include "ferro/app/sha256.hpp"
#include "ferro/app/run_metrics.hpp"

namespace ferro::app {
namespace {

constexpr double kMsPerS = 1e3;
constexpr double kUsPerS = 1e6;

/// The built-in controller defaults as the file that states them (a test keeps them equal).
const char* const kDefaultSettingsText =
#include "ferro/app/default_controllers.inc"
    ;

nlohmann::json workCostUs(const mpc::WorkCost& c) {
  return {{"setup_us", c.setup_s * kUsPerS},
          {"iteration_us", c.iteration_s * kUsPerS},
          {"extra_trial_us", c.extra_trial_s * kUsPerS},
          {"regularization_us", c.regularization_s * kUsPerS}};
}

}  // namespace

void requireRigFrameSize(const cv::Size& announced, const std::string& camera, const Rig& rig) {
  const cv::Size expected(rig.camera.width_px, rig.camera.height_px);
  if (!announced.empty() && announced != expected) {
    throw InputError(fmt::format("{}: the camera delivers {}x{} frames, the rig's camera is {}x{}", camera,
                                 announced.width, announced.height, expected.width, expected.height));
  }
}

void applyScenarioInterlocks(const Scenario& scenario, hardware::RigLoopSettings& loop) {
  loop.max_tracking_error_m = scenario.max_tracking_error_m;
  loop.tracking_error_limit_s = scenario.max_tracking_error_s;
  loop.workspace_radius_m = scenario.rig.usableDishRadiusM();
}

nlohmann::json budgetJson(const ControllerSettings& settings) {
  const mpc::NmpcSettings& n = settings.nmpc;
  nlohmann::json budget = {{"mode", mpc::toString(n.budget_mode)},
                           {"time_budget_ms", n.time_budget_s * kMsPerS},
                           {"cold_time_budget_ms", n.cold_time_budget_s * kMsPerS},
                           {"transport_time_budget_ms", settings.transport.nmpc.time_budget_s * kMsPerS}};
  if (n.budget_mode == mpc::BudgetMode::kVirtual) {
    budget["work_cost_us"] = workCostUs(n.work_cost);
    budget["transport_work_cost_us"] = workCostUs(settings.transport.nmpc.work_cost);
  }
  return budget;
}

nlohmann::json startProvenance(const Scenario& scenario, const ControllerSettings& settings,
                               const ProvenanceInputs& inputs) {
  const std::string builtin_rig = builtinRigText(scenario.rig_source);
  const FieldMapSettings& field = scenario.rig.field_map;
  const bool calibrated = field.kind == FieldMapSettings::Kind::kCalibrated;
  return {
      {"ferro_version", ferroVersion()},
      {"command", inputs.command},
      {"scenario_file", scenario.file},
      {"scenario_sha256", scenario.sha256},
      {"rig", scenario.rig_source},
      {"rig_sha256", builtin_rig.empty() ? fileSha256(scenario.rig_source) : sha256Hex(builtin_rig)},
      {"settings_file", inputs.settings_file.empty() ? nlohmann::json(nullptr) : nlohmann::json(inputs.settings_file)},
      {"settings_sha256",
       inputs.settings_file.empty() ? sha256Hex(kDefaultSettingsText) : fileSha256(inputs.settings_file)},
      {"field_map", calibrated ? field.file : std::string("analytic")},
      {"field_map_sha256", calibrated ? nlohmann::json(fileSha256(field.file)) : nlohmann::json(nullptr)},
      {"budget", budgetJson(settings)},
      {"load_average_start", orNull(loadAverage1m())},
      {"load_average_end", nullptr}};
}

void finishProvenance(nlohmann::json& provenance) { provenance["load_average_end"] = orNull(loadAverage1m()); }

}  // namespace ferro::app
