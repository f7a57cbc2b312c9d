// End to end: a short ball transport on the simulated rig with both controllers, and the ball
// metrics of summary.json (design §8).

#include <cmath>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/test_support.hpp"
#include "ferro/app/ball_outcome.hpp"
#include "ferro/app/scenario.hpp"
#include "ferro/app/simulation.hpp"

namespace ferro::app {
namespace {

const char* const kShortLine = R"(name: short-transport
rig: paper
duration_s: 12
task:
  kind: transport
  path: {kind: line, from_mm: [0, 0], to_mm: [6, 0], speed_mm_s: 1.1}
initial: {droplet_mm: [-5, 3], ball_mm: [0, 0]}
plant: {seed: 2, camera_noise_mm: 0.05, latency_cycles: 1}
)";

nlohmann::json run(const std::string& controller) {
  SimulationOptions options;
  options.controller = controller;
  options.camera = false;
  options.out_dir = testing::freshDir("transport_" + controller).string();
  return runSimulation(parseScenario(kShortLine, "short-transport.yaml"), options).summary;
}

class TransportSummaryTest : public ::testing::TestWithParam<const char*> {};

TEST_P(TransportSummaryTest, AShortLineCompletesAndTheBallMetricsAreFilledIn) {
  const nlohmann::json s = run(GetParam());
  ASSERT_TRUE(s["completed"].is_boolean());
  EXPECT_TRUE(s["completed"].get<bool>());
  EXPECT_GE(s["ball_progress"].get<double>(), 1.0 - BallOutcome::kCompletionToleranceM / 6e-3);
  // From the first push: 6 mm at the path's pace or faster, within the run.
  const double time = s["time_to_complete_s"].get<double>();
  EXPECT_GT(time, 2.0);
  EXPECT_LT(time, s["ball_first_push_s"].is_number() ? 12.0 - s["ball_first_push_s"].get<double>() : 12.0);
  EXPECT_NEAR(s["ball_speed_mm_s"].get<double>(), (6.0 - 0.5) / time, 1.0);
  EXPECT_LT(s["ball_error_mm"]["max"].get<double>(), 0.5);
  EXPECT_LE(s["ball_error_mm"]["rms"].get<double>(), s["ball_error_mm"]["max"].get<double>());
  // The droplet has no reference of its own in a transport task.
  EXPECT_TRUE(s["droplet_error_mm"]["rms"].is_null());
  EXPECT_LE(s["max_abs_current_a"].get<double>(), 2.5 + 1e-12);
}

INSTANTIATE_TEST_SUITE_P(BothControllers, TransportSummaryTest, ::testing::Values("pid", "nmpc"));

TEST(BallOutcome, CountsFromTheFirstPushToCompletion) {
  BallOutcome outcome(std::shared_ptr<const control::Path>(control::makeLine(Vec2::Zero(), Vec2(10e-3, 0.0), 1e-3)));
  // Resting 0.3 mm off the path: not yet pushed, its error does not count.
  EXPECT_FALSE(outcome.observe(0.0, Vec2(0.0, 0.3e-3)));
  EXPECT_FALSE(outcome.observe(1.0, Vec2(0.1e-3, 0.3e-3)));
  EXPECT_TRUE(std::isnan(outcome.firstPushTime()));
  // Pushed from t = 2 s at 2 mm/s.
  double t = 2.0;
  for (double x = 0.3e-3; x <= 10e-3; x += 0.04e-3, t += 0.02)
    EXPECT_TRUE(outcome.observe(t, Vec2(x, 0.1e-3)) || outcome.completed());
  EXPECT_TRUE(outcome.completed());
  EXPECT_NEAR(outcome.firstPushTime(), 2.0, 1e-12);
  EXPECT_NEAR(outcome.crossTrack(), 0.1e-3, 1e-9);
  EXPECT_NEAR(outcome.progress(), 1.0, BallOutcome::kCompletionToleranceM / 10e-3);
  EXPECT_NEAR(outcome.speed(), 2e-3, 0.1e-3);
  const double done = outcome.timeToComplete();
  // Later cycles change nothing.
  EXPECT_FALSE(outcome.observe(t + 1.0, Vec2(10e-3, 2e-3)));
  EXPECT_EQ(outcome.timeToComplete(), done);
}

}  // namespace
}  // namespace ferro::app
