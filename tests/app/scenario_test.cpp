// Scenario files: the shipped paper scenarios load, and bad ones are rejected naming file and key.

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "app/test_support.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/model/config_error.hpp"
#include "ferro/model/input_error.hpp"

namespace ferro::app {
namespace {

const char* const kGood = R"(name: t
rig: paper
duration_s: 4
settle_s: 1
task:
  kind: track
  path: {kind: circle, center_mm: [0, 0], diameter_mm: 26.4, omega_rad_s: 0.2}
  deformation: {mode: tangential, sigma: 1.8}
initial: {droplet_mm: [13.2, 0]}
plant: {seed: 7, camera_noise_mm: 0.05, latency_cycles: 1, disabled_coils: [2], swapped_coils: [[3, 5]], inverted_coils: [1]}
)";

TEST(ScenarioTest, ParsesEveryField) {
  const Scenario s = parseScenario(kGood, "good.yaml");
  EXPECT_EQ(s.name, "t");
  EXPECT_DOUBLE_EQ(s.duration_s, 4.0);
  EXPECT_DOUBLE_EQ(s.settle_s, 1.0);
  EXPECT_EQ(s.task, TaskKind::kTrack);
  EXPECT_EQ(s.deformation.mode, control::DeformationMode::kTangential);
  EXPECT_DOUBLE_EQ(s.deformation.sigma, 1.8);
  EXPECT_NEAR(s.path->sample(0.0).position.x(), 0.0132, 1e-12);
  EXPECT_NEAR(s.initial_droplet.x(), 0.0132, 1e-12);
  EXPECT_EQ(s.plant.seed, 7u);
  EXPECT_NEAR(s.camera_noise_m, 5e-5, 1e-15);
  ASSERT_EQ(s.plant.disabled_coils.size(), 1u);
  EXPECT_EQ(s.plant.disabled_coils[0], 1);  // coil 2 in the file is index 1
  ASSERT_EQ(s.plant.swapped_coils.size(), 1u);
  EXPECT_EQ(s.plant.swapped_coils[0], (std::array<int, 2>{2, 4}));
  EXPECT_EQ(s.plant.inverted_coils, std::vector<int>{0});
  EXPECT_TRUE(parseScenario(testing::replaceOnce(testing::replaceOnce(kGood, "swapped_coils: [[3, 5]], ", ""),
                                                 ", inverted_coils: [1]", ""),
                            "g.yaml")
                  .plant.swapped_coils.empty());
  EXPECT_EQ(s.plant.drag_scale, 1.0);
  EXPECT_EQ(s.plant.force_scale, 1.0);
}

TEST(ScenarioTest, ThePlantsTrueDragAndForceCanDifferFromTheRigs) {
  const Scenario s = parseScenario(
      testing::replaceOnce(kGood, "inverted_coils: [1]}", "inverted_coils: [1], drag_scale: 1.4, force_scale: 0.6}"),
      "scaled.yaml");
  EXPECT_EQ(s.plant.drag_scale, 1.4);
  EXPECT_EQ(s.plant.force_scale, 0.6);
}

TEST(ScenarioTest, WithoutAProfileThePlantIsTheIdealOne) {
  const Scenario absent = parseScenario(kGood, "good.yaml");
  const Scenario named = parseScenario(testing::replaceOnce(kGood, "seed: 7", "seed: 7, profile: ideal"), "named.yaml");
  const PlantProfileDefaults ideal = plantProfileDefaults(PlantProfile::kIdeal);
  for (const Scenario* s : {&absent, &named}) {
    EXPECT_EQ(s->profile, PlantProfile::kIdeal);
    EXPECT_EQ(s->plant.shape_time_constant_s, ideal.plant.shape_time_constant_s);
    EXPECT_EQ(s->plant.disturbance_force_n, ideal.plant.disturbance_force_n);
    EXPECT_EQ(s->camera.noise_grey, ideal.camera.noise_grey);
    EXPECT_EQ(s->tracker_noise_m, ideal.tracker_noise_m);
  }
  // The ideal profile is the plant, renderer and estimator noise Ferro had before profiles.
  EXPECT_EQ(ideal.plant.shape_time_constant_s, PlantSettings{}.shape_time_constant_s);
  EXPECT_EQ(ideal.camera.blur_sigma_px, sim::SimCameraSettings{}.blur_sigma_px);
  EXPECT_EQ(ideal.latency_cycles, 1);
  EXPECT_DOUBLE_EQ(ideal.camera_noise_m, 5e-5);
  EXPECT_DOUBLE_EQ(ideal.tracker_noise_m, 1e-5);
}

TEST(ScenarioTest, ThePaperProfileSetsItsPlantItsLatencyAndThePaperRigsIdentifiedDrag) {
  const std::string paper =
      testing::replaceOnce(kGood, "seed: 7, camera_noise_mm: 0.05, latency_cycles: 1", "profile: paper, seed: 7");
  const Scenario s = parseScenario(paper, "paper.yaml");
  const PlantProfileDefaults defaults = plantProfileDefaults(PlantProfile::kPaper);
  EXPECT_EQ(s.profile, PlantProfile::kPaper);
  EXPECT_EQ(s.plant.seed, 7u);
  EXPECT_EQ(s.plant.pinning_static_force_n, paperPlantSettings().pinning_static_force_n);
  EXPECT_GT(s.plant.pinning_static_force_n, 0.0);
  EXPECT_EQ(s.latency_cycles, defaults.latency_cycles);
  EXPECT_GT(s.latency_cycles, 1);
  ASSERT_TRUE(defaults.paper_rig_drag_n_s_per_m);
  EXPECT_EQ(s.rig.droplet.drag_n_s_per_m, *defaults.paper_rig_drag_n_s_per_m);
  EXPECT_NE(s.rig.droplet.drag_n_s_per_m, loadRig("paper").droplet.drag_n_s_per_m);
  // A key of the file applies on top of its profile.
  const Scenario tuned =
      parseScenario(testing::replaceOnce(paper, "seed: 7", "seed: 7, pinning_static_force_n: 1.0e-6"), "t.yaml");
  EXPECT_EQ(tuned.plant.pinning_static_force_n, 1e-6);
  // A profile given from outside replaces the file's; the file's own keys still apply.
  const Scenario replaced = parseScenario(kGood, "good.yaml", PlantProfile::kPaper);
  EXPECT_EQ(replaced.profile, PlantProfile::kPaper);
  EXPECT_EQ(replaced.latency_cycles, 1);
  EXPECT_EQ(replaced.plant.pinning_static_force_n, paperPlantSettings().pinning_static_force_n);
  EXPECT_EQ(parseScenario(paper, "paper.yaml", PlantProfile::kIdeal).profile, PlantProfile::kIdeal);
}

TEST(ScenarioTest, ThePaperProfilesDragIsThePaperRigsAlone) {
  // A rig file of one's own states its own identified drag.
  const std::filesystem::path rig = std::filesystem::temp_directory_path() / "ferro_scenario_own_rig.yaml";
  std::filesystem::copy_file(std::string(FERRO_SOURCE_DIR) + "/config/rig-paper.yaml", rig,
                             std::filesystem::copy_options::overwrite_existing);
  const Scenario s =
      parseScenario(testing::replaceOnce(testing::replaceOnce(kGood, "rig: paper", "rig: " + rig.string()), "seed: 7",
                                         "profile: paper, seed: 7"),
                    "own.yaml");
  EXPECT_EQ(s.rig.droplet.drag_n_s_per_m, loadRig("paper").droplet.drag_n_s_per_m);
}

TEST(ScenarioTest, AllShippedScenariosLoad) {
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(FERRO_SOURCE_DIR) + "/scenarios")) {
    if (entry.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW(loadScenario(entry.path().string())) << entry.path();
    ++count;
  }
  EXPECT_GE(count, 6);
}

