// End to end: short paper scenarios with the PID baseline and the NMPC on the simulated rig,
// camera in the loop.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/test_support.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/app/simulation.hpp"
#include "ferro/app/summary_text.hpp"

namespace ferro::app {
namespace {

const char* const kShortCircle = R"(name: short-circle
rig: paper
duration_s: 8
settle_s: 2
task:
  kind: track
  path: {kind: circle, center_mm: [0, 0], diameter_mm: 26.4, omega_rad_s: 0.2}
  deformation: {mode: %MODE%}
initial: {droplet_mm: [13.2, 0]}
plant: {seed: 3, camera_noise_mm: 0.05, latency_cycles: 1}
)";

Scenario shortCircle(const std::string& mode, const std::string& disabled_coils = "[]") {
  std::string text = kShortCircle;
  text.replace(text.find("%MODE%"), 6, mode);
  text.replace(text.find("latency_cycles: 1}"), 18, "latency_cycles: 1, disabled_coils: " + disabled_coils + "}");
  return parseScenario(text, "short-circle.yaml");
}

/// The largest |value| in column `column` of a log.csv over the rows from time `from_s` on.
double largestAbsAfter(const std::filesystem::path& log_path, const std::string& column, double from_s) {
  const std::vector<std::string> log = testing::lines(log_path);
  const std::vector<std::string> header = splitCsvLine(log.at(0));
  double largest = 0.0;
  int rows = 0;
  for (std::size_t i = 1; i < log.size(); ++i) {
    const testing::LogRow row{header, splitCsvLine(log[i])};
    if (std::stod(row["t_s"]) < from_s) continue;
    largest = std::max(largest, std::abs(std::stod(row[column])));
    ++rows;
  }
  return rows > 0 ? largest : std::nan("");
}

nlohmann::json run(const Scenario& scenario, const std::string& dir) {
  SimulationOptions options;
  options.controller = "pid";
  options.out_dir = testing::freshDir(dir).string();
  return runSimulation(scenario, options).summary;
}

TEST(SimulationTest, PidFollowsTheShortPaperCircleWithBoundedError) {
  const nlohmann::json s = run(shortCircle("none"), "sim_none");
  EXPECT_EQ(s["cycles"], 400);
  EXPECT_LT(s["droplet_error_mm"]["rms"].get<double>(), 1.0);
  EXPECT_LT(s["droplet_error_mm"]["max"].get<double>(), 2.0);
  EXPECT_LE(s["max_abs_current_a"].get<double>(), 2.5 + 1e-12);
  EXPECT_GT(s["mean_power_w"].get<double>(), 0.0);
  EXPECT_TRUE(s["angle_error_deg"]["rms"].is_null());
}

TEST(SimulationTest, WithDeformationTheAngleIsTrackedToo) {
  const nlohmann::json s = run(shortCircle("tangential, sigma: 1.8"), "sim_tangential");
  EXPECT_LT(s["droplet_error_mm"]["rms"].get<double>(), 1.5);
  ASSERT_FALSE(s["angle_error_deg"]["rms"].is_null());
  EXPECT_LT(s["angle_error_deg"]["rms"].get<double>(), 15.0);
}

/// The NMPC on the full plant, camera in the loop. Untimed, so that the bounds hold on a loaded
/// machine too (the timing is measured by `ferro bench`, not here).
nlohmann::json runNmpc(const Scenario& scenario, const std::string& dir) {
  SimulationOptions options;
  options.controller = "nmpc";
  options.settings.nmpc.time_budget_s = 10.0;
  options.out_dir = testing::freshDir(dir).string();
  return runSimulation(scenario, options).summary;
}

TEST(SimulationTest, NmpcFollowsTheShortPaperCircleFarCloserThanPid) {
  const nlohmann::json n = runNmpc(shortCircle("none"), "sim_nmpc_none");
  const nlohmann::json p = run(shortCircle("none"), "sim_pid_none");
  EXPECT_EQ(n["stop"], "completed");
  EXPECT_LT(n["droplet_error_mm"]["rms"].get<double>(), 0.08);
  EXPECT_LT(n["droplet_error_mm"]["max"].get<double>(), 0.25);
  EXPECT_LT(n["droplet_error_mm"]["rms"].get<double>(), 0.5 * p["droplet_error_mm"]["rms"].get<double>());
  EXPECT_LE(n["max_abs_current_a"].get<double>(), 2.5);
  EXPECT_EQ(n["fallbacks"], 0);
  EXPECT_TRUE(n["dead_coils"].empty()) << n["dead_coils"];
}

TEST(SimulationTest, ADeadCoilIsFoundAndTheNmpcPlansWithoutIt) {
  // Coil 2 has no current whatever it is commanded; the loop finds it from the driver's
  // measurements and takes it out of the NMPC's and the estimator's model.
  const nlohmann::json n = runNmpc(shortCircle("none", "[2]"), "sim_nmpc_dead_coil");
  EXPECT_EQ(n["stop"], "completed");
  ASSERT_EQ(n["dead_coils"].size(), 1u) << n["dead_coils"];
  EXPECT_EQ(n["dead_coils"][0]["coil"], 2);
  const double found_at = n["dead_coils"][0]["found_at_s"].get<double>();
  EXPECT_GE(found_at, 0.2);  // the time a coil must measure nothing
  EXPECT_LT(found_at, 1.0);
  EXPECT_NE(describeSummary(n).find("; coil 2 found dead at "), std::string::npos) << describeSummary(n);
  // Within a second it stops commanding current to that coil (the cost on current rates, not
  // the small one on power, sets how fast), and it tracks as well as with all five.
  const std::filesystem::path log =
      std::filesystem::temp_directory_path() / "ferro_test_sim_nmpc_dead_coil" / "log.csv";
  EXPECT_LT(largestAbsAfter(log, "i2_a", found_at + 1.0), 0.01);
  EXPECT_LT(n["droplet_error_mm"]["rms"].get<double>(), 0.08);
  EXPECT_LT(n["droplet_error_mm"]["max"].get<double>(), 0.25);
}

TEST(SimulationTest, NmpcKeepsTheLongAxisTangentialWhileTracking) {
  const nlohmann::json n = runNmpc(shortCircle("tangential, sigma: 2.0"), "sim_nmpc_tangential");
  EXPECT_LT(n["droplet_error_mm"]["rms"].get<double>(), 0.08);
  ASSERT_FALSE(n["angle_error_deg"]["rms"].is_null());
  EXPECT_LT(n["angle_error_deg"]["rms"].get<double>(), 3.0);
}

TEST(SimulationTest, TheTimeTheAxisWasOutsideItsToleranceIsReported) {
  // The same run measured against a tolerance no controller meets and one it always does; the
  // tracking run without a deformation has none.
  const nlohmann::json tight = run(shortCircle("tangential, sigma: 1.8, tolerance_deg: 0.1"), "sim_tolerance_tight");
  const nlohmann::json loose = run(shortCircle("tangential, sigma: 1.8, tolerance_deg: 45"), "sim_tolerance_loose");
  const double settled_s = 8.0 - 2.0;
  EXPECT_GT(tight["tolerance_violation_s"].get<double>(), 0.5 * settled_s);
  EXPECT_TRUE(testing::contains(describeSummary(tight), " (outside its tolerance for ")) << describeSummary(tight);
  EXPECT_FALSE(testing::contains(describeSummary(loose), "outside its tolerance")) << describeSummary(loose);
  EXPECT_LE(tight["tolerance_violation_s"].get<double>(), settled_s + 1e-9);
  EXPECT_EQ(loose["tolerance_violation_s"].get<double>(), 0.0);
  EXPECT_TRUE(run(shortCircle("none"), "sim_tolerance_none")["tolerance_violation_s"].is_null());
  // σ counts too when it has a tolerance: the PID's σ is not within 0.001 of its reference.
  const nlohmann::json sigma =
      run(shortCircle("tangential, sigma: 1.8, tolerance_deg: 45, sigma_tolerance: 0.001"), "sim_tolerance_sigma");
  EXPECT_GT(sigma["tolerance_violation_s"].get<double>(), 0.0);
}

TEST(SimulationTest, SummaryHasEveryKeyOfTheContract) {
  const nlohmann::json s = run(shortCircle("none"), "sim_keys");
  for (const char* key : {"scenario",
                          "controller",
                          "seed",
                          "duration_s",
                          "cycles",
                          "droplet_error_mm",
                          "angle_error_deg",
                          "tolerance_violation_s",
                          "ball_error_mm",
                          "ball_progress",
                          "completed",
                          "time_to_complete_s",
                          "ball_speed_mm_s",
                          "max_abs_current_a",
                          "mean_power_w",
                          "max_power_w",
                          "solve_ms",
                          "cycle_ms",
                          "deadline_misses",
                          "fallbacks",
                          "tracker_lost_cycles"}) {
    EXPECT_TRUE(s.contains(key)) << key;
  }
  for (const char* key : {"rms", "p95", "max"}) {
    EXPECT_TRUE(s["droplet_error_mm"].contains(key));
    EXPECT_TRUE(s["ball_error_mm"][key].is_null());  // no ball in a track task
  }
  for (const char* key : {"p50", "p99", "max"}) {
    EXPECT_TRUE(s["solve_ms"][key].is_number());
    EXPECT_TRUE(s["cycle_ms"][key].is_number());
  }
  EXPECT_TRUE(s["completed"].is_null());
  EXPECT_EQ(s["controller"], "pid");
  EXPECT_EQ(s["scenario"], "short-circle");
  EXPECT_EQ(s["seed"], 3);
  // The file on disk is the same summary.
  std::ifstream file(std::filesystem::temp_directory_path() / "ferro_test_sim_keys" / "summary.json");
  EXPECT_EQ(nlohmann::json::parse(file), s);
}

TEST(SimulationTest, LogHasTheContractColumnsAndOneRowPerCycle) {
  run(shortCircle("none"), "sim_log");
  std::ifstream log(std::filesystem::temp_directory_path() / "ferro_test_sim_log" / "log.csv");
  std::string header;
  std::getline(log, header);
  EXPECT_EQ(header.rfind("t_s,droplet_x_mm,droplet_y_mm,droplet_angle_deg,droplet_sigma,est_x_mm,est_y_mm,ball_x_mm,"
                         "ball_y_mm,ref_x_mm,ref_y_mm,i1_a,i2_a,i3_a,i4_a,i5_a,power_w,solve_ms,status",
                         0),
            0u)
      << header;
  int rows = 0;
  std::string line, last;
  while (std::getline(log, line)) {
    ++rows;
    last = line;
  }
  EXPECT_EQ(rows, 400);
  EXPECT_EQ(last.rfind("7.98", 0), 0u) << last;
}

TEST(SimulationTest, TheCommandedCurrentsComeBeforeTheGainsAndAreTheSentOnesWhenNothingStops) {
  const nlohmann::json summary = run(shortCircle("tangential, sigma: 1.8"), "sim_commanded");
  EXPECT_EQ(summary["dry_run"], false);
  const std::vector<std::string> log =
      testing::lines(std::filesystem::temp_directory_path() / "ferro_test_sim_commanded" / "log.csv");
  const std::vector<std::string> header = splitCsvLine(log.at(0));
  ASSERT_GE(header.size(), 12u);
  EXPECT_EQ(std::vector<std::string>(header.end() - 12, header.end()),
            (std::vector<std::string>{"cmd_i1_a", "cmd_i2_a", "cmd_i3_a", "cmd_i4_a", "cmd_i5_a", "mobility_gain",
                                      "drag_gain", "coil_gain_1", "coil_gain_2", "coil_gain_3", "coil_gain_4",
                                      "coil_gain_5"}));
  double largest = 0.0;
  for (std::size_t i = 1; i < log.size(); ++i) {
    const testing::LogRow row{header, splitCsvLine(log[i])};
    for (int c = 1; c <= 5; ++c) {
      const std::string n = std::to_string(c);
      EXPECT_EQ(row["cmd_i" + n + "_a"], row["i" + n + "_a"]) << "row " << i;
      largest = std::max(largest, std::abs(std::stod(row["i" + n + "_a"])));
    }
  }
  EXPECT_GT(largest, 0.5);
}

TEST(SimulationTest, TheTimingsAreTheLogsNumbersUnrounded) {
  // The tracking interlock stops this run within a second: its last row is the stop's.
  const Scenario scenario = parseScenario(R"(name: tight
duration_s: 5
max_tracking_error_mm: 0.01
max_tracking_error_s: 0.5
task: {kind: track, path: {kind: circle, center_mm: [0, 0], diameter_mm: 26.4, omega_rad_s: 0.4}}
initial: {droplet_mm: [13.2, 0]}
)",
                                          "tight.yaml");
  SimulationOptions options;
  options.controller = "pid";
  options.camera = false;
  options.out_dir = testing::freshDir("sim_timings").string();
  const SimulationResult result = runSimulation(scenario, options);
  ASSERT_EQ(result.summary["stop"], "tracking_lost");
  const std::vector<std::string> log = testing::lines(std::filesystem::path(options.out_dir) / "log.csv");
  const std::vector<std::string> header = splitCsvLine(log.at(0));
  const RunTimings& t = result.timings;
  ASSERT_EQ(t.cycle_ms.size(), log.size() - 1);
  std::size_t solve = 0;
  for (std::size_t i = 1; i < log.size(); ++i) {
    const testing::LogRow row{header, splitCsvLine(log[i])};
    EXPECT_NEAR(t.cycle_ms[i - 1], std::stod(row["cycle_ms"]), 5e-5) << "row " << i;  // the log keeps 4 decimals
    if (row["status"] == "safe_stop") continue;
    ASSERT_LT(solve, t.solves.size());
    EXPECT_NEAR(t.solves[solve].wall_ms, std::stod(row["solve_ms"]), 5e-5) << "row " << i;
    EXPECT_EQ(t.solves[solve].iterations, std::stoi(row["iterations"])) << "row " << i;
    EXPECT_DOUBLE_EQ(t.rest_ms[solve], t.cycle_ms[i - 1] - t.solves[solve].wall_ms) << "row " << i;
    ++solve;
  }
  EXPECT_EQ(solve, t.solves.size());
  EXPECT_EQ(t.rest_ms.size(), t.solves.size());
}

TEST(SimulationTest, SameSeedSameRunDifferentSeedDifferentRun) {
  Scenario a = shortCircle("none");
  const double e1 = run(a, "sim_seed_a")["droplet_error_mm"]["rms"];
  const double e2 = run(a, "sim_seed_b")["droplet_error_mm"]["rms"];
  a.plant.seed = 99;
  const double e3 = run(a, "sim_seed_c")["droplet_error_mm"]["rms"];
  EXPECT_EQ(e1, e2);
  EXPECT_NE(e1, e3);
}

TEST(SimulationTest, ADisabledCoilDeliversNothingAndTheLoopStillRuns) {
  Scenario s = shortCircle("none");
  s.plant.disabled_coils = {0};
  const nlohmann::json summary = run(s, "sim_disabled");
  EXPECT_EQ(summary["cycles"], 400);
  EXPECT_TRUE(summary["droplet_error_mm"]["rms"].is_number());
}

}  // namespace
}  // namespace ferro::app
