// Calibrate → control end to end: the map fitted from simulated probe readings of the plant
// holds the plant's coil gains, and the NMPC on it follows the paper circle about as well as on
// the true map.

#include <filesystem>
#include <cmath>
#include <fstream>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/test_support.hpp"
#include "ferro/app/measure_field.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/app/simulation.hpp"
#include "ferro/model/field_file.hpp"
#include "ferro/model/field_fit.hpp"
#include "ferro/model/monopole_field_map.hpp"
#include "ferro/model/plant.hpp"
#include "ferro/model/random_draws.hpp"

namespace ferro::app {
namespace {

namespace fs = std::filesystem;

// A short piece of the paper's 26.4 mm circle in tangential mode. The plant has no per-coil
// calibration error, so the analytic map the paper rig plans on is the plant's truth.
const char* const kShortCircle = R"(name: short-circle-%RIG%
rig: %RIG_FILE%
duration_s: 5
settle_s: 1
task:
  kind: track
  path: {kind: circle, center_mm: [0, 0], diameter_mm: 26.4, omega_rad_s: 0.2}
  deformation: {mode: tangential, sigma: 2.0}
initial: {droplet_mm: [13.2, 0]}
plant: {seed: 3, camera_noise_mm: 0.05, latency_cycles: 1, calibration_error: 0}
)";

std::string scenarioText(const std::string& rig_label, const std::string& rig_file) {
  std::string text = kShortCircle;
  text.replace(text.find("%RIG%"), 5, rig_label);
  text.replace(text.find("%RIG_FILE%"), 10, rig_file);
  return text;
}

nlohmann::json runNmpc(const Scenario& scenario, const fs::path& out) {
  SimulationOptions options;
  options.controller = "nmpc";
  options.camera = false;
  options.out_dir = out.string();
  return runSimulation(scenario, options).summary;
}

TEST(CalibrationPlantTest, TheFittedMapHoldsThePlantsCoilGainsTheNominalMapLacks) {
  // The paper scenarios' plant: each coil 3 % (one standard deviation) off its nominal strength.
  const Rig rig = loadRig("paper");
  PlantSettings settings;
  settings.seed = 1;
  const Plant plant(rig, settings, PlantState{});
  const MeasureFieldOptions probe;
  const CalibratedFieldMap fitted =
      fitFieldMap(simulateMeasurements(plant.trueFieldMap(), rig.coils.max_current_a, probe));
  const MonopoleFieldMap nominal = MonopoleFieldMap::fromRig(rig);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.035, 0.035);
  double fitted_sq = 0.0, nominal_sq = 0.0;
  FieldJet f, n, t;
  for (int k = 0; k < 500;) {
    const Vec2 p = drawVec2([&] { return u(rng); });
    if (p.norm() > 0.035) continue;  // the dish
    ++k;
    fitted.evaluate(p, 0, f);
    nominal.evaluate(p, 0, n);
    plant.trueFieldMap().evaluate(p, 0, t);
    fitted_sq += (f.b - t.b).squaredNorm();
    nominal_sq += (n.b - t.b).squaredNorm();
  }
  // Measured: ≈ 0.04 mT against ≈ 0.14 mT per coil at 2.5 A (docs/calibration.md).
  EXPECT_LT(std::sqrt(fitted_sq), 0.4 * std::sqrt(nominal_sq));
}

TEST(CalibrationClosedLoopTest, NmpcOnTheCalibratedMapPerformsLikeOnTheTrueMap) {
  const fs::path dir = testing::freshDir("calibration_loop");
  const Scenario on_truth = parseScenario(scenarioText("true", "paper"), "short-circle-true.yaml");

  // The plant's coils measured with the default probe (0.05 mT noise, 0.1 mm position error).
  const Plant plant(on_truth.rig, on_truth.plant, PlantState{});
  const MeasureFieldOptions probe;
  const CalibratedFieldMap map =
      fitFieldMap(simulateMeasurements(plant.trueFieldMap(), on_truth.rig.coils.max_current_a, probe));
  saveFieldFile((dir / "FIELD.yaml").string(), map);
  std::string rig = builtinRigText("paper");
  const std::string analytic = "field_map: {kind: analytic}";
  rig.replace(rig.find(analytic), analytic.size(), "field_map: {kind: calibrated, file: FIELD.yaml}");
  std::ofstream(dir / "rig.yaml") << rig;
  const Scenario on_map =
      parseScenario(scenarioText("calibrated", (dir / "rig.yaml").string()), "short-circle-calibrated.yaml");
  ASSERT_EQ(on_map.rig.field_map.kind, FieldMapSettings::Kind::kCalibrated);

  const nlohmann::json truth = runNmpc(on_truth, dir / "true");
  const nlohmann::json calibrated = runNmpc(on_map, dir / "calibrated");
  const double e_true = truth["droplet_error_mm"]["rms"], e_cal = calibrated["droplet_error_mm"]["rms"];
  const double a_true = truth["angle_error_deg"]["rms"], a_cal = calibrated["angle_error_deg"]["rms"];
  EXPECT_LT(e_true, 0.3);
  EXPECT_LT(std::abs(e_cal - e_true), 0.02 + 0.1 * e_true) << e_cal << " vs " << e_true;
  EXPECT_LT(std::abs(a_cal - a_true), 0.5 + 0.2 * a_true) << a_cal << " vs " << a_true;
  EXPECT_LT(calibrated["max_abs_current_a"].get<double>(), 2.5 + 1e-12);
}

TEST(CalibrationClosedLoopTest, OutsideTheCalibratedRegionTheControllerStops) {
  const fs::path dir = testing::freshDir("calibration_loop_small");
  const Scenario base = parseScenario(scenarioText("true", "paper"), "short-circle-true.yaml");
  const Plant plant(base.rig, base.plant, PlantState{});
  // Measured only within 10 mm of the centre: the droplet starts 13.2 mm out.
  MeasureFieldOptions probe;
  probe.grid_m = 0.02;
  probe.step_m = 0.0025;
  probe.reach_m = 0.01;
  saveFieldFile((dir / "FIELD.yaml").string(),
                fitFieldMap(simulateMeasurements(plant.trueFieldMap(), base.rig.coils.max_current_a, probe)));
  std::string rig = builtinRigText("paper");
  const std::string analytic = "field_map: {kind: analytic}";
  rig.replace(rig.find(analytic), analytic.size(), "field_map: {kind: calibrated, file: FIELD.yaml}");
  std::ofstream(dir / "rig.yaml") << rig;
  Scenario scenario = parseScenario(scenarioText("small", (dir / "rig.yaml").string()), "short-circle-small.yaml");
  scenario.duration_s = 0.5;
  scenario.settle_s = 0.0;
  const nlohmann::json s = runNmpc(scenario, dir / "run");
  EXPECT_EQ(s["max_abs_current_a"].get<double>(), 0.0);
}

}  // namespace
}  // namespace ferro::app
