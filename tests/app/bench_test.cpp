// ferro bench: the timing statistics, what --check fails on, and the command line.

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "app/test_support.hpp"
#include "ferro/app/bench_run.hpp"
#include "ferro/app/budget_fit.hpp"
#include "ferro/model/input_error.hpp"

namespace ferro::app {
namespace {

using testing::contains;

using nlohmann::json;

const char* const kTinyCircle = R"(name: tiny-circle
rig: paper
duration_s: 2
settle_s: 0.5
task:
  kind: track
  path: {kind: circle, center_mm: [0, 0], diameter_mm: 26.4, omega_rad_s: 0.2}
  deformation: {mode: none}
initial: {droplet_mm: [13.2, 0]}
plant: {seed: 4, camera_noise_mm: 0.05, latency_cycles: 1}
)";

/// A bench record as runBench makes it, with the numbers a test wants.
json syntheticBench(double nmpc_p99_ms, int nmpc_misses, int pid_misses) {
  auto controller = [](double p99, int misses) {
    return json{{"runs", 1},
                {"cycles", 100},
                {"solves", 100},
                {"solve_ms", {{"p50", p99 / 2}, {"p90", p99 * 0.8}, {"p99", p99}, {"max", p99 * 1.2}}},
                {"cycle_ms", {{"p50", 1.0}, {"p90", 2.0}, {"p99", 3.0}, {"max", 4.0}}},
                {"iterations", {{"p50", 3}, {"p99", 8}, {"max", 10}}},
                {"deadline_misses", misses},
                {"fallbacks", 0}};
  };
  return json{{"period_ms", 20.0},
              {"controllers", {"nmpc", "pid"}},
              {"nmpc", controller(nmpc_p99_ms, nmpc_misses)},
              {"pid", controller(0.05, pid_misses)},
              {"runs", json::array({{{"scenario", "s"}, {"controller", "nmpc"}, {"stop", "completed"}},
                                    {{"scenario", "s"}, {"controller", "pid"}, {"stop", "completed"}}})},
              {"skipped", json::array()}};
}

TEST(BenchCheckTest, PassesWithoutMissedCyclesAndWithinHalfTheCycle) {
  EXPECT_TRUE(checkBench(syntheticBench(4.0, 0, 0)).empty());
  EXPECT_TRUE(checkBench(syntheticBench(10.0, 0, 0)).empty());  // exactly half is still within
}

TEST(BenchCheckTest, FailsWhenTheNmpcP99SolveExceedsHalfTheCycle) {
  const std::vector<std::string> failures = checkBench(syntheticBench(10.5, 0, 0));
  ASSERT_EQ(failures.size(), 1u);
  EXPECT_TRUE(contains(failures[0], "p99 solve 10.50 ms exceeds 10.00 ms")) << failures[0];
}

TEST(BenchCheckTest, FailsOnAnyMissedCycleOfEitherController) {
  std::vector<std::string> failures = checkBench(syntheticBench(4.0, 0, 1));
  ASSERT_EQ(failures.size(), 1u);
  EXPECT_TRUE(contains(failures[0], "pid: 1 cycles missed")) << failures[0];
  failures = checkBench(syntheticBench(4.0, 2, 0));
  ASSERT_EQ(failures.size(), 1u);
  EXPECT_TRUE(contains(failures[0], "nmpc: 2 cycles missed")) << failures[0];
}

TEST(BenchCheckTest, FailsOnARunStoppedEarlyAndOnAnNmpcThatNeverSolved) {
  json bench = syntheticBench(4.0, 0, 0);
  bench["runs"][1]["stop"] = "droplet_lost";
  std::vector<std::string> failures = checkBench(bench);
  ASSERT_EQ(failures.size(), 1u);
  EXPECT_TRUE(contains(failures[0], "s with pid stopped before its end (droplet_lost)")) << failures[0];

  bench = syntheticBench(4.0, 0, 0);
  bench["nmpc"]["solve_ms"]["p99"] = nullptr;
  failures = checkBench(bench);
  ASSERT_EQ(failures.size(), 1u);
  EXPECT_TRUE(contains(failures[0], "no solves")) << failures[0];
}

TEST(BenchCheckTest, FailsOnARunWhoseTrackerIsOverItsPerFrameLimit) {
  json bench = syntheticBench(4.0, 0, 0);
  bench["runs"][0]["track_ms"] = {{"p50", 0.4}, {"p99", 1.9}, {"max", 3.0}};
  bench["runs"][1]["track_ms"] = nullptr;  // a run without the camera has no tracker
  EXPECT_TRUE(checkBench(bench).empty());
  bench["runs"][0]["track_ms"]["p99"] = 3.3;
  const std::vector<std::string> failures = checkBench(bench);
  ASSERT_EQ(failures.size(), 1u);
  EXPECT_TRUE(contains(failures[0], "s with nmpc: the tracker's p99 3.30 ms a frame exceeds 2.00 ms")) << failures[0];
}

TEST(BenchCheckTest, TheLimitsAreParameters) {
  BenchLimits strict;
  strict.max_solve_p99_fraction = 0.1;  // 2 ms of the 20 ms cycle
  EXPECT_EQ(checkBench(syntheticBench(4.0, 0, 0), strict).size(), 1u);
  BenchLimits lenient;
  lenient.max_deadline_misses = 3;
  EXPECT_TRUE(checkBench(syntheticBench(4.0, 3, 3), lenient).empty());
}

TEST(BenchCheckTest, TheTableNamesARunOverTheLimitThatThePooledP99Hides) {
  json bench = syntheticBench(4.0, 0, 0);
  bench["scenarios"] = {"s"};
  bench["camera"] = true;
  bench["max_duration_s"] = nullptr;
  bench["cores"] = 2;
  bench["load_avg_1m"] = {{"start", 0.5}, {"end", 0.6}};
  bench["runs"][0]["solve_ms"] = {{"p50", 2.0}, {"p99", 12.5}, {"max", 14.0}};
  bench["check"] = {{"passed", true}, {"failures", json::array()}, {"solve_p99_limit_ms", 10.0}};
  const std::string table = benchTable(bench);
  EXPECT_TRUE(contains(table, "note: s alone has an NMPC p99 solve of 12.50 ms")) << table;
  EXPECT_TRUE(contains(table, "check: passed")) << table;
}

TEST(BenchTimingTest, PercentilesOverEveryRunAndSolvesWithoutSafeStops) {
  // 100 cycles in all: solve 1..99 ms with 1..99 iterations, then a safe stop (a cycle, no solve).
  RunTimings a, b;
  for (int i = 1; i <= 99; ++i) {
    RunTimings& run = i <= 50 ? a : b;
    const double ms = i;
    run.cycle_ms.push_back(ms);
    run.solves.push_back({ms, i, i, 0, ms});
    run.rest_ms.push_back(0.0);
  }
  b.cycle_ms.push_back(100.0);
  const json summary_a = {{"deadline_misses", 1}, {"fallbacks", 2}};
  const json summary_b = {{"deadline_misses", 0}, {"fallbacks", 3}};
  const json t = controllerTiming({a, b}, {summary_a, summary_b});
  EXPECT_EQ(t["cycles"], 100);
  EXPECT_EQ(t["solves"], 99);
  EXPECT_EQ(t["runs"], 2);
  EXPECT_DOUBLE_EQ(t["solve_ms"]["p50"].get<double>(), 50.0);
  EXPECT_DOUBLE_EQ(t["solve_ms"]["p90"].get<double>(), 89.2);
  EXPECT_DOUBLE_EQ(t["solve_ms"]["max"].get<double>(), 99.0);
  EXPECT_DOUBLE_EQ(t["cycle_ms"]["max"].get<double>(), 100.0);  // the stop's cycle still counts
  EXPECT_DOUBLE_EQ(t["iterations"]["p99"].get<double>(), 98.02);
  EXPECT_EQ(t["deadline_misses"], 1);
  EXPECT_EQ(t["fallbacks"], 5);
  for (const char* key : {"p50", "p90", "p99", "max"}) {
    EXPECT_TRUE(t["solve_ms"].contains(key)) << key;
    EXPECT_TRUE(t["cycle_ms"].contains(key)) << key;
  }
  EXPECT_FALSE(t["iterations"].contains("p90"));
}

TEST(BenchBudgetTest, TheFitRecoversTheWorkCostsAndTheSlowdownScalesTheBudget) {
  // Solves that take exactly 1.5 times a known cost model: the fit finds those costs, and the
  // longest solve the virtual budget permits takes 1.5 times the budget.
  const mpc::WorkCost reference{200e-6, 240e-6, 50e-6, 75e-6};
  const mpc::WorkCost here{300e-6, 360e-6, 75e-6, 112.5e-6};
  std::vector<SolveSample> solves;
  for (int it = 1; it <= 12; ++it) {
    for (int extra = 0; extra <= 3; ++extra) {
      for (int reg = 0; reg <= std::min(it, 2); ++reg) {
        solves.push_back({here.seconds(it, it + extra, reg) * 1e3, it, it + extra, reg,
                          reference.seconds(it, it + extra, reg) * 1e3});
      }
    }
  }
  const json b = compareBudget(solves, 4.5);
  EXPECT_NEAR(b["fit_us"]["setup_us"].get<double>(), 300.0, 1e-6);
  EXPECT_NEAR(b["fit_us"]["iteration_us"].get<double>(), 360.0, 1e-6);
  EXPECT_NEAR(b["fit_us"]["extra_trial_us"].get<double>(), 75.0, 1e-6);
  EXPECT_NEAR(b["fit_us"]["regularization_us"].get<double>(), 112.5, 1e-6);
  EXPECT_NEAR(b["slowdown"]["p99"].get<double>(), 1.5, 1e-9);
  EXPECT_NEAR(b["longest_permitted_solve_ms"]["p99"].get<double>(), 6.75, 1e-9);
  EXPECT_EQ(b["solves"], solves.size());
  // Too few solves to fit: nulls, not numbers.
  EXPECT_TRUE(compareBudget({solves.begin(), solves.begin() + 2}, 4.5)["slowdown"].is_null());
}

TEST(BenchCheckTest, FailsWhenAPermittedSolveAndTheRestOfTheCycleExceedTheCycleHere) {
  json bench = syntheticBench(4.0, 0, 0);
  bench["nmpc"]["budget"] = {{"longest_permitted_solve_ms", 19.0}, {"rest_of_cycle_ms_p99", 0.9}};
  EXPECT_TRUE(checkBench(bench).empty());
  bench["nmpc"]["budget"]["rest_of_cycle_ms_p99"] = 1.5;
  std::vector<std::string> failures = checkBench(bench);
  ASSERT_EQ(failures.size(), 1u);
  EXPECT_TRUE(contains(failures[0], "virtual budget permits solves of 19.00 ms")) << failures[0];
  EXPECT_TRUE(contains(failures[0], "beyond the 20 ms cycle")) << failures[0];
  // Without a measured rest of the cycle the solve alone must fit.
  bench["nmpc"]["budget"] = {{"longest_permitted_solve_ms", 20.5}, {"rest_of_cycle_ms_p99", nullptr}};
  EXPECT_EQ(checkBench(bench).size(), 1u);
}

TEST(BenchRunTest, BothControllersThroughTheCameraWithATinyBudgetInjected) {
  const std::filesystem::path dir = testing::freshDir("bench_run");
  BenchOptions options;
  options.scenario_files = {testing::writeFile(dir / "tiny.yaml", kTinyCircle)};
  options.max_duration_s = 1.0;
  options.out_dir = (dir / "runs").string();
  // The test's stand-in for a controller that cannot do a task: reported, not fatal.
  options.controllers = {"nmpc", "pid", "no-such-controller"};
  BenchLimits tiny;
  tiny.max_solve_p99_fraction = 1e-9;  // no real solve fits in 20 fs
  const json bench = runBench(options, tiny);

  EXPECT_DOUBLE_EQ(bench["period_ms"].get<double>(), 20.0);
  EXPECT_DOUBLE_EQ(bench["max_duration_s"].get<double>(), 1.0);
  EXPECT_TRUE(bench["camera"].get<bool>());
  EXPECT_EQ(bench["scenarios"], json::array({"tiny-circle"}));
  for (const char* controller : {"nmpc", "pid"}) {
    const json& c = bench[controller];
    EXPECT_EQ(c["cycles"], 50) << controller;  // cut to 1 s
    EXPECT_EQ(c["solves"], 50) << controller;
    EXPECT_GT(c["solve_ms"]["p50"].get<double>(), 0.0) << controller;
    EXPECT_GE(c["solve_ms"]["max"].get<double>(), c["solve_ms"]["p99"].get<double>()) << controller;
    EXPECT_GE(c["cycle_ms"]["p50"].get<double>(), c["solve_ms"]["p50"].get<double>()) << controller;
    EXPECT_TRUE(c["deadline_misses"].is_number_integer()) << controller;
    EXPECT_TRUE(c["fallbacks"].is_number_integer()) << controller;
  }
  EXPECT_GE(bench["nmpc"]["iterations"]["p50"].get<double>(), 1.0);
  EXPECT_EQ(bench["pid"]["iterations"]["max"].get<double>(), 0.0);
  ASSERT_EQ(bench["skipped"].size(), 1u);
  EXPECT_EQ(bench["skipped"][0]["controller"], "no-such-controller");
  EXPECT_EQ(bench["runs"].size(), 2u);

  EXPECT_FALSE(bench["check"]["passed"].get<bool>());
  bool named_p99 = false;
  for (const json& f : bench["check"]["failures"]) named_p99 |= contains(f.get<std::string>(), "nmpc: p99 solve");
  EXPECT_TRUE(named_p99) << bench["check"].dump();
  EXPECT_TRUE(contains(benchTable(bench), "check: FAILED: nmpc: p99 solve")) << benchTable(bench);
  // Under the real limits only the measured times decide.
  const json nmpc = bench["nmpc"];
  // The NMPC ran on the virtual budget; the bench relates it to this machine's wall clock.
  const json& budget = nmpc["budget"];
  EXPECT_EQ(budget["mode"], "virtual");
  EXPECT_EQ(budget["tracking"]["solves"], 50);
  EXPECT_GT(budget["tracking"]["slowdown"]["p50"].get<double>(), 0.0);
  EXPECT_GT(budget["tracking"]["iteration_ms"]["p50"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(budget["tracking"]["budget_ms"].get<double>(), 4.5);
  EXPECT_FALSE(budget.contains("transport"));
  EXPECT_TRUE(budget["margin_ms"].is_number() || budget["longest_permitted_solve_ms"].is_null());
  EXPECT_FALSE(bench["pid"].contains("budget"));
  EXPECT_TRUE(contains(benchTable(bench), "virtual budget, tracking: 4.5 ms permits")) << benchTable(bench);
  // What they are depends on how busy this machine is, so the test asks only that every failure is a timing one:
  // both runs, cut short, are not reported as stopped.
  for (const std::string& failure : checkBench(bench)) {
    const bool timing = contains(failure, "p99 solve") || contains(failure, "missed their deadline") ||
                        contains(failure, "virtual budget permits") || contains(failure, "tracker's p99");
    EXPECT_TRUE(timing) << failure;
  }
  BenchLimits no_timing;
  no_timing.max_solve_p99_fraction = 1e9;
  no_timing.max_deadline_misses = 1 << 30;
  no_timing.max_track_p99_ms = 1e9;
  json unbudgeted = bench;
  unbudgeted["nmpc"].erase("budget");
  EXPECT_TRUE(checkBench(unbudgeted, no_timing).empty()) << json(checkBench(unbudgeted, no_timing)).dump();
}

TEST(BenchRunTest, APaperScenarioDirectoryIsFoundAndABadOneNamed) {
  const std::vector<std::string> files = paperScenarioFiles(std::string(FERRO_SOURCE_DIR) + "/scenarios");
  ASSERT_FALSE(files.empty());
  // The paper's, then the many-object transport.
  const auto many = std::find_if(files.begin(), files.end(), [](const std::string& f) {
    return contains(std::filesystem::path(f).filename().string(), "many-objects-");
  });
  ASSERT_NE(many, files.end());
  for (auto f = files.begin(); f != many; ++f) {
    EXPECT_TRUE(contains(std::filesystem::path(*f).filename().string(), "paper-")) << *f;
  }
  for (auto f = many; f != files.end(); ++f) {
    EXPECT_TRUE(contains(std::filesystem::path(*f).filename().string(), "many-objects-")) << *f;
  }
  EXPECT_TRUE(std::is_sorted(files.begin(), many));
  EXPECT_THROW(paperScenarioFiles("/nonexistent"), InputError);
  EXPECT_THROW(paperScenarioFiles(testing::freshDir("bench_empty").string()), InputError);
}

TEST(BenchCliTest, WritesTheJsonAndTheTableAndItsExitCodeIsTheCheck) {
  const std::filesystem::path dir = testing::freshDir("bench_cli");
  const std::string scenario = testing::writeFile(dir / "tiny.yaml", kTinyCircle);
  const std::string json_file = (dir / "bench.json").string();
  const auto r = testing::runFerro("bench --check --controllers pid --scenarios " + scenario + " --json " + json_file +
                                   " --out " + (dir / "runs").string());
  std::ifstream in(json_file);
  ASSERT_TRUE(in.good()) << r.output;
  const json bench = json::parse(in);
  EXPECT_TRUE(bench.contains("pid"));
  EXPECT_FALSE(bench.contains("nmpc"));
  EXPECT_TRUE(bench["max_duration_s"].is_null());
  EXPECT_EQ(bench["pid"]["cycles"], 100);
  EXPECT_EQ(r.exit_code, bench["check"]["passed"].get<bool>() ? 0 : 1) << r.output;
  EXPECT_TRUE(contains(r.output, "solve ms p50 / p90 / p99 / max")) << r.output;
  EXPECT_TRUE(contains(r.output, "pid ")) << r.output;
}

TEST(BenchCliTest, BadArgumentsExitTwo) {
  EXPECT_EQ(testing::runFerro("bench --scenarios /nonexistent/x.yaml").exit_code, 2);
  EXPECT_EQ(testing::runFerro("bench --max-duration-s -1").exit_code, 2);
  const auto r = testing::runFerro("bench --controllers magic");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(contains(r.output, "magic")) << r.output;
}

}  // namespace
}  // namespace ferro::app
