// The command-line contract: help, exit codes and messages for bad input.

#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "app/test_support.hpp"

namespace ferro::app {
namespace {

using testing::contains;

using testing::runFerro;

TEST(CliTest, HelpListsTheSubcommands) {
  const auto r = runFerro("--help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_TRUE(contains(r.output, "sim")) << r.output;
}

TEST(CliTest, SimHelpListsItsOptions) {
  const auto r = runFerro("sim --help");
  EXPECT_EQ(r.exit_code, 0);
  for (const char* option : {"--controller", "--seed", "--out"}) EXPECT_TRUE(contains(r.output, option)) << option;
}

TEST(CliTest, NoSubcommandIsAnError) { EXPECT_EQ(runFerro("").exit_code, 2); }

TEST(CliTest, UnknownControllerExitsTwo) {
  const auto r =
      runFerro("sim " + std::string(FERRO_SOURCE_DIR) + "/scenarios/paper-circle-w02-none.yaml --controller magic");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.output, "magic")) << r.output;
}

TEST(CliTest, UnknownPlantProfileExitsTwo) {
  const auto r =
      runFerro("sim " + std::string(FERRO_SOURCE_DIR) + "/scenarios/paper-circle-w02-none.yaml --profile realistic");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.output, "--profile")) << r.output;
}

TEST(CliTest, MissingScenarioExitsTwoNamingTheFile) {
  const auto r = runFerro("sim /nonexistent/thing.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.output, "/nonexistent/thing.yaml")) << r.output;
}

TEST(CliTest, BadScenarioExitsTwoNamingFileAndKeyAndWritesNothing) {
  const auto dir = testing::freshDir("cli_bad");
  const std::string file = testing::writeFile(dir / "bad.yaml", R"(name: bad
duration_s: 2
task: {kind: track, path: {kind: circle, center_mm: [0, 0], diameter_mm: 26.4, omega_rad_s: 0.2}}
initial: {droplet_mm: [13.2, 0]}
plant: {camera_noise_mm: lots}
)");
  const auto r = runFerro("sim " + file + " --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.output, file)) << r.output;
  EXPECT_TRUE(contains(r.output, "plant.camera_noise_mm")) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "log.csv"));
}

TEST(CliTest, BadSeedExitsTwo) {
  const auto r =
      runFerro("sim " + std::string(FERRO_SOURCE_DIR) + "/scenarios/paper-circle-w02-none.yaml --seed minus");
  EXPECT_EQ(r.exit_code, 2);
}

TEST(CliTest, SimRunsAndWritesLogAndSummary) {
  const auto dir = testing::freshDir("cli_run");
  const std::string file = testing::writeFile(dir / "s.yaml", R"(name: cli
duration_s: 1
task: {kind: track, path: {kind: circle, center_mm: [0, 0], diameter_mm: 26.4, omega_rad_s: 0.2}}
initial: {droplet_mm: [13.2, 0]}
)");
  const auto r = runFerro("sim " + file + " --controller pid --seed 4 --out " + (dir / "out").string());
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "log.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "summary.json"));
}

}  // namespace
}  // namespace ferro::app