struct BadScenario {
  std::string from, to, key, expected;
};

void PrintTo(const BadScenario& bad, std::ostream* os) { *os << bad.key << ": " << bad.expected; }

class BadScenarioTest : public ::testing::TestWithParam<BadScenario> {};

TEST_P(BadScenarioTest, IsRejectedNamingFileAndKey) {
  const BadScenario& bad = GetParam();
  testing::expectScenarioRefused(testing::replaceOnce(kGood, bad.from, bad.to), bad.key, bad.expected);
}

INSTANTIATE_TEST_SUITE_P(
    Scenario, BadScenarioTest,
    ::testing::Values(
        BadScenario{"duration_s: 4", "duration_s: 4\ncolour: red", "colour", "unknown key"},
        BadScenario{"duration_s: 4", "duration_s: four", "duration_s", "expected a number"},
        BadScenario{"duration_s: 4", "duration_s: -1", "duration_s", "expected a number in"},
        BadScenario{"settle_s: 1", "settle_s: 5", "settle_s", "less than duration_s"},
        BadScenario{"rig: paper", "rig: nosuchrig", "rig", "cannot load the rig"},
        BadScenario{"kind: track", "kind: dance", "task.kind", "track | transport"},
        BadScenario{"kind: circle", "kind: spiral", "task.path.kind", "circle | line | polyline"},
        BadScenario{"omega_rad_s: 0.2}", "omega_rad_s: 0.2, speed_mm_s: 2}", "task.path.omega_rad_s", "exactly one"},
        BadScenario{"omega_rad_s: 0.2}", "omega_rad_s: 0}", "task.path.omega_rad_s", "non-zero"},
        BadScenario{"diameter_mm: 26.4", "diametre_mm: 26.4", "task.path.diametre_mm",
                    "unknown key; did you mean 'diameter_mm'?"},
        BadScenario{"mode: tangential", "mode: sideways", "task.deformation.mode", "none | radial"},
        BadScenario{"sigma: 1.8", "sigma: 9", "task.deformation.sigma", "expected a number in"},
        BadScenario{"sigma: 1.8", "sigma: 1", "task.deformation.sigma", "expected more than 1"},
        // Issue 17: the tolerances.
        BadScenario{"sigma: 1.8", "sigma: 1.8, tolerance_deg: 0", "task.deformation.tolerance_deg",
                    "expected a number in [0.1, 45]"},
        BadScenario{"sigma: 1.8", "sigma: 1.8, tolerance_deg: 60", "task.deformation.tolerance_deg",
                    "expected a number in [0.1, 45]"},
        BadScenario{"sigma: 1.8", "sigma: 1.8, sigma_tolerance: 0", "task.deformation.sigma_tolerance",
                    "expected a number in"},
        BadScenario{"sigma: 1.8", "sigma: 3.8, sigma_tolerance: 0.3", "task.deformation.sigma_tolerance",
                    "must stay below the rig's sigma_max"},
        BadScenario{"mode: tangential, sigma: 1.8", "mode: none, tolerance_deg: 3", "task.deformation.tolerance_deg",
                    "unknown key"},
        BadScenario{"droplet_mm: [13.2, 0]", "droplet_mm: [50, 0]", "initial.droplet_mm", "inside the dish"},
        BadScenario{"droplet_mm: [13.2, 0]", "droplet_mm: [13.2]", "initial.droplet_mm", "pair"},
        BadScenario{"disabled_coils: [2]", "disabled_coils: [6]", "plant.disabled_coils[0]",
                    "expected a number in [1, 5]"},
        BadScenario{"latency_cycles: 1", "latency_cycles: 1.5", "plant.latency_cycles", "whole number"},
        BadScenario{"seed: 7", "sed: 7", "plant.sed", "unknown key; did you mean 'seed'?"},
        // Issue 18: every one of these was accepted before.
        BadScenario{"name: t", "name: ../../../victim", "name", "letters, digits"},
        BadScenario{"name: t", "name: runs/x", "name", "letters, digits"},
        BadScenario{"name: t", "name: .hidden", "name", "not starting with '.'"},
        BadScenario{"name: t", "name: \"caf\\x01\"", "name", "not UTF-8 text (or is a control character)"},
        BadScenario{"duration_s: 4", "duration_s: 4\nduration_s: 5", "duration_s", "given twice (lines 3 and 4)"},
        BadScenario{"duration_s: 4\nsettle_s: 1", "duration_s: 0.005\nsettle_s: 0", "duration_s",
                    "expected 1 to 500000 control cycles of 20 ms, got 0"},
        BadScenario{"duration_s: 4", "duration_s: 99999", "duration_s", "control cycles"},
        BadScenario{"disabled_coils: [2]", "disabled_coils: [1, 1]", "plant.disabled_coils", "names coil 1 twice"},
        BadScenario{"disabled_coils: [2]", "disabled_coils: [1, 2, 3, 4]", "plant.disabled_coils",
                    "leaves 1 coils working; at least 2"},
        BadScenario{"diameter_mm: 26.4", "diameter_mm: 70", "task.path.diameter_mm", "circle inside the dish"},
        BadScenario{"center_mm: [0, 0]", "center_mm: [30, 0]", "task.path.diameter_mm", "circle inside the dish"},
        BadScenario{"seed: 7", "seed: [7]", "plant.seed", "expected a number in [0, 2147483647], got a list"},
        BadScenario{"seed: 7", "seed: -1", "plant.seed", "expected a number in [0, 2147483647]"},
        BadScenario{"swapped_coils: [[3, 5]]", "swapped_coils: [[3, 6]]", "plant.swapped_coils[0]",
                    "expected a number in [1, 5]"},
        BadScenario{"swapped_coils: [[3, 5]]", "swapped_coils: [[3, 3]]", "plant.swapped_coils",
                    "swaps coil 3 with itself"},
        BadScenario{"swapped_coils: [[3, 5]]", "swapped_coils: [[3, 5], [1, 5]]", "plant.swapped_coils",
                    "names coil 5 in more than one pair"},
        BadScenario{"swapped_coils: [[3, 5]]", "swapped_coils: [3, 5]", "plant.swapped_coils[0]",
                    "expected a pair of whole numbers"},
        BadScenario{"swapped_coils: [[3, 5]]", "swapped_coils: [[3, 4.5]]", "plant.swapped_coils[0]", "whole numbers"},
        BadScenario{"inverted_coils: [1]", "inverted_coils: [2, 2]", "plant.inverted_coils", "names coil 2 twice"},
        BadScenario{"inverted_coils: [1]", "inverted_coils: [0]", "plant.inverted_coils[0]",
                    "expected a number in [1, 5]"},
        // Issue 19: the plant profile.
        BadScenario{"seed: 7", "seed: 7, profile: realistic", "plant.profile", "ideal"},
        BadScenario{"seed: 7", "seed: 7, profile: [ideal]", "plant.profile", "expected a string, got a list"},
        BadScenario{"seed: 7", "seed: 7, pinning_sliding_force_n: 2.0e-6", "plant.pinning_sliding_force_n",
                    "expected at most pinning_static_force_n"},
        BadScenario{"seed: 7", "seed: 7, pinning_static_force_n: -1.0e-6", "plant.pinning_static_force_n",
                    "expected a number in"},
        BadScenario{"seed: 7", "seed: 7, pinning_heterogeneity: 3", "plant.pinning_heterogeneity",
                    "expected a number in"},
        BadScenario{"seed: 7", "seed: 7, floor_correlation_length_mm: 0", "plant.floor_correlation_length_mm",
                    "expected a number in"},
        BadScenario{"seed: 7", "seed: 7, taper_gain: -1", "plant.taper_gain", "expected a number in"},
        BadScenario{"seed: 7", "seed: 7, drag_scale: 0", "plant.drag_scale", "expected a number in [0.1, 10]"},
        BadScenario{"seed: 7", "seed: 7, force_scale: 20", "plant.force_scale", "expected a number in [0.1, 10]"},
        BadScenario{"seed: 7", "seed: 7, volume_change_per_s: -0.02", "plant.volume_change_per_s",
                    "expected a number in [-0.01, 0.01]"}),
    // Names from the key and the index: gtest would otherwise print the struct's bytes.
    [](const ::testing::TestParamInfo<BadScenario>& param_info) {
      std::string name = param_info.param.key + "_" + std::to_string(param_info.index);
      for (char& c : name) {
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      }
      return name;
    });

