// The interlocks that end a simulated run which has lost its task, as `ferro sim` reports
// them: the droplet too far from its reference for too long (tracking_lost), the droplet
// outside the dish's usable radius (workspace), a transport whose ball was not delivered
// (incomplete). Each exits 1 and ends log.csv with zero currents.

#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/test_support.hpp"

namespace ferro::app {
namespace {

using nlohmann::json;

struct Stopped {
  testing::ProcessResult run;
  json summary;
  testing::LogRow last;
};

Stopped simulate(const std::string& name, const std::string& yaml, const std::string& options) {
  const std::filesystem::path dir = testing::freshDir(name);
  const std::string scenario = testing::writeFile(dir / "s.yaml", yaml);
  Stopped s;
  s.run = testing::runFerro("sim " + scenario + " " + options + " --out " + (dir / "run").string());
  s.summary = json::parse(std::ifstream(dir / "run" / "summary.json"));
  const std::vector<std::string> rows = testing::lines(dir / "run" / "log.csv");
  s.last = testing::LogRow{splitCsvLine(rows.front()), splitCsvLine(rows.back())};
  return s;
}

TEST(InterlockCliTest, ADropletTooFarFromItsReferenceStopsTheRunAsTrackingLost) {
  // No controller keeps within 10 µm of a moving circle for a second.
  const Stopped s = simulate("interlock_tracking", R"(name: tight
duration_s: 5
max_tracking_error_mm: 0.01
max_tracking_error_s: 0.5
task:
  kind: track
  path: {kind: circle, center_mm: [0, 0], diameter_mm: 26.4, omega_rad_s: 0.4}
initial: {droplet_mm: [13.2, 0]}
)",
                             "--controller pid --no-camera");
  EXPECT_EQ(s.run.exit_code, 1) << s.run.output;
  EXPECT_EQ(s.summary["stop"], "tracking_lost");
  EXPECT_NE(s.summary["stop_message"].get<std::string>().find("0.01 mm from its reference"), std::string::npos);
  EXPECT_LT(s.summary["cycles"].get<int>(), 50);
  EXPECT_EQ(s.last["stop"], "tracking_lost");
  EXPECT_TRUE(s.last.currentsAreZero());
  EXPECT_NE(s.run.output.find("tracking_lost"), std::string::npos) << s.run.output;
}

TEST(InterlockCliTest, AReferenceBeyondTheDishsUsableRadiusStopsTheRunAsWorkspace) {
  // 30 mm is usable (the dish's 35 mm less the droplet's reach at sigma_max, 2.5 mm · √4); the
  // line ends at 34, where the rim holds the droplet.
  const Stopped s = simulate("interlock_workspace", R"(name: to-the-wall
duration_s: 6
task:
  kind: track
  path: {kind: line, from_mm: [28, 0], to_mm: [34, 0], speed_mm_s: 2}
initial: {droplet_mm: [28, 0]}
)",
                             "--no-camera");
  EXPECT_EQ(s.run.exit_code, 1) << s.run.output;
  EXPECT_EQ(s.summary["stop"], "workspace");
  EXPECT_EQ(s.last["stop"], "workspace");
  EXPECT_TRUE(s.last.currentsAreZero());
  EXPECT_GT(std::stod(s.last["est_x_mm"]), 30.0);
}

TEST(InterlockCliTest, ATransportWhoseBallWasNotDeliveredIsIncomplete) {
  const Stopped s = simulate("interlock_incomplete", R"(name: too-short
duration_s: 2
task:
  kind: transport
  path: {kind: line, from_mm: [-10, 0], to_mm: [10, 0], speed_mm_s: 2}
initial: {droplet_mm: [-14, 0], ball_mm: [-10, 0]}
)",
                             "--controller pid --no-camera");
  EXPECT_EQ(s.run.exit_code, 1) << s.run.output;
  EXPECT_EQ(s.summary["stop"], "incomplete");
  EXPECT_EQ(s.summary["completed"], false);
  EXPECT_NE(s.summary["stop_message"].get<std::string>().find("not delivered"), std::string::npos);
}

}  // namespace
}  // namespace ferro::app
