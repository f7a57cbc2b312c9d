// Scenario files: the shipped paper scenarios load, and bad ones are rejected naming file and key.

#include <cctype>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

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

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return text.replace(pos, from.size(), to);
}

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
  EXPECT_TRUE(parseScenario(replace(replace(kGood, "swapped_coils: [[3, 5]], ", ""), ", inverted_coils: [1]", ""), "g.yaml")
                  .plant.swapped_coils.empty());
  EXPECT_EQ(s.plant.drag_scale, 1.0);
  EXPECT_EQ(s.plant.force_scale, 1.0);
}

TEST(ScenarioTest, ThePlantsTrueDragAndForceCanDifferFromTheRigs) {
  const Scenario s = parseScenario(replace(kGood, "inverted_coils: [1]}", "inverted_coils: [1], drag_scale: 1.4, force_scale: 0.6}"), "scaled.yaml");
  EXPECT_EQ(s.plant.drag_scale, 1.4);
  EXPECT_EQ(s.plant.force_scale, 0.6);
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
  try {
    parseScenario(replace(kGood, bad.from, bad.to), "bad.yaml");
    FAIL() << "accepted " << bad.to;
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), "bad.yaml");
    EXPECT_EQ(e.key(), bad.key) << e.what();
    EXPECT_NE(std::string(e.what()).find(bad.expected), std::string::npos) << e.what();
  }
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
        BadScenario{"diameter_mm: 26.4", "diametre_mm: 26.4", "task.path.diametre_mm", "unknown key; did you mean 'diameter_mm'?"},
        BadScenario{"mode: tangential", "mode: sideways", "task.deformation.mode", "none | radial"},
        BadScenario{"sigma: 1.8", "sigma: 9", "task.deformation.sigma", "expected a number in"},
        BadScenario{"sigma: 1.8", "sigma: 1", "task.deformation.sigma", "expected more than 1"},
        BadScenario{"droplet_mm: [13.2, 0]", "droplet_mm: [50, 0]", "initial.droplet_mm", "inside the dish"},
        BadScenario{"droplet_mm: [13.2, 0]", "droplet_mm: [13.2]", "initial.droplet_mm", "pair"},
        BadScenario{"disabled_coils: [2]", "disabled_coils: [6]", "plant.disabled_coils[0]", "expected a number in [1, 5]"},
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
        BadScenario{"swapped_coils: [[3, 5]]", "swapped_coils: [[3, 6]]", "plant.swapped_coils[0]", "expected a number in [1, 5]"},
        BadScenario{"swapped_coils: [[3, 5]]", "swapped_coils: [[3, 3]]", "plant.swapped_coils", "swaps coil 3 with itself"},
        BadScenario{"swapped_coils: [[3, 5]]", "swapped_coils: [[3, 5], [1, 5]]", "plant.swapped_coils",
                    "names coil 5 in more than one pair"},
        BadScenario{"swapped_coils: [[3, 5]]", "swapped_coils: [3, 5]", "plant.swapped_coils[0]", "expected a pair of whole numbers"},
        BadScenario{"swapped_coils: [[3, 5]]", "swapped_coils: [[3, 4.5]]", "plant.swapped_coils[0]", "whole numbers"},
        BadScenario{"inverted_coils: [1]", "inverted_coils: [2, 2]", "plant.inverted_coils", "names coil 2 twice"},
        BadScenario{"inverted_coils: [1]", "inverted_coils: [0]", "plant.inverted_coils[0]", "expected a number in [1, 5]"},
        BadScenario{"seed: 7", "seed: 7, drag_scale: 0", "plant.drag_scale", "expected a number in [0.1, 10]"},
        BadScenario{"seed: 7", "seed: 7, force_scale: 20", "plant.force_scale", "expected a number in [0.1, 10]"}),
    // Names from the key and the index: gtest would otherwise print the struct's bytes.
    [](const ::testing::TestParamInfo<BadScenario>& param_info) {
      std::string name = param_info.param.key + "_" + std::to_string(param_info.index);
      for (char& c : name) {
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      }
      return name;
    });

TEST(ScenarioTest, RadialDeformationNeedsACircle) {
  const std::string text = replace(replace(kGood, "{kind: circle, center_mm: [0, 0], diameter_mm: 26.4, omega_rad_s: 0.2}",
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
  const std::string line = replace(kGood, "{kind: circle, center_mm: [0, 0], diameter_mm: 26.4, omega_rad_s: 0.2}",
                                   "{kind: line, from_mm: [0, 0], to_mm: [40, 0], speed_mm_s: 2}");
  const std::string polyline = replace(kGood, "{kind: circle, center_mm: [0, 0], diameter_mm: 26.4, omega_rad_s: 0.2}",
                                       "{kind: polyline, points_mm: [[0, 0], [10, 0], [10, 36]], speed_mm_s: 2}");
  for (const auto& [text, key] : {std::pair{line, "task.path.to_mm"}, std::pair{polyline, "task.path.points_mm"}}) {
    try {
      parseScenario(replace(text, "deformation: {mode: tangential, sigma: 1.8}", "deformation: {mode: none}"), "p.yaml");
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
  EXPECT_NO_THROW(parseScenario(replace(transport, "droplet_mm: [-11, 0]", "droplet_mm: [-14, 0]"), "t.yaml"));
}

TEST(ScenarioTest, EveryShippedScenarioStillLoads) {
  for (const auto& entry : std::filesystem::directory_iterator(std::string(FERRO_SOURCE_DIR) + "/scenarios")) {
    EXPECT_NO_THROW(loadScenario(entry.path().string())) << entry.path();
  }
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
  EXPECT_THROW(parseScenario(replace(kGood, "rig: paper", "rig: " + too_long), "long.yaml"), ConfigError);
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