TEST(ScenarioTest, TheAxisToleranceIsFiveDegreesUnlessTheScenarioSaysAndSigmaHasNoneUnlessItSays) {
  const Scenario plain = parseScenario(kGood, "good.yaml");
  EXPECT_NEAR(plain.deformation.tolerance_rad, 5.0 * M_PI / 180.0, 1e-12);
  EXPECT_EQ(plain.deformation.sigma_tolerance, 0.0);
  const Scenario stated = parseScenario(
      testing::replaceOnce(kGood, "sigma: 1.8}", "sigma: 1.8, tolerance_deg: 2.5, sigma_tolerance: 0.15}"), "t.yaml");
  EXPECT_NEAR(stated.deformation.tolerance_rad, 2.5 * M_PI / 180.0, 1e-12);
  EXPECT_DOUBLE_EQ(stated.deformation.sigma_tolerance, 0.15);
  // The reference hands them to the controllers with every sample that has a deformation.
  const control::Reference reference(stated.path, stated.deformation);
  EXPECT_NEAR(reference.sample(1.0).tolerance_rad, 2.5 * M_PI / 180.0, 1e-12);
  EXPECT_DOUBLE_EQ(reference.sample(1.0).sigma_tolerance, 0.15);
}

TEST(ScenarioTest, RadialDeformationNeedsACircle) {
  const std::string text = testing::replaceOnce(
      testing::replaceOnce(kGood, "{kind: circle, center_mm: [0, 0], diameter_mm: 26.4, omega_rad_s: 0.2}",
                           "{kind: line, from_mm: [0, 0], to_mm: [10, 0], speed_mm_s: 2}"),
      "mode: tangential", "mode: radial");
  try {
    parseScenario(text, "radial.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "task.deformation.mode");
  }
}

TEST(ScenarioTest, LinesAndPolylinesMustLieInTheDish) {
  const std::string line =
      testing::replaceOnce(kGood, "{kind: circle, center_mm: [0, 0], diameter_mm: 26.4, omega_rad_s: 0.2}",
                           "{kind: line, from_mm: [0, 0], to_mm: [40, 0], speed_mm_s: 2}");
  const std::string polyline =
      testing::replaceOnce(kGood, "{kind: circle, center_mm: [0, 0], diameter_mm: 26.4, omega_rad_s: 0.2}",
                           "{kind: polyline, points_mm: [[0, 0], [10, 0], [10, 36]], speed_mm_s: 2}");
  for (const auto& [text, key] : {std::pair{line, "task.path.to_mm"}, std::pair{polyline, "task.path.points_mm"}}) {
    try {
      parseScenario(
          testing::replaceOnce(text, "deformation: {mode: tangential, sigma: 1.8}", "deformation: {mode: none}"),
          "p.yaml");
      FAIL() << key;
    } catch (const ConfigError& e) {
      EXPECT_EQ(e.key(), key) << e.what();
      EXPECT_NE(std::string(e.what()).find("inside the dish"), std::string::npos) << e.what();
    }
  }
}

TEST(ScenarioTest, ABallStartingInsideTheDropletIsRefused) {
  const std::string transport = R"(name: t
duration_s: 4
task:
  kind: transport
  path: {kind: line, from_mm: [-10, 0], to_mm: [10, 0], speed_mm_s: 1}
initial: {droplet_mm: [-11, 0], ball_mm: [-10, 0]}
)";
  try {
    parseScenario(transport, "t.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.key(), "initial.ball_mm") << e.what();
    EXPECT_NE(std::string(e.what()).find("clear of the droplet (centres at least 3.5 mm apart)"), std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(
      parseScenario(testing::replaceOnce(transport, "droplet_mm: [-11, 0]", "droplet_mm: [-14, 0]"), "t.yaml"));
}

TEST(ScenarioTest, MissingFileIsAClearError) {
  try {
    loadScenario("/nonexistent/scenario.yaml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scenario.yaml"), std::string::npos);
  }
}

// Found by scenario_fuzz: a rig name longer than the file system allows made std::filesystem
// throw its own error through the parser.
TEST(ScenarioTest, NamesLongerThanTheFileSystemAllowsAreInputErrors) {
  const std::string too_long(5000, 'x');
  EXPECT_THROW(parseScenario(testing::replaceOnce(kGood, "rig: paper", "rig: " + too_long), "long.yaml"), ConfigError);
  EXPECT_THROW(scenarioFiles(too_long, {"paper-"}, "a test"), InputError);
}

TEST(ScenarioTest, AScenarioFolderIsListedInOrderOfItsGroups) {
  const std::filesystem::path dir = std::filesystem::path(::testing::TempDir()) / "scenario_groups";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "paper-folder.yaml");
  for (const char* name : {"paper-b.yaml", "paper-a.yaml", "other-a.yaml", "paper-c.txt"}) {
    std::ofstream(dir / name) << kGood;
  }
  const std::vector<std::string> files = scenarioFiles(dir.string(), {"paper-", "other-"}, "a test");
  ASSERT_EQ(files.size(), 3u);
  EXPECT_EQ(std::filesystem::path(files[0]).filename(), "paper-a.yaml");
  EXPECT_EQ(std::filesystem::path(files[1]).filename(), "paper-b.yaml");
  EXPECT_EQ(std::filesystem::path(files[2]).filename(), "other-a.yaml");
  EXPECT_THROW(scenarioFiles(dir.string(), {"none-"}, "a test"), InputError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ferro::app
