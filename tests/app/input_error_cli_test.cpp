// Exit code 2 is bad input and only that (docs/architecture.md, "Errors"): each case here is
// input that used to reach a library's precondition before any reader had refused it, and so
// was reported as an internal error; each is now refused where it is read, naming the key.

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "app/test_support.hpp"

namespace ferro::app {
namespace {

using testing::contains;

namespace fs = std::filesystem;

std::string transportScenario() { return std::string(FERRO_SOURCE_DIR) + "/scenarios/paper-transport-line.yaml"; }

void expectBadInput(const testing::ProcessResult& r, const std::string& names) {
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(contains(r.output, names)) << r.output;
  EXPECT_FALSE(contains(r.output, "internal error")) << r.output;
}

TEST(InputErrorCliTest, ABadScenarioExitsTwoNamingItsKey) {
  const fs::path dir = testing::freshDir("input_error_scenario");
  const std::string scenario = testing::writeFile(dir / "round.yaml", R"(name: round
duration_s: 1
task:
  kind: track
  path: {kind: circle, center_mm: [0, 0], diameter_mm: 26.4, omega_rad_s: 0.2}
  deformation: {mode: tangential, sigma: 1}
initial: {droplet_mm: [13.2, 0]}
)");
  for (const char* controller : {"pid", "nmpc"}) {
    expectBadInput(testing::runFerro("sim " + scenario + " --controller " + controller + " --no-camera --out " +
                                     (dir / "out").string()),
                   scenario + ": key 'task.deformation.sigma': expected more than 1");
  }
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(InputErrorCliTest, TransportSettingsTheControllersCannotUseExitTwoNamingTheKey) {
  const fs::path dir = testing::freshDir("input_error_settings");
  const std::string detach = testing::writeFile(dir / "detach.yaml", "transport:\n  approach: {detach_gap_mm: 0.5}\n");
  const std::string push = testing::writeFile(dir / "push.yaml", "transport:\n  approach: {push_sigma: 50}\n");
  for (const char* controller : {"pid", "nmpc"}) {
    const std::string run = "sim " + transportScenario() + " --controller " + controller + " --no-camera --out " +
                            (dir / "out").string() + " --settings ";
    expectBadInput(testing::runFerro(run + detach),
                   detach + ": key 'transport.approach.detach_gap_mm': expected more than staging_gap_mm");
    expectBadInput(testing::runFerro(run + push), push + ": key 'transport.approach.push_sigma': expected less than 4");
  }
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(InputErrorCliTest, APlantThatCannotBeSimulatedExitsTwoNamingTheScenariosKey) {
  const fs::path dir = testing::freshDir("input_error_plant");
  const std::string out = " --no-camera --controller pid --out " + (dir / "out").string();
  const auto transport = [&](const std::string& file, const std::string& path, const std::string& plant) {
    return testing::writeFile(dir / file, "name: t\nduration_s: 1\ntask:\n  kind: transport\n  path: " + path +
                                              "\ninitial: {droplet_mm: [-5, 8], ball_mm: [0, 0]}\nplant: " + plant +
                                              "\n");
  };
  const std::string line = "{kind: line, from_mm: [0, 0], to_mm: [10, 0], speed_mm_s: 1}";
  const std::string endless =
      transport("endless.yaml", "{kind: circle, center_mm: [0, 0], diameter_mm: 20, omega_rad_s: 0.2}", "{}");
  expectBadInput(testing::runFerro("sim " + endless + out), endless + ": key 'task.path.laps': expected laps > 0");
  const std::string coarse = transport("coarse.yaml", line, "{substep_ms: 20}");
  expectBadInput(testing::runFerro("sim " + coarse + out), coarse + ": key 'plant.substep_ms': expected less than");
  // Seed 3 draws a negative strength for coil 5 at this calibration error; seed 1 does not, so
  // the file reads and it is --seed that makes the plant impossible.
  const std::string erroneous = transport("erroneous.yaml", line, "{calibration_error: 0.5, seed: 1}");
  expectBadInput(testing::runFerro("sim " + erroneous + " --seed 3" + out),
                 erroneous + ": key 'plant.calibration_error': 0.5 with seed 3 gives coil 5");
  EXPECT_FALSE(fs::exists(dir / "out"));
}

}  // namespace
}  // namespace ferro::app
