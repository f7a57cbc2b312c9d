// The `paper` profile's contract: the paper's PID on the paper's 0.2 rad/s circle (IV.B, Fig. 6),
// camera in the loop, seed fixed, errs per axis within the band fitted to the paper's "generally
// within 0.6 mm" (docs/plant.md, "Fitted to the paper"); on the `ideal` profile it does not.

#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/test_support.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/app/simulation.hpp"

namespace ferro::app {
namespace {

/// The fitted band of the per-axis max error on this circle [mm].
constexpr double kBandLowMm = 0.45;
constexpr double kBandHighMm = 0.75;

double pidAxisMaxMm(PlantProfile profile, const std::string& dir) {
  const Scenario scenario =
      loadScenario(std::string(FERRO_SOURCE_DIR) + "/scenarios/paper-circle-w02-none.yaml", profile);
  SimulationOptions options;
  options.controller = "pid";
  options.out_dir = testing::freshDir(dir).string();
  const nlohmann::json summary = runSimulation(scenario, options).summary;
  EXPECT_EQ(summary["stop"], "completed");
  EXPECT_EQ(summary["provenance"]["plant_profile"], toString(profile));
  return summary["droplet_error_mm"]["axis_max"].get<double>();
}

TEST(PaperProfileTest, ThePapersPidOnTheSlowCircleErrsPerAxisWithinTheFittedBand) {
  const double paper = pidAxisMaxMm(PlantProfile::kPaper, "paper_profile_band");
  EXPECT_GE(paper, kBandLowMm);
  EXPECT_LE(paper, kBandHighMm);
  EXPECT_LT(pidAxisMaxMm(PlantProfile::kIdeal, "paper_profile_ideal"), kBandLowMm);
}

}  // namespace
}  // namespace ferro::app
