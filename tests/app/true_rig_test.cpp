// A scenario's `plant.true_rig`: the simulated plant is another rig than the one the
// controllers know, with the same strict validation as a rig file.

#include <cctype>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "app/test_support.hpp"
#include "ferro/app/measure_field.hpp"
#include "ferro/app/measurement_csv.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/sim/sim_rig.hpp"

namespace ferro::app {
namespace {

const char* const kTransport = R"(name: t
duration_s: 4
task:
  kind: transport
  path: {kind: line, from_mm: [0, 0], to_mm: [10, 0], speed_mm_s: 2}
initial: {droplet_mm: [-5, 0], ball_mm: [0, 0]}
objects:
  - {id: g1, shape: disc, diameter_mm: 3.0, colour: green, at_mm: [-10, 10]}
  - {id: b1, shape: ball, diameter_mm: 2.0, colour: blue, at_mm: [10, 10], drag_n_s_per_m: 3.0e-4}
plant: {seed: 3}
)";

std::string withTrueRig(const std::string& keys) {
  return testing::replaceOnce(kTransport, "plant: {seed: 3}", "plant: {seed: 3, true_rig: " + keys + "}");
}

TEST(TrueRigTest, WithoutOneThePlantIsTheControllersRig) {
  const Scenario s = parseScenario(kTransport, "t.yaml");
  EXPECT_EQ(s.plant_rig.droplet.drag_n_s_per_m, s.rig.droplet.drag_n_s_per_m);
  EXPECT_EQ(s.plant_rig.coils.angle_rad, s.rig.coils.angle_rad);
  ASSERT_EQ(s.plant_scene.objects.size(), s.scene.objects.size());
  for (std::size_t i = 0; i < s.scene.objects.size(); ++i) {
    EXPECT_EQ(s.plant_scene.objects[i].drag_n_s_per_m, s.scene.objects[i].drag_n_s_per_m);
    EXPECT_EQ(s.plant_scene.objects[i].friction_n, s.scene.objects[i].friction_n);
  }
}

TEST(TrueRigTest, TheKeysGivenChangeThePlantsRigAndNothingElse) {
  const Scenario s = parseScenario(
      withTrueRig("{droplet: {drag_n_s_per_m: 1.5e-3, volume_ml: 0.026}, coils: {angles_deg: [1, 73, 142, 217, 289], "
                  "centre_field_mt: 6.2}, deformation: {sigma_per_mt: 0.25}, ball: {drag_n_s_per_m: 4.0e-4}}"),
      "t.yaml");
  const Rig nominal = loadRig("paper");
  // The controllers' rig is the rig file's.
  EXPECT_EQ(s.rig.droplet.drag_n_s_per_m, nominal.droplet.drag_n_s_per_m);
  EXPECT_EQ(s.rig.coils.centre_field_t, nominal.coils.centre_field_t);
  // The plant's takes every key given, and the rig file's value for every other.
  EXPECT_DOUBLE_EQ(s.plant_rig.droplet.drag_n_s_per_m, 1.5e-3);
  EXPECT_DOUBLE_EQ(s.plant_rig.droplet.volume_m3, 0.026e-6);
  EXPECT_DOUBLE_EQ(s.plant_rig.coils.angle_rad[2], 142.0 * M_PI / 180.0);
  EXPECT_DOUBLE_EQ(s.plant_rig.coils.centre_field_t, 6.2e-3);
  EXPECT_DOUBLE_EQ(s.plant_rig.deformation.sigma_per_t, 250.0);
  EXPECT_EQ(s.plant_rig.droplet.susceptibility, nominal.droplet.susceptibility);
  EXPECT_EQ(s.plant_rig.deformation.sigma_max, nominal.deformation.sigma_max);
  EXPECT_EQ(s.plant_rig.coils.max_current_a, nominal.coils.max_current_a);
  EXPECT_EQ(s.plant_rig.cycle_s, nominal.cycle_s);
  // An object whose drag is the rig ball's takes the true ball's; one the file gives keeps it.
  EXPECT_DOUBLE_EQ(s.plant_scene.objects[0].drag_n_s_per_m, 4.0e-4);
  EXPECT_DOUBLE_EQ(s.plant_scene.objects[1].drag_n_s_per_m, 4.0e-4 * 1.5);
  EXPECT_DOUBLE_EQ(s.plant_scene.objects[2].drag_n_s_per_m, 3.0e-4);
  EXPECT_DOUBLE_EQ(s.scene.objects[0].drag_n_s_per_m, nominal.ball.drag_n_s_per_m);
}

TEST(TrueRigTest, ThePaperProfilesIdentifiedDragIsWhatTheTrueRigStartsFrom) {
  const Scenario s = parseScenario(
      testing::replaceOnce(withTrueRig("{coils: {centre_field_mt: 6.0}}"), "seed: 3,", "seed: 3, profile: paper,"),
      "t.yaml");
  EXPECT_EQ(s.plant_rig.droplet.drag_n_s_per_m, s.rig.droplet.drag_n_s_per_m);
  EXPECT_NE(s.rig.droplet.drag_n_s_per_m, loadRig("paper").droplet.drag_n_s_per_m);
}

struct BadTrueRig {
  std::string keys, key, expected;
};

class TrueRigRefusalTest : public ::testing::TestWithParam<BadTrueRig> {};

TEST_P(TrueRigRefusalTest, IsRefusedNamingTheKey) {
  testing::expectScenarioRefused(withTrueRig(GetParam().keys), GetParam().key, GetParam().expected);
}

INSTANTIATE_TEST_SUITE_P(
    Keys, TrueRigRefusalTest,
    ::testing::Values(
        BadTrueRig{"{droplet: {drag_n_s_per_mm: 1.5e-3}}", "plant.true_rig.droplet.drag_n_s_per_mm",
                   "did you mean 'drag_n_s_per_m'"},
        BadTrueRig{"{droplet: {drag_n_s_per_m: -1}}", "plant.true_rig.droplet.drag_n_s_per_m", "expected a number in"},
        BadTrueRig{"{coils: {angles_deg: [0, 72, 144]}}", "plant.true_rig.coils.angles_deg", "expected 5 angles"},
        BadTrueRig{"{coils: {angles_deg: [0, 0.5, 144, 216, 288]}}", "plant.true_rig.coils.angles_deg", "same angle"},
        BadTrueRig{"{coils: {max_current_a: 3.0}}", "plant.true_rig.coils.max_current_a",
                   "at most supply_v / resistance_ohm"},
        BadTrueRig{"{control: {cycle_ms: 10}}", "plant.true_rig.control", "the control cycle is the loop's"},
        BadTrueRig{"{field_map: {kind: analytic}}", "plant.true_rig.field_map", "keep it in the rig file"},
        BadTrueRig{"{tracker: {ball_threshold: 0.3}}", "plant.true_rig.tracker", "the software's"},
        BadTrueRig{"{ball: {diameter_mm: 3}}", "plant.true_rig.ball.diameter_mm", "the scene's"},
        BadTrueRig{"{camera: {width_px: 640}}", "plant.true_rig.camera.width_px", "the same for the renderer"},
        BadTrueRig{"{droplets: {}}", "plant.true_rig.droplets", "droplet"},
        BadTrueRig{"{droplet: 3}", "plant.true_rig.droplet", "mapping"}),
    [](const ::testing::TestParamInfo<BadTrueRig>& param_info) {
      std::string name = param_info.param.key + "_" + std::to_string(param_info.index);
      for (char& c : name) {
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      }
      return name;
    });

/// Where the droplet is after `seconds` of coil 1 at 1 A, starting at rest in the centre.
Vec2 pulledFor(const Scenario& s, double seconds) {
  sim::SimRigSettings settings;
  settings.camera = false;
  settings.true_rig = s.plant_rig;
  PlantState start = initialPlantState(s);
  start.has_ball = false;
  start.object_count = 0;
  start.droplet_position = Vec2::Zero();
  sim::SimRig rig(s.rig, s.plant, start, settings);
  Currents on = Currents::Zero();
  on[0] = 1.0;
  rig.driver().send(on);
  rig.waitForCycle(std::lround(seconds / s.rig.cycle_s));
  return rig.state().droplet_position;
}

TEST(TrueRigTest, TheSimulatedDropletMovesAsTheTrueRigsDragSays) {
  const std::string quiet = "{seed: 3, disturbance_force_n: 0, calibration_error: 0";
  const Scenario nominal = parseScenario(testing::replaceOnce(kTransport, "{seed: 3", quiet), "t.yaml");
  const Scenario draggy = parseScenario(
      testing::replaceOnce(withTrueRig("{droplet: {drag_n_s_per_m: 3.0e-3}}"), "{seed: 3", quiet), "t.yaml");
  // Over 1 s the droplet is at its terminal speed F / k_d nearly all the way (m / k_d is 24 ms):
  // three times the drag, a third of the way (the pull grows a little towards the coil, and the
  // nominal droplet gets further towards it).
  const double free_mm = pulledFor(nominal, 1.0).norm() * 1e3;
  const double held_mm = pulledFor(draggy, 1.0).norm() * 1e3;
  EXPECT_GT(free_mm, 1.0);
  EXPECT_NEAR(held_mm / free_mm, 1.0 / 3.0, 0.06) << free_mm << " mm against " << held_mm << " mm";
}

TEST(TrueRigTest, AProbeOnTheSimulatedRigMeasuresTheTrueRigsField) {
  const auto dir = testing::freshDir("true_rig_probe");
  const auto measured = [&](const std::string& name, const std::string& text) {
    MeasureFieldOptions probe;
    probe.scenario = testing::writeFile(dir / (name + ".yaml"), text);
    probe.out = (dir / (name + ".csv")).string();
    probe.noise_t = 0.0;
    probe.position_error_m = 0.0;
    std::ostringstream log;
    measureField(probe, log);
    return readMeasurements(probe.out);
  };
  const std::string quiet = "{seed: 3, calibration_error: 0";
  const std::vector<FieldSample> nominal = measured("nominal", testing::replaceOnce(kTransport, "{seed: 3", quiet));
  const std::vector<FieldSample> weaker =
      measured("weaker", testing::replaceOnce(withTrueRig("{coils: {centre_field_mt: 5.2}}"), "{seed: 3", quiet));
  ASSERT_EQ(nominal.size(), weaker.size());
  ASSERT_FALSE(nominal.empty());
  // The monopoles' strength is the centre field's: every reading 5.2 / 6.5 of the nominal one.
  for (std::size_t i = 0; i < nominal.size(); i += 37) {
    EXPECT_NEAR(weaker[i].field_t.norm() / nominal[i].field_t.norm(), 0.8, 1e-6) << i;
  }
}

}  // namespace
}  // namespace ferro::app
