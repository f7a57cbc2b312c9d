// RunRecorder's timings (what `ferro bench` pools): every cycle's time, and a solve for every
// cycle but the safe stops, as the rig loop reports them.

#include <string>

#include <gtest/gtest.h>

#include "app/test_support.hpp"
#include "ferro/app/run_recorder.hpp"
#include "ferro/app/scenario.hpp"

namespace ferro::app {
namespace {

TEST(RunRecorderTest, TimingsHoldEveryCycleAndEverySolveButTheSafeStops) {
  const Scenario scenario = parseScenario(R"(name: recorded
duration_s: 1
task: {kind: track, path: {kind: circle, center_mm: [0, 0], diameter_mm: 26.4, omega_rad_s: 0.2}}
initial: {droplet_mm: [13.2, 0]}
)",
                                          "recorded.yaml");
  RecorderOptions options;
  options.out_dir = testing::freshDir("run_recorder_timings").string();
  options.camera = false;
  RunRecorder recorder(scenario, "nmpc", 3, options);

  const estimation::Observation seen{};
  const Estimate estimate{};
  const auto report = [&](const control::Command& command, double cycle_ms) {
    hardware::StageTimes stages;
    stages.cycle_ms = cycle_ms;
    recorder.onCycle(hardware::CycleReport{0, 0.0, nullptr, nullptr, seen, seen, estimate, command, Currents::Zero(),
                                           stages, false, hardware::StopReason::kNone});
  };
  control::Command solved;
  solved.solve_ms = 2.5;
  solved.iterations = 7;
  solved.trial_points = 9;
  solved.regularized = 1;
  solved.virtual_ms = 3.25;
  report(solved, 4.0);
  control::Command stopped;
  stopped.status = control::SolveStatus::kSafeStop;
  stopped.solve_ms = 0.01;
  report(stopped, 0.5);
  solved.status = control::SolveStatus::kTimeout;  // a late solve is still a solve
  report(solved, 6.0);

  const RunTimings& t = recorder.timings();
  EXPECT_EQ(t.cycle_ms, (std::vector<double>{4.0, 0.5, 6.0}));
  ASSERT_EQ(t.solves.size(), 2u);
  EXPECT_DOUBLE_EQ(t.solves[0].wall_ms, 2.5);
  EXPECT_EQ(t.solves[0].iterations, 7);
  EXPECT_EQ(t.solves[0].trial_points, 9);
  EXPECT_EQ(t.solves[0].regularized, 1);
  EXPECT_DOUBLE_EQ(t.solves[0].virtual_ms, 3.25);
  EXPECT_EQ(t.rest_ms, (std::vector<double>{1.5, 3.5}));
}

}  // namespace
}  // namespace ferro::app
